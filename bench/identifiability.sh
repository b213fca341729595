#!/usr/bin/env bash
# Blind trials of diagnose and fit (docs/diagnose.md): hidden effects drawn by the
# benchmark over the bare model, measured on the sphere drops and rolls
# (data/conditions/spheres.csv), diagnosed and fitted without the truth.
#   bash bench/identifiability.sh [--trials N] [--seed S] [--crosscut PATH] [--dir DIR]
#     [--min-rate R] [--max-alarms A] [--levels L,...] [--effects E,...]
#     [--conditions FILE[,FILE...]] [--base SPEC] [--noise OBS=SD,...] [--scale S] [--replicates R]
# The last five default to the sphere tests over the bare model (one replicate: the sphere
# scenarios are deterministic). With lab rows, give replicates (their fills are random)
# and a base with a rolling law (without one the heap spreads flat): docs/diagnose.md,
# "What is not done yet", has the command for the sphere tests and the tiny cylinder
# together (--conditions data/conditions/spheres.csv,data/conditions/lab-tiny.csv).
# Prints crosscut identifiability's figures as JSON (the table and confusion matrix:
# run the command without --format json); exits non-zero when the
# identification rate is below R (default 0.75) or the decoys' false-alarm rate above A
# (default 0.1). CI runs 6 trials (tests/CMakeLists.txt); docs/diagnose.md has 40.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
trials=6 seed=1 cli="$here/build/client/crosscut" dir="" min_rate=0.75 max_alarms=0.1
levels="" effects=""
conditions="$here/data/conditions/spheres.csv"
base="normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.6) body=gravity"
noise="impact_speed_m_s=0.01,rebound_ratio=0.002,rebound_spin_rad_s=0.2,rolling_speed_m_s=0.005,roll_distance_m=0.01,contact_speed_m_s=0.005,separation_speed_m_s=0.005"
scale="smoke" replicates=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --trials) trials="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --crosscut) cli="$2"; shift 2 ;;
    --dir) dir="$2"; shift 2 ;;
    --min-rate) min_rate="$2"; shift 2 ;;
    --max-alarms) max_alarms="$2"; shift 2 ;;
    --levels) levels="$2"; shift 2 ;;    # each effect at these strengths instead of draws
    --levels=*) levels="${1#--levels=}"; shift ;;  # the form for levels that start with -
    --effects) effects="$2"; shift 2 ;;
    --conditions) conditions="$2"; shift 2 ;;
    --base) base="$2"; shift 2 ;;
    --noise) noise="$2"; shift 2 ;;
    --scale) scale="$2"; shift 2 ;;
    --replicates) replicates="$2"; shift 2 ;;
    *) echo "identifiability.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ -n "$dir" ]] || dir="$(mktemp -d /tmp/crosscut-identifiability.XXXXXX)"
args=(identifiability --base "$base" --conditions "$conditions" --noise "$noise"
      --seed "$seed" --scale "$scale" --replicates "$replicates")
if [[ -n "$levels" ]]; then args+=("--levels=$levels"); else args+=(--trials "$trials"); fi
[[ -n "$effects" ]] && args+=(--effects "$effects")
json="$("$cli" "${args[@]}" --out "$dir/trials" --format json 2> "$dir/log")" || {
  tail -20 "$dir/log" >&2; exit 1; }
echo "$json"
rate="$(sed -n 's/.*"identification_rate": \([0-9.eE+-]*\).*/\1/p' <<< "$json")"
alarms="$(sed -n 's/.*"false_alarm_rate": \([0-9.eE+-]*\|null\).*/\1/p' <<< "$json")"
[[ "$alarms" == "null" ]] && alarms=0
awk -v r="$rate" -v a="$alarms" -v mr="$min_rate" -v ma="$max_alarms" 'BEGIN {
  if (r == "" || r + 0 < mr) { printf "identifiability: rate %s below %s\n", r, mr; exit 1 }
  if (a + 0 > ma) { printf "identifiability: false alarms %s above %s\n", a, ma; exit 1 }
  printf "identifiability: rate %s >= %s, false alarms %s <= %s\n", r, mr, a, ma }'
