#!/usr/bin/env bash
# The README's second command: build (if needed) and run every test under ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
[[ -x build/client/crosscut ]] || bash scripts/build.sh
cmake --build build -j"$(nproc)" >/dev/null
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 1200
