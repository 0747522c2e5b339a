#!/usr/bin/env bash
# The whole test suite: build, then every test through CTest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh"
cd "$root/build"
# The tests' scratch folder (tests/CMakeLists.txt: TMPDIR of every test): this run's only.
rm -rf test-tmp && mkdir test-tmp
ctest --output-on-failure -j"$(nproc)" "$@"
