#!/usr/bin/env bash
# The bit-identical record of crosscut's figures (docs/golden/README.md):
#   bash scripts/golden.sh check [quick|full]    compare this build's figures with docs/golden/
#   bash scripts/golden.sh record [quick|full]   rewrite docs/golden/ from this build
# quick: the smoke cutter and the smoke lifting cylinder (about 90 s on 2 cores);
# full adds every validation case (2 min) and the paper preset at smoke (6 min).
# A structural change must leave every file byte-identical; a change of physics re-records
# them in the same commit, with the figures' change explained in its message.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-check}
depth=${2:-quick}
[[ $mode == check || $mode == record ]] || { echo "golden.sh: mode=$mode must be check or record" >&2; exit 2; }
[[ $depth == quick || $depth == full ]] || { echo "golden.sh: depth=$depth must be quick or full" >&2; exit 2; }
cli=${CROSSCUT_CLI:-build/client/crosscut}
[[ -x $cli ]] || { echo "golden.sh: no $cli; build first (bash scripts/build.sh)" >&2; exit 2; }
record=docs/golden
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# name, then the command whose stdout is the record.
cases=(
  "cutter-smoke-seed1.json|sim cutter --scale smoke --seed 1 --format json"
  "lifting-cylinder-smoke-seed1.json|sim lifting_cylinder --scale smoke --seed 1 --format json"
)
if [[ $depth == full ]]; then
  cases+=(
    "validate.json|validate --format json"
    "paper-preset-smoke.json|run --preset paper --scale smoke --replicates 3 --quiet --db $work/run.db --format json"
  )
fi

failed=0
for entry in "${cases[@]}"; do
  name=${entry%%|*}
  read -r -a args <<<"${entry#*|}"
  "$cli" "${args[@]}" >"$work/$name.raw" 2>"$work/$name.log" ||
    { echo "golden.sh: crosscut ${args[*]} failed:" >&2; tail -5 "$work/$name.log" >&2; exit 1; }
  # The wall-clock time is the one field that differs between two runs of one binary.
  sed -E 's/"wall_seconds": ?[-+0-9.eE]+,? ?//g' "$work/$name.raw" >"$work/$name"
  if [[ $mode == record ]]; then
    mkdir -p "$record"
    cp "$work/$name" "$record/$name"
    echo "golden.sh: recorded $record/$name"
  elif cmp -s "$work/$name" "$record/$name"; then
    echo "golden.sh: $name is bit-identical"
  else
    echo "golden.sh: $name differs from $record/$name:"
    diff <(tr ',' '\n' <"$record/$name") <(tr ',' '\n' <"$work/$name") | head -20 || true
    failed=1
  fi
done
exit $failed
