#!/usr/bin/env bash
# The twin's main job: build, then print the init pose (flange, F/T frame and probe tip in
# the arm base frame S0) from the controller's model and from the MuJoCo plant.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh"
echo "init pose, controller model (URDF):"
"$root/build/remedi" fk --init
echo "init pose, plant (MuJoCo on the MJCF):"
"$root/build/remedi" fk --init --plant
