#!/usr/bin/env bash
# Regenerates docs/report.png, the README's picture of the run report (docs/report.md): runs
# the abdominal examination with a small video into a temporary folder, opens its
# report.html in headless chromium at t = 20 s (the probe sweeping the abdomen at about
# 10 N) and keeps the top of the page, reduced to 256 colours to stay small.
# REMEDI=path/to/remedi uses that binary as it is; otherwise the twin is built first.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
remedi="${REMEDI:-}"
if [[ -z "$remedi" ]]; then
  "$root/scripts/build.sh"
  remedi="$root/build/remedi"
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/run"  # --video wants its folder to exist
cd "$root"             # the page shows the scenario's path as given
"$remedi" --root "$root" run scenarios/abdominal_exam.yaml --out "$work/run" --quiet \
  --video "$work/run/abdominal_exam.mp4" --size 640x360 --fps 10
[[ -f "$work/run/report.html" ]] || { echo "report-screenshot.sh: no report.html" >&2; exit 1; }
timeout 60 chromium --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
  --hide-scrollbars --mute-audio --no-first-run --user-data-dir="$work/profile" \
  --window-size=1400,1250 --virtual-time-budget=10000 --screenshot="$work/shot.png" \
  "file://$work/run/report.html#t=20" >/dev/null 2>&1
ffmpeg -loglevel error -y -i "$work/shot.png" \
  -vf "split[a][b];[a]palettegen=max_colors=256:stats_mode=full[p];[b][p]paletteuse=dither=none" \
  "$root/docs/report.png"
echo "docs/report.png: $(stat -c %s "$root/docs/report.png") bytes"
