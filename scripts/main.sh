#!/usr/bin/env bash
# The twin's main job: build the `remedi` command (only it: not the tests, benchmarks and
# fuzzers, which scripts/test.sh builds), then run the whole abdominal examination (power on
# to shutdown) headless, with its video. Outputs in renders/abdominal_exam/: the MP4,
# log.csv, summary.json, the resolved scenario.yaml and report.html (the run report,
# docs/report.md). Extra arguments go to `remedi run`.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh" remedi
out="$root/renders/abdominal_exam"
mkdir -p "$out"
"$root/build/remedi" run "$root/scenarios/abdominal_exam.yaml" --out "$out" \
  --video "$out/abdominal_exam.mp4" "$@"
echo "video: $out/abdominal_exam.mp4"
