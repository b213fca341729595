#!/usr/bin/env bash
# Fuzzes crosscut's readers with libFuzzer under AddressSanitizer and UndefinedBehavior-
# Sanitizer (Debian's clang): the scene file, the sweep spec, the equations and goals
# files, the measurement CSV and every request message of the server (tests/fuzz/).
# Builds build-fuzz/ (clang, CROSSCUT_FUZZ=ON), then runs each target for --runs inputs
# from its kept corpus (tests/fuzz/corpus/TARGET) and prints one line a target: inputs,
# seconds, inputs/s, coverage, corpus size, findings. A finding (crash, hang, leak,
# sanitizer report) is copied into tests/fuzz/corpus/TARGET/ as a regression case, which
# `ctest -L fuzz` replays in every build; fix it, then keep the file.
#
# Usage: scripts/fuzz.sh [--runs N] [--targets "scene rpc ..."] [--build DIR]
# Outside CI: a million inputs a target take about an hour on 2 cores (docs/reliability.md).
set -euo pipefail
cd "$(dirname "$0")/.."
runs=1000000
targets="scene sweep_spec equations measurements rpc"
build=build-fuzz
while (($#)); do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --targets) targets="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    *) echo "fuzz.sh: unknown argument $1 (--runs N, --targets LIST, --build DIR)" >&2; exit 2 ;;
  esac
done
command -v clang++ > /dev/null || { echo "fuzz.sh: clang++ not found; apt-get install clang" >&2; exit 2; }
flags="-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g"
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCROSSCUT_FUZZ=ON \
    -DCMAKE_CXX_FLAGS="$flags" > "$build.configure.log"
fi
names=()
for t in $targets; do names+=("crosscut_fuzz_$t"); done
cmake --build "$build" -j"$(nproc)" --target "${names[@]}" > "$build.build.log"
work="$build/fuzz-work"
mkdir -p "$work"
status=0
printf '%-13s %9s %8s %9s %7s %7s %s\n' target inputs seconds inputs/s cov corpus findings
for t in $targets; do
  mkdir -p "$work/$t/corpus" "$work/$t/artifacts"
  log="$work/$t/fuzz.log"
  # The server keeps gRPC's and its own caches across inputs: per-input leak checks there
  # report those and scan the whole heap each time (a third of the speed). Leaks are
  # checked in the readers, which keep nothing.
  leaks=1
  [[ "$t" == rpc ]] && leaks=0
  start=$SECONDS
  set +e
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "$build/tests/fuzz/crosscut_fuzz_$t" -runs="$runs" -max_len=4096 -timeout=30 -rss_limit_mb=4096 \
    -print_final_stats=1 -detect_leaks=$leaks -artifact_prefix="$work/$t/artifacts/" \
    "$work/$t/corpus" "tests/fuzz/corpus/$t" > "$log" 2>&1
  rc=$?
  set -e
  seconds=$((SECONDS - start))
  done_line=$(grep -E '^#[0-9]+.*(DONE|pulse|NEW|REDUCE)' "$log" | tail -1 || true)
  cov=$(sed -nE 's/.*cov: ([0-9]+).*/\1/p' <<< "$done_line")
  inputs=$(sed -nE 's/^stat::number_of_executed_units: *([0-9]+).*/\1/p' "$log" | tail -1)
  corpus=$(find "$work/$t/corpus" -type f | wc -l)
  # crash-, timeout-, oom- and leak- files are findings; slow-unit- files (over 10 s, often
  # only a starved CPU) are kept as corpus but are not.
  findings=0
  for a in "$work/$t/artifacts"/*; do
    [[ -f "$a" ]] || continue
    [[ "$(basename "$a")" == slow-unit-* ]] || findings=$((findings + 1))
    cp "$a" "tests/fuzz/corpus/$t/"
  done
  ((rc == 0 && findings == 0)) || status=1
  printf '%-13s %9s %8s %9s %7s %7s %s\n' "$t" "${inputs:-?}" "$seconds" \
    "$(( ${inputs:-0} / (seconds > 0 ? seconds : 1) ))" "${cov:-?}" "$corpus" \
    "$findings$( ((rc != 0)) && echo " (exit $rc, log $log)")"
done
exit $status
