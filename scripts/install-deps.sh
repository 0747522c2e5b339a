#!/usr/bin/env bash
# Installs the Debian packages the twin builds and tests with. Idempotent: when every
# package is present it prints nothing and exits 0. Needs root (or sudo) only when
# something is missing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  ccache                 # compiler cache: a fresh clone (CI) rebuilds from it
  libmujoco-dev          # the plant: MuJoCo 2.2.2
  libqhull-dev           # Debian's mujoco CMake config names /usr/include/libqhull_r
  libeigen3-dev          # fixed-size linear algebra in the controller
  liburdfdom-dev         # the controller's robot model from URDF
  libosmesa6-dev         # offscreen rendering, no display
  libpng-dev             # PNG snapshots
  libyaml-cpp-dev        # scenario files
  catch2                 # unit tests (v2, catch2/catch.hpp)
  libbenchmark-dev       # benchmarks
  libcli11-dev           # the remedi command line
  nlohmann-json3-dev     # summary.json and the JSON printed by remedi fk
  ffmpeg                 # H.264 video encoding
  clang libclang-rt-14-dev  # libFuzzer target of the wire protocol (scripts/fuzz.sh)
  libsodium-dev          # the board link's optional MAC (HMAC-SHA512-256) and session ids
  libjs-dygraphs libjs-three  # the run report's plots and 3D replay, inlined (docs/report.md)
  chromium               # the report's tests open it headless (and scripts/report-screenshot.sh)
  slurm-wlm munge        # remedi sweep --slurm: a one-node Slurm for its test (scripts/slurm-local.sh)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
