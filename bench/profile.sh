#!/usr/bin/env bash
# Where a bench80k step goes (docs/performance.md, "Where a step goes"): samples
# `crosscut bench --problem 80k` with perf (Debian's `linux-perf`; the CPU clock, which a
# VM without hardware counters still has) and sums the samples by part of the step:
#   pair forces      the pair gather and the contact effects' blocks
#   wall forces      the wall gather and blocks
#   neighbour build  grid, pair and wall candidate lists, re-sort, rebuild test
#   integration      the kicks and the drift, the cross-chunk reaction sweep
#   threading        oneTBB's scheduler (waiting and stealing included)
#   other            set-up, the initial state's reading, libc
#   bash bench/profile.sh [--crosscut PATH] [--threads 2] [--problem 80k] [--dir DIR]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cli="$here/build/client/crosscut" threads=2 problem=80k dir=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --crosscut) cli="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --problem) problem="$2"; shift 2 ;;
    --dir) dir="$2"; shift 2 ;;
    *) echo "profile.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
command -v perf >/dev/null || { echo "profile.sh: needs perf (apt-get install linux-perf)" >&2; exit 2; }
[[ -n "$dir" ]] || dir="$(mktemp -d /tmp/crosscut-profile.XXXXXX)"
mkdir -p "$dir"
data="$dir/perf-$problem-t$threads.data"
# Only crosscut: the LIGGGHTS comparison is `crosscut bench`'s own job (docs/performance.md).
perf record -e cpu-clock -F 999 -o "$data" -- \
  "$cli" bench --problem "$problem" --threads "$threads" --runs 1 --liggghts off \
  >"$dir/bench.txt" 2>"$dir/bench.log"
perf report -i "$data" --no-children --sort symbol --stdio 2>/dev/null >"$dir/report.txt"
python3 - "$dir/report.txt" <<'EOF'
import re, sys
parts = [  # first match wins
    ("neighbour build", r"Rebuild|BuildGrid|BuildPairs|BuildWallCandidates|NeedsRebuild|Permute|Morton|RefreshPositionRadius|IndexOfId|std::sort|__introsort|__insertion_sort"),
    ("wall forces", r"GatherWallContacts|FlushWallBlock|EndWallContacts"),
    ("pair forces", r"GatherPairContacts|FlushPairBlock|ComputeForces|::Compute$|::Compute\b"),
    ("reactions, body forces, kick and drift", r"FinishForcesAndKick|Drift|StepOnce|AddForces"),
    ("threading", r"tbb|sched_yield|futex|0x[0-9a-f]+$"),
]
totals, unmatched = {name: 0.0 for name, _ in parts}, {}
other = 0.0
for line in open(sys.argv[1]):
    m = re.match(r"\s*([0-9.]+)%\s+\[[.k]\]\s+(.*?)(\s+-\s+-)?\s*$", line)
    if not m:
        continue
    share, symbol = float(m.group(1)), m.group(2).strip()
    for name, pattern in parts:
        if re.search(pattern, symbol):
            totals[name] += share
            break
    else:
        other += share
        unmatched[symbol] = unmatched.get(symbol, 0.0) + share
for name, _ in parts:
    print(f"{name:>40}: {totals[name]:5.1f} %")
print(f"{'other':>40}: {other:5.1f} %")
print("largest of other:", "; ".join(f"{s} {v:.1f} %" for s, v in
      sorted(unmatched.items(), key=lambda kv: -kv[1])[:6]))
EOF
echo "profile.sh: perf data and report in $dir" >&2
