#!/usr/bin/env bash
# The contact laws' lane kernels on an instruction set other than the main build's
# (docs/performance.md, "Contact effects in lanes"). Each ISA has its own lane width (2 with
# SSE2, where coulomb_spring and rolling_epsd keep their scalar law; 4 with AVX2; 8 with
# AVX-512), so each is a path of its own: this builds crosscut and its unit tests for ISA
# into build-ISA/ and runs there the effects' block tests (every contact effect the same
# bits in a full block as alone), the determinism cases (1, 2 and 4 threads) and the golden
# record of the smoke cutter and cylinder. A CPU without the instruction set is said so and
# skipped.
#   bash scripts/isa-check.sh [baseline|x86-64-v3|x86-64-v4]     (default x86-64-v3)
set -euo pipefail
cd "$(dirname "$0")/.."
isa="${1:-x86-64-v3}"
case "$isa" in
  baseline) flag=sse2 ;;
  x86-64-v3) flag=avx2 ;;
  x86-64-v4) flag=avx512f ;;
  *) echo "isa-check: ISA=$isa must be baseline, x86-64-v3 or x86-64-v4" >&2; exit 2 ;;
esac
if ! grep -qw "$flag" /proc/cpuinfo; then
  echo "isa-check: this CPU has no $flag; the $isa lanes are not checked here"
  exit 0
fi
dir="build-$isa"
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release -DCROSSCUT_ISA="$isa" >/dev/null
# The build's output goes to a file, shown when the build fails.
if ! cmake --build "$dir" -j"$(nproc)" --target crosscut crosscut_tests >"$dir/isa-check-build.log" 2>&1; then
  tail -40 "$dir/isa-check-build.log" >&2
  echo "isa-check: the $isa build failed (whole output: $dir/isa-check-build.log)" >&2
  exit 1
fi
"$dir/tests/crosscut_tests" --gtest_brief=1 \
  --gtest_filter='EffectLanes.*:HystereticLinear*:CoulombSpring*:RollingEpsd*:RollingConstant*:LinearDashpot*'
"$dir/client/crosscut" --log-level warn validate --filter determinism_
CROSSCUT_CLI="$dir/client/crosscut" bash scripts/golden.sh check quick
echo "isa-check: $isa: the lanes give the scalar laws' bits"
