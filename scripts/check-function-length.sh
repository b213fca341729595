#!/usr/bin/env bash
# Fails when a function (or lambda) in dem/, server/, worker/ or db/ is longer than the
# style's outer limit of 150 lines (docs/STYLE.md), naming each with its file and line.
# Functions are found by universal-ctags, which knows where each C++ function ends.
set -euo pipefail
cd "$(dirname "$0")/.."
limit=${1:-150}
# Debian's universal-ctags installs ctags-universal (and ctags through alternatives).
ctags=$(command -v ctags-universal || command -v ctags) ||
  { echo "check-function-length: ctags not found (apt-get install universal-ctags)" >&2; exit 2; }
[[ $("$ctags" --version) == *"Universal Ctags"* ]] ||
  { echo "check-function-length: ctags must be Universal Ctags (apt-get install universal-ctags)" >&2; exit 2; }
functions=$("$ctags" -R -x --languages=C++ --kinds-C++=f --_xformat='%{end} %n %F %N' -f - dem server worker db)
# A run that finds no functions (ctags without end lines, a moved tree) must not pass.
if (($(awk '$1 != ""' <<<"$functions" | wc -l) < 100)); then
  echo "check-function-length: ctags found under 100 functions with end lines; cannot check" >&2
  exit 2
fi
report=$(awk -v limit="$limit" '$1 != "" && $1 - $2 + 1 > limit {
    name = $4 ~ /^__anon/ ? "a lambda" : $4
    printf "%s:%d: %s is %d lines, over the limit of %d\n", $3, $2, name, $1 - $2 + 1, limit
  }' <<<"$functions" | sort)
if [[ -n "$report" ]]; then
  echo "$report"
  echo "check-function-length: $(wc -l <<<"$report") function(s) over $limit lines; split them along their responsibilities"
  exit 1
fi
echo "check-function-length: every function in dem/ server/ worker/ db/ is at most $limit lines"
