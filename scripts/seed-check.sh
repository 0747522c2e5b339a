#!/usr/bin/env bash
# Runs a scenario at seeds 1..N (default 20) and prints, per seed, the exit status and the
# failed expectations, then the pass count and the failing seeds. A seed passes when
# `remedi run` exits 0 (every expectation of the file holds) and, for scenarios whose
# name starts with press_, also the equilibrium check of issue 5 recomputed from log.csv
# over the last 0.5 s: |f_s + K (x_d - x_sd)| < 5 % |f_s| + 0.2 N (K = 500 N/m, or set
# SEED_CHECK_K; SEED_CHECK_EQUILIBRIUM=0/1 forces it off/on).
#
#   scripts/seed-check.sh scenarios/admittance_step.yaml 20
#   scripts/seed-check.sh press_abdomen 10 --set patient.breathing.amplitude=0
#
# Extra arguments after N go to `remedi run`. Exit status: 0 when every seed passes, 1
# otherwise, 2 on usage errors. Runs are kept in $SEED_CHECK_OUT (default a temp folder).
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ $# -lt 1 ]]; then
  echo "usage: $0 SCENARIO [N] [remedi run options...]" >&2
  exit 2
fi
scenario="$1"
shift
if [[ ! -f "$scenario" && -f "$root/scenarios/$scenario" ]]; then scenario="$root/scenarios/$scenario"; fi
if [[ ! -f "$scenario" && -f "$root/scenarios/$scenario.yaml" ]]; then
  scenario="$root/scenarios/$scenario.yaml"
fi
if [[ ! -f "$scenario" ]]; then
  echo "$0: no scenario file '$scenario'" >&2
  exit 2
fi
n=20
if [[ $# -gt 0 && "$1" =~ ^[0-9]+$ ]]; then
  n="$1"
  shift
fi
remedi="${REMEDI:-$root/build/remedi}"
if [[ ! -x "$remedi" ]]; then
  echo "$0: $remedi not built (cmake --build build --target remedi)" >&2
  exit 2
fi
name="$(basename "$scenario" .yaml)"
equilibrium="${SEED_CHECK_EQUILIBRIUM:-}"
if [[ -z "$equilibrium" ]]; then
  if [[ "$name" == press_* ]]; then equilibrium=1; else equilibrium=0; fi
fi
out="${SEED_CHECK_OUT:-$(mktemp -d "${TMPDIR:-/tmp}/seed-check.XXXXXX")}"
mkdir -p "$out"

# Prints the failed expectations of summary.json and, with the equilibrium check, its
# ratio (residual / bound); exits 1 when the equilibrium fails.
report() {
  python3 - "$1" "$equilibrium" "${SEED_CHECK_K:-500}" <<'EOF'
import csv, json, math, sys
run, equilibrium, K = sys.argv[1], sys.argv[2] == "1", float(sys.argv[3])
words, ok = [], True
try:
    summary = json.load(open(run + "/summary.json"))
    for e in summary.get("expectations", []):
        if not e.get("passed", False):
            words.append("FAIL '%s' = %s" % (e.get("name", "?"), e.get("value")))
except (OSError, ValueError):
    words.append("no summary.json")
if equilibrium:
    try:
        with open(run + "/log.csv") as f:
            rows = csv.reader(f)
            head = next(rows)
            col = {k: i for i, k in enumerate(head)}
            data = list(rows)
        t_end = float(data[-1][col["t"]])
        ratio = 0.0
        for r in data:
            if float(r[col["t"]]) <= t_end - 0.5:
                continue
            res2 = f2 = 0.0
            for a in "xyz":
                f = float(r[col["f_" + a]])
                res = f + K * (float(r[col["ref_" + a]]) - float(r[col["sd_" + a]]))
                res2, f2 = res2 + res * res, f2 + f * f
            ratio = max(ratio, math.sqrt(res2) / (0.05 * math.sqrt(f2) + 0.2))
        ok = ratio < 1.0
        words.insert(0, "equilibrium %.3f of its bound%s" % (ratio, "" if ok else " FAIL"))
    except (OSError, KeyError, ValueError, IndexError, StopIteration):
        words.insert(0, "equilibrium: log.csv unreadable FAIL")
        ok = False
print("; ".join(words))
sys.exit(0 if ok else 1)
EOF
}

passed=0
failing=()
for seed in $(seq 1 "$n"); do
  dir="$out/${name}_seed$seed"
  "$remedi" run "$scenario" --seed "$seed" --out "$dir" --quiet "$@" 2>"$dir.stderr"
  status=$?
  detail="$(report "$dir")"
  extra=$?
  if [[ $status -eq 0 && $extra -eq 0 ]]; then
    passed=$((passed + 1))
    verdict=pass
  else
    failing+=("$seed")
    verdict=FAIL
  fi
  printf 'seed %2d: %s (exit %d) %s\n' "$seed" "$verdict" "$status" "$detail"
done
echo "$name: $passed of $n seeds pass${failing[*]:+; failing seeds: ${failing[*]}}"
echo "runs in $out"
[[ $passed -eq $n ]]
