#!/usr/bin/env bash
# The README's second command: build (if needed) and run every test under ctest, then the
# contact laws' lanes on a second instruction set in a build of their own
# (scripts/isa-check.sh): the portable baseline when the main build is wider (it is this
# CPU's widest by default, CROSSCUT_ISA=host), else AVX2 (skipped on a CPU without it).
set -euo pipefail
cd "$(dirname "$0")/.."
[[ -x build/client/crosscut ]] || bash scripts/build.sh
cmake --build build -j"$(nproc)" >/dev/null
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 1200
built="$(sed -n 's/^CROSSCUT_ISA_BUILT:INTERNAL=//p' build/CMakeCache.txt)"
if [[ "$built" == baseline ]]; then
  bash scripts/isa-check.sh x86-64-v3
else
  bash scripts/isa-check.sh baseline
fi
