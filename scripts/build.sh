#!/usr/bin/env bash
# Installs missing Debian packages, then configures and builds the twin in build/ (Release).
# With ccache (installed by install-deps.sh) a fresh clone rebuilds from the cache: the
# base directory makes its paths relative, so clones in other folders share entries.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install-deps.sh"
launcher=()
if command -v ccache >/dev/null 2>&1; then
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}"
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" >/dev/null
cmake --build "$root/build" -j"$(nproc)" -- --no-print-directory "$@"
