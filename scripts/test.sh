#!/usr/bin/env bash
# The README's second command: build (if needed) and run every test under ctest, then the
# contact laws' AVX2 lanes in an AVX2 build of their own (scripts/isa-check.sh; skipped on a
# CPU without AVX2).
set -euo pipefail
cd "$(dirname "$0")/.."
[[ -x build/client/crosscut ]] || bash scripts/build.sh
cmake --build build -j"$(nproc)" >/dev/null
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 1200
bash scripts/isa-check.sh x86-64-v3
