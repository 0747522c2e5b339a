#!/usr/bin/env bash
# The speed figures: runs build/bench/remedi_bench pinned to one core (taskset -c 1) and
# prints the median CPU time of each benchmark and the ratios the README quotes.
#   scripts/bench.sh [--runs N] [--filter REGEX] [--cpu C] [BINARY[@ROOT] ...]
# With several binaries (e.g. a build before a change and one after, each with the project
# tree it was built from as ROOT: its models and scenarios), they run in turn, one
# repetition each, N times (default 5): interleaved, so that a load that comes and goes on a
# shared machine hits them alike. Medians over the N runs. The load average is printed before
# and after: figures taken on a busy machine are not comparable with a quiet one's.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
runs=5
filter='BM_(PlantStep|BareStep|BareMjStep|FullTick|TickStages|ControllerTick|LogRow)'
# --cpu takes a taskset list: 1 (one core, the default) or 0,1 (both: a log writer thread then
# runs beside the tick).
cpu=1
bins=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --filter) filter="$2"; shift 2 ;;
    --cpu) cpu="$2"; shift 2 ;;
    -h|--help) sed -n 2,9p "$0"; exit 0 ;;
    *) bins+=("$1"); shift ;;
  esac
done
[[ ${#bins[@]} -gt 0 ]] || bins=("$root/build/bench/remedi_bench@$root")
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for ((r = 1; r <= runs; ++r)); do
  for i in "${!bins[@]}"; do
    spec="${bins[$i]}"
    bin="${spec%%@*}"
    tree="$root"
    [[ "$spec" == *@* ]] && tree="${spec#*@}"
    [[ -x "$bin" ]] || { echo "bench.sh: $bin: not built" >&2; exit 2; }
    REMEDI_ROOT="$tree" taskset -c "$cpu" "$bin" --benchmark_filter="$filter" \
      --benchmark_format=console --benchmark_color=false 2>/dev/null >>"$work/$i.txt"
  done
done
echo "load after:  $(cut -d' ' -f1-3 /proc/loadavg)"

# Median CPU time [us] per benchmark name, the counters of its median run.
for i in "${!bins[@]}"; do
  echo
  echo "== ${bins[$i]} (medians of $runs runs, CPU time)"
  awk '
    function us(v, u) { return u == "ns" ? v / 1000 : u == "ms" ? v * 1000 : u == "s" ? v * 1e6 : v }
    /^BM_/ {
      name = $1; sub(/\/iterations:[0-9]+/, "", name); sub(/\/real_time/, "", name)
      n[name]++; t[name, n[name]] = us($4, $5); wt[name, n[name]] = us($2, $3)
      if (name ~ /\/manual_time$/) t[name, n[name]] = wt[name, n[name]]  # BM_Startup: the CPU of a child process
      extra = ""; for (f = 7; f <= NF; ++f) extra = extra " " $f
      x[name, n[name]] = extra
      if (!(name in order)) { order[name] = ++count; names[count] = name }
    }
    END {
      for (c = 1; c <= count; ++c) {
        name = names[c]; m = n[name]
        for (a = 1; a <= m; ++a) { v[a] = t[name, a]; e[a] = x[name, a]; ww[a] = wt[name, a] }
        for (a = 1; a <= m; ++a) for (b = a + 1; b <= m; ++b)
          if (ww[b] < ww[a]) { tmp = ww[a]; ww[a] = ww[b]; ww[b] = tmp }
        for (a = 1; a <= m; ++a) for (b = a + 1; b <= m; ++b)
          if (v[b] < v[a]) { tmp = v[a]; v[a] = v[b]; v[b] = tmp; tmp = e[a]; e[a] = e[b]; e[b] = tmp }
        mid = int((m + 1) / 2)
        med[name] = v[mid]
        printf "  %-34s %10.3f us  (min %.3f, max %.3f, wall %.3f)%s\n", name, v[mid], v[1], v[m], ww[mid], e[mid]
      }
      bare = med["BM_BareStep"]
      if (bare > 0) {
        printf "  ratios to BM_BareStep (the plant step in contact):\n"
        if ("BM_FullTick/log:1" in med) printf "    full tick, every row logged   %.3f\n", med["BM_FullTick/log:1"] / bare
        if ("BM_FullTick/log:0" in med) printf "    full tick, no log rows        %.3f\n", med["BM_FullTick/log:0"] / bare
        if ("BM_FullTick/log:2/process_time" in med) printf "    full tick, log writer thread  %.3f (process CPU; tick thread alone: tick_thread_us)\n", med["BM_FullTick/log:2/process_time"] / bare
        if ("BM_ControllerTick" in med) printf "    ArmController::step           %.3f\n", med["BM_ControllerTick"] / bare
      }
      if ("BM_FullTick/log:1" in med)
        printf "  abdominal examination without video: %.0fx real time on one core (1 ms / full tick)\n", 1000 / med["BM_FullTick/log:1"]
      if ("BM_PlantStep" in med) printf "  plant step at the init pose: %.3f us (target <= 8)\n", med["BM_PlantStep"]
    }' "$work/$i.txt"
done
