#!/usr/bin/env bash
# The README's first command: install dependencies, build, run the main job.
# Until the sweep service exists the main job is the baseline cutter of the paper at the
# smoke preset, in triplicate: the extraction table by size group (paper Eq. 1) and the
# grade bias (paper Table 8), then the fast validation cases. It fails on a failed run
# or a mass balance that does not close.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
bash scripts/build.sh
./build/client/crosscut sim cutter --aperture 60 --edge-angle 70 --cutter-angle 60 --velocity 45 --feed 73 \
  --scale smoke --seed 1 --replicates 3
./build/client/crosscut validate --filter restitution_hysteretic
