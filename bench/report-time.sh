#!/usr/bin/env bash
# How long `crosscut report` takes on the main job's sweep (docs/report.md; goal: under 2 s):
# the median of 5 runs on out/crosscut-run.db, which the README's first command makes.
#   bash bench/report-time.sh [--crosscut PATH] [--db FILE]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cli="$here/build/client/crosscut" db="$here/out/crosscut-run.db"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --crosscut) cli="$2"; shift 2 ;;
    --db) db="$2"; shift 2 ;;
    *) echo "report-time.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ -f "$db" ]] || { echo "report-time.sh: no $db: run scripts/main-job.sh first" >&2; exit 1; }
dir="$(mktemp -d /tmp/crosscut-report-time.XXXXXX)"
trap 'rm -rf "$dir"' EXIT
cp "$db" "$dir/run.db"  # the report reads through an embedded server, which locks its DB
times=()
for k in 1 2 3 4 5; do
  start=$(date +%s%N)
  "$cli" report 1 --db "$dir/run.db" --out "$dir/report.html" 2> /dev/null
  end=$(date +%s%N)
  times+=("$(awk -v ns=$(( end - start )) 'BEGIN { printf "%.3f", ns / 1e9 }')")
done
median="$(printf '%s\n' "${times[@]}" | sort -g | sed -n 3p)"
echo "report-time: sweep 1 of $db ($(stat -c %s "$dir/report.html") bytes): median $median s of 5 (wall, the process included)"
awk -v m="$median" 'BEGIN { exit (m < 2.0) ? 0 : 1 }' || { echo "report-time: above 2 s" >&2; exit 1; }
