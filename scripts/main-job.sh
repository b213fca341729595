#!/usr/bin/env bash
# The README's first command: install dependencies, build, run the main job.
# Until the sweep service exists the main job is the validation suite's fast cases and
# a real DEM run: the 20k benchmark problem, with its figures printed.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
bash scripts/build.sh
./build/client/crosscut validate --filter restitution_hysteretic
./build/client/crosscut bench --problem 20k --threads "$(nproc)" --runs 1 --settle-steps 5000 --timed-steps 2000 --liggghts off
