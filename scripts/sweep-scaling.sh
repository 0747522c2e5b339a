#!/usr/bin/env bash
# Throughput of the local sweep executor with --jobs 1 and --jobs 2 (docs/sweeps.md,
# "Scaling"): the same sweep (admittance_step over N seeds, default 12) into fresh folders,
# wall time, runs per second, the ratio, and the load average before each, which says how
# quiet the machine was. REMEDI=path/to/remedi (default build/remedi).
#   scripts/sweep-scaling.sh [SEEDS]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
REMEDI=${REMEDI:-$PWD/build/remedi}
SEEDS=${1:-12}
tmp=$(mktemp -d /tmp/remedi-sweep-scaling.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/scaling.yaml" <<YAML
name: scaling
scenario: $PWD/scenarios/admittance_step.yaml
seeds: {from: 1, to: $SEEDS}
YAML
declare -A wall
for jobs in 1 2; do
  load=$(cut -d' ' -f1-3 /proc/loadavg)
  t0=$(date +%s.%N)
  "$REMEDI" sweep "$tmp/scaling.yaml" --out "$tmp/j$jobs" --jobs "$jobs" --quiet --no-run-reports || true
  t1=$(date +%s.%N)
  wall[$jobs]=$(echo "$t1 - $t0" | bc -l)
  printf 'jobs %d: %d runs in %.2f s wall, %.2f runs/s (load average before: %s)\n' "$jobs" "$SEEDS" \
    "${wall[$jobs]}" "$(echo "$SEEDS / ${wall[$jobs]}" | bc -l)" "$load"
  cmp -s "$tmp/j$jobs/sweep.csv" "$tmp/j1/sweep.csv" || echo "sweep.csv differs between --jobs 1 and --jobs $jobs" >&2
done
printf 'speed-up --jobs 2 / --jobs 1: %.2fx (load average now: %s)\n' \
  "$(echo "${wall[1]} / ${wall[2]}" | bc -l)" "$(cut -d' ' -f1-3 /proc/loadavg)"
