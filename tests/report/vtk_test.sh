#!/usr/bin/env bash
# The cutter's ParaView output read back by an XML parser (check_vtk.py): a smoke run with
# frames every 0.25 s, in ascii and in binary.
#   bash tests/report/vtk_test.sh CROSSCUT
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
cli="$1"
dir="$(mktemp -d /tmp/crosscut-vtk.XXXXXX)"
trap 'rm -rf "$dir"' EXIT
for format in ascii binary; do
  "$cli" sim cutter --scale smoke --threads 2 --vtk "$dir/$format" --vtk-interval 0.25 \
    --vtk-format "$format" > /dev/null
  python3 "$here/tests/report/check_vtk.py" "$dir/$format"
done
