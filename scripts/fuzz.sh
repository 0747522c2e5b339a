#!/usr/bin/env bash
# Builds the libFuzzer targets (the wire format, the sequence filter, the two endpoint state
# machines, the scenario reader) with clang in
# build-fuzz/ and runs each for a bounded time: SECONDS in total, split evenly among the
# targets (at least 1 s each). Usage: scripts/fuzz.sh [SECONDS] (default 30). Exits non-zero on a crash
# (the crashing input is left in build-fuzz/fuzz-artifacts/).
# Needs clang and libFuzzer: Debian packages clang-14 and libclang-rt-14-dev.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-30}"
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "fuzz.sh: SECONDS: expected a positive integer, got '$seconds'" >&2
  exit 2
fi
build="$root/build-fuzz"
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DBUILD_TESTING=OFF -DREMEDI_FUZZ_INSTRUMENT_LIBS=ON >/dev/null
cmake --build "$build" --target remedi_fuzz_wire remedi_fuzz_wire_filter remedi_fuzz_endpoints \
  remedi_fuzz_scenario_reader -j2 -- --no-print-directory
targets=4
each=$(( seconds / targets )); [ "$each" -ge 1 ] || each=1

corpus="$build/fuzz-corpus"
artifacts="$build/fuzz-artifacts"
mkdir -p "$corpus" "$artifacts"
# libFuzzer exits non-zero on a crash, a leak or a sanitizer report; set -e passes it on.
# fuzz/seeds/ holds one valid command and one valid state (mode byte 0x01 in front).
"$build/fuzz/remedi_fuzz_wire" "$corpus" "$root/fuzz/seeds" -max_total_time="$each" \
  -dict="$root/fuzz/wire.dict" -max_len=600 -print_final_stats=1 \
  -artifact_prefix="$artifacts/"

# The sequence filter: committed corpus in fuzz/corpus/wire_filter/ (sequences with a
# duplicate, a stale one, a wrap and a reset); new finds go to build-fuzz/.
corpus_filter="$build/fuzz-corpus-wire_filter"
mkdir -p "$corpus_filter"
"$build/fuzz/remedi_fuzz_wire_filter" "$corpus_filter" "$root/fuzz/corpus/wire_filter" \
  -max_total_time="$each" -max_len=256 -print_final_stats=1 -artifact_prefix="$artifacts/"

# The endpoints (board and PC client) over loopback UDP: committed corpus in
# fuzz/corpus/endpoints/ (link starts, duplicates, stale, a wrap, strangers, re-links).
corpus_endpoints="$build/fuzz-corpus-endpoints"
mkdir -p "$corpus_endpoints"
"$build/fuzz/remedi_fuzz_endpoints" "$corpus_endpoints" "$root/fuzz/corpus/endpoints" \
  -max_total_time="$each" -max_len=4096 -print_final_stats=1 -artifact_prefix="$artifacts/"

# The scenario reader: committed corpus in fuzz/corpus/scenario_reader/ (short scenarios of
# scenarios/). Reads models/ of this checkout; the input goes through a file under /tmp.
corpus_scenario="$build/fuzz-corpus-scenario_reader"
mkdir -p "$corpus_scenario"
"$build/fuzz/remedi_fuzz_scenario_reader" "$corpus_scenario" "$root/fuzz/corpus/scenario_reader" \
  -max_total_time="$each" -max_len=4096 -print_final_stats=1 -artifact_prefix="$artifacts/"
