#!/usr/bin/env bash
# Behaviour-preserving changes (refactors) must leave every scenario's log byte-identical.
#   scripts/same-logs.sh record DIR    runs every scenarios/*.yaml (every tick logged, no
#                                      video) and keeps each log.csv as DIR/NAME.log.csv
#   scripts/same-logs.sh compare DIR   runs them again with the current build and compares
#                                      byte for byte; prints each scenario as same/DIFFERENT
#                                      and exits 1 if any differs.
# REMEDI=path/to/remedi (default build/remedi). Runs at each scenario's own seed, on the
# simulated arm (a scenario meant for the wall clock runs here in simulated time).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode="${1:-}"
dir="${2:-}"
remedi="${REMEDI:-$root/build/remedi}"
if [[ "$mode" != record && "$mode" != compare ]] || [[ -z "$dir" ]]; then
  echo "same-logs.sh: usage: same-logs.sh record|compare DIR, got '${*}'" >&2
  exit 2
fi
[[ -x "$remedi" ]] || { echo "same-logs.sh: $remedi: not built" >&2; exit 2; }
mkdir -p "$dir"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
status=0
for file in "$root"/scenarios/*.yaml; do
  name="$(basename "$file" .yaml)"
  out="$work/$name"
  rc=0
  "$remedi" --root "$root" run "$file" --out "$out" --quiet --decimate 1 --no-report \
    >"$work/stdout" 2>"$work/stderr" || rc=$?
  if [[ ! -f "$out/log.csv" ]]; then
    echo "same-logs.sh: $name: no log.csv (remedi exit $rc: $(head -1 "$work/stderr"))" >&2
    exit 2
  fi

  if [[ "$mode" == record ]]; then
    cp "$out/log.csv" "$dir/$name.log.csv"
    echo "$name: recorded (exit $rc)"
  elif cmp -s "$out/log.csv" "$dir/$name.log.csv"; then
    echo "$name: same"
  else
    echo "$name: DIFFERENT"
    status=1
  fi
done
exit "$status"
