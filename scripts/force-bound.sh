#!/usr/bin/env bash
# The 40 N bound of paper section 2.2 over every scenario: runs each scenarios/*.yaml at seeds
# 1..SEEDS (default 20) with --quiet and every tick logged, and recomputes from log.csv the
# largest ground-truth contact force |fc| (the plant's tissue force on the probe, columns
# fc_x, fc_y, fc_z) over the whole run. Prints scenario / worst seed / max N and fails (exit 1)
# when any tick of any run is above 40 N, or when a run cannot be read (exit 2 from remedi).
# A scenario's own expectations failing does not fail this script (remedi's exit 1 is
# reported in the last column); this is only the force bound.
#   scripts/force-bound.sh [SEEDS]        (REMEDI=path/to/remedi, default build/remedi)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seeds="${1:-20}"
remedi="${REMEDI:-$root/build/remedi}"
limit=40
if ! [[ "$seeds" =~ ^[1-9][0-9]*$ ]]; then
  echo "force-bound.sh: SEEDS: expected a whole number >= 1, got '$seeds'" >&2
  exit 2
fi
[[ -x "$remedi" ]] || { echo "force-bound.sh: $remedi: not built (cmake --build build --target remedi)" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

status=0
printf '%-36s %10s %10s  %s\n' scenario worst_seed max_N note
for file in "$root"/scenarios/*.yaml; do
  name="$(basename "$file" .yaml)"
  worst=0
  worst_seed=-
  note=""
  for seed in $(seq 1 "$seeds"); do
    out="$work/$name-$seed"
    rc=0
    "$remedi" --root "$root" run "$file" --out "$out" --seed "$seed" --quiet --decimate 1 \
      >"$work/stdout" 2>"$work/stderr" || rc=$?
    if [[ $rc -ne 0 && $rc -ne 1 ]] || [[ ! -f "$out/log.csv" ]]; then
      note="remedi exit $rc at seed $seed: $(head -1 "$work/stderr")"
      status=2
      break
    fi
    [[ $rc -eq 1 ]] && note="expectations failed at some seed"
    # max over rows of |fc|; a nan row (no plant) counts as 0
    m="$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
      { x = $c["fc_x"]; y = $c["fc_y"]; z = $c["fc_z"];
        if (x == "nan" || y == "nan" || z == "nan") next;
        n = sqrt(x * x + y * y + z * z); if (n > m) m = n }
      END { printf "%.3f", m + 0 }' "$out/log.csv")"
    if awk -v a="$m" -v b="$worst" 'BEGIN { exit !(a > b) }'; then
      worst="$m"
      worst_seed="$seed"
    fi
    rm -rf "$out"
  done
  flag=""
  if awk -v a="$worst" -v l="$limit" 'BEGIN { exit !(a > l) }'; then
    flag="  OVER ${limit} N"
    [[ $status -eq 0 ]] && status=1
  fi
  printf '%-36s %10s %10s  %s%s\n' "$name" "$worst_seed" "$worst" "$note" "$flag"
done
if [[ $status -eq 0 ]]; then
  echo "force-bound: every scenario below $limit N at every tick, seeds 1..$seeds"
else
  echo "force-bound: FAILED (status $status)" >&2
fi
exit $status
