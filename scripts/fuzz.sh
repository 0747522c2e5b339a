#!/usr/bin/env bash
# Builds the libFuzzer targets (the wire format, the sequence filter, the two endpoint state
# machines, the scenario reader, the master link's two receivers, the mirror's decoder) with clang in
# build-fuzz/ and runs each for a bounded time: SECONDS in total, split evenly among the
# targets (at least 1 s each). Usage: scripts/fuzz.sh [SECONDS] (default 30). Exits non-zero on a crash,
# a leak, a sanitizer report, an input that runs over 10 s or one that needs over 1 GB (the
# input is left in build-fuzz/fuzz-artifacts/). Each target also runs under timeout(1), so
# that a fuzzer that cannot stop (it once hung in its own out-of-memory report) still ends
# the script, with status 124. Runs start from seed 1, so that CI explores the same inputs
# on the same code, as far as the time allows.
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
  remedi_fuzz_scenario_reader remedi_fuzz_master_link remedi_fuzz_mirror -j2 -- --no-print-directory
targets=6
each=$(( seconds / targets )); [ "$each" -ge 1 ] || each=1

artifacts="$build/fuzz-artifacts"
mkdir -p "$artifacts"
# fuzz NAME COMMITTED_CORPUS [libFuzzer options]: new finds go to build-fuzz/fuzz-corpus-NAME.
fuzz() {
  local name="$1" committed="$2"
  shift 2
  local corpus="$build/fuzz-corpus-$name"
  mkdir -p "$corpus"
  echo "fuzz.sh: $name, ${each} s" >&2
  timeout --kill-after=10 $((each + 60)) "$build/fuzz/remedi_fuzz_$name" "$corpus" "$committed" \
    -max_total_time="$each" -seed=1 -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "$@"
}
# libFuzzer exits non-zero on a crash, a leak or a sanitizer report; set -e passes it on.
# The wire format: fuzz/seeds/ holds one valid command and one valid state (mode byte 0x01
# in front).
fuzz wire "$root/fuzz/seeds" -dict="$root/fuzz/wire.dict" -max_len=600
# The sequence filter: sequences with a duplicate, a stale one, a wrap and a reset.
fuzz wire_filter "$root/fuzz/corpus/wire_filter" -max_len=256
# The endpoints (board and PC client) over loopback UDP: link starts, duplicates, stale, a
# wrap, strangers, re-links.
fuzz endpoints "$root/fuzz/corpus/endpoints" -max_len=4096
# The scenario reader: short scenarios of scenarios/ and the texts that once made yaml-cpp
# loop (stuck-parser-*). Reads models/ of this checkout; the input goes through a file
# under /tmp.
fuzz scenario_reader "$root/fuzz/corpus/scenario_reader" -max_len=4096
# The master link's receivers (the arm's and the station's) over loopback UDP: datagrams the
# target seals with a fixed key (fuzz/make_master_link_corpus.py wrote the seeds: sessions,
# replays, a flipped bit, another key, a takeover, the station's welcome), garbage.
fuzz master_link "$root/fuzz/corpus/master_link" -max_len=4096
# The mirror's decoder (what `remedi shadow` reads): garbage and the three datagram kinds,
# seeded by fuzz/corpus/mirror (a valid start, tick and end from the documented layout:
# fuzz/make_mirror_corpus.py wrote them).
fuzz mirror "$root/fuzz/corpus/mirror" -max_len=1024
