#!/usr/bin/env bash
# The README's first command: install dependencies, build, run the main job.
# The main job is the paper's sweep (its Table 2: 5 cutter parameters x 5 levels x 3
# replicates = 75 runs) at the smoke preset, through the sweep service embedded on
# loopback (server, workers, SQLite file out/crosscut-run.db): it prints the extraction
# table by size group (paper Eq. 1), the grade-bias table (paper Table 8) and Gy's
# delimitation / retention table, and fails if any job failed (a mass balance that did
# not close fails its job).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
bash scripts/build.sh
mkdir -p out
rm -f out/crosscut-run.db out/crosscut-run.db-wal out/crosscut-run.db-shm
./build/client/crosscut run --preset paper --scale smoke --db out/crosscut-run.db
./build/client/crosscut validate --filter restitution_hysteretic
