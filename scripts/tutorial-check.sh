#!/usr/bin/env bash
# The tutorial's premise (docs/loop-tutorial.md): both shipped sets import, and the bare
# model fails on each (chi^2/dof >= 5) at smoke. The full tutorial (its diagnoses and fits,
# some 6 minutes) is run by hand; this keeps its data sets valid on every build. It does
# not read the sealed truths.
#   bash scripts/tutorial-check.sh CROSSCUT
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cli="$1"
dir="$(mktemp -d /tmp/crosscut-tutorial.XXXXXX)"
trap 'rm -rf "$dir"' EXIT
db="$dir/tutorial.db"
"$cli" model save bare "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.6) body=gravity" --db "$db" > /dev/null
for set in lab-a lab-b; do
  "$cli" measurements import "$here/data/tutorial/$set.csv" --name "$set" --db "$db" > /dev/null
  json="$("$cli" compare --model bare --measurements "$set" --db "$db" --format json 2> "$dir/log")" || {
    tail -5 "$dir/log" >&2; exit 1; }
  chi="$(sed -n 's/.*"chi2_per_dof": \([0-9.eE+-]*\).*/\1/p' <<< "$json" | head -1)"
  awk -v c="$chi" -v s="$set" 'BEGIN { if (c == "" || c + 0 < 5) { printf "tutorial: %s chi2/dof %s below 5\n", s, c; exit 1 }
    printf "tutorial: bare on %s: chi2/dof %s\n", s, c }'
done
