#!/usr/bin/env bash
# The paper's one-factor-at-a-time sweep (its Table 2: five levels of each cutter
# parameter around the baseline A 60 mm, V 45 cm/s, cutter angle 60, edge angle 70,
# 73 t/h), run level by level with `crosscut sim cutter --replicates`, then one
# markdown table per parameter: mean extraction (paper Eq. 1) per size group, the
# grade bias and how many replicates were obstructed.
#   bash scripts/paper-sweep.sh [SCALE=smoke] [REPLICATES=3] [OUTDIR=out/paper-sweep] [THREADS=1]
# PARAMETERS="cutter-angle velocity" runs only those parameters (two such runs with
# different parameters share OUTDIR on a 2-core machine). The baseline level is run once,
# into OUTDIR/baseline.csv, and shared by every parameter's table.
# Until the sweep service (crosscut run) lands, this is how docs/paper-comparison.md
# is made; every row there names the command of its level.
set -euo pipefail
scale=${1:-smoke}
replicates=${2:-3}
outdir=${3:-out/paper-sweep}
threads=${4:-1}
repo=$(cd "$(dirname "$0")/.." && pwd)
crosscut=${CROSSCUT:-$repo/build/client/crosscut}
mkdir -p "$outdir"

declare -A levels=(
  [aperture]="15 22.5 30 45 60"
  [cutter-angle]="20 30 40 50 60"
  [edge-angle]="1 20 35 50 70"
  [velocity]="45 60 75 90 105"
  [feed]="60 73 90 105 120"
)
order=${PARAMETERS:-"aperture cutter-angle edge-angle velocity feed"}
declare -A baseline=([aperture]=60 [cutter-angle]=60 [edge-angle]=70 [velocity]=45 [feed]=73)

for parameter in $order; do
  for level in ${levels[$parameter]}; do
    file="$outdir/$parameter-$level.csv"
    [[ "$level" == "${baseline[$parameter]}" ]] && file="$outdir/baseline.csv"
    [[ -s "$file" ]] && continue
    echo "sweep: --$parameter $level ($scale, $replicates replicates)" >&2
    "$crosscut" --log-level warn sim cutter --scale "$scale" --threads "$threads" --seed 1 \
      --replicates "$replicates" --"$parameter" "$level" --format csv > "$file.tmp"
    mv "$file.tmp" "$file"
  done
done

# One table per parameter. The CSV holds three tables (runs, groups, summary); each
# starts at its header line.
for parameter in $order; do
  echo
  echo "### $parameter ($scale scale, $replicates replicates; extraction % mean +/- sd)"
  echo
  first=1
  for level in ${levels[$parameter]}; do
    file="$outdir/$parameter-$level.csv"
    [[ "$level" == "${baseline[$parameter]}" ]] && file="$outdir/baseline.csv"
    awk -F, -v level="$level" -v param="$parameter" -v scale="$scale" -v reps="$replicates" -v first="$first" '
      /^seed,/ { table = "runs"; next }
      /^ore_size_mm,/ { table = "groups"; next }
      /^quantity,/ { table = "summary"; next }
      table == "runs" { runs++ }
      table == "groups" { size[++g] = $1; cell[g] = sprintf("%.0f +/- %.0f", $6, $7) }
      table == "summary" && $1 == "grade_bias_mean" { bias = $2 }
      table == "summary" && $1 == "runs_obstructed" { obstructed = $2 }
      END {
        if (first == 1) {
          printf "| %s |", param; for (k = 1; k <= g; ++k) printf " %s mm |", size[k];
          printf " bias %% | obstructed | command |\n|---|"; for (k = 1; k <= g; ++k) printf "---|";
          printf "---|---|---|\n";
        }
        printf "| %s |", level; for (k = 1; k <= g; ++k) printf " %s |", cell[k];
        printf " %+.2f | %d/%d | `crosscut sim cutter --scale %s --replicates %s --%s %s` |\n", bias, obstructed, runs, scale, reps, param, level;
      }' "$file"
    first=0
  done
done
