#!/usr/bin/env bash
# The HTML reports in a real browser (issue: results people look at): a small cutter sweep
# and a sphere-drop sweep are run, reported, rendered by headless Chromium, and checked by
# check_report.py: nothing logged to the console, nothing fetched, not blank, and each
# expected figure there with its series and points.
#   bash tests/report/browser_test.sh CROSSCUT [--docs DIR]   (--docs: keep the screenshots)
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
cli="$1"; shift
docs=""
[[ "${1:-}" == "--docs" ]] && docs="$2"
chromium="$(command -v chromium || command -v chromium-browser || true)"
if [[ -z "$chromium" ]]; then
  echo "browser_test: no chromium on PATH: scripts/setup-debian.sh installs Debian's" >&2
  exit 1
fi
dir="$(mktemp -d /tmp/crosscut-report.XXXXXX)"
trap 'rm -rf "$dir"' EXIT
cat > "$dir/cutter.yaml" <<'YAML'
name: two apertures
scenario: cutter
scale: smoke
replicates: 2
design: {kind: one_factor, factors: {aperture_mm: [15, 60]}}
YAML
cat > "$dir/drops.yaml" <<'YAML'
name: sphere drops in dense air
scenario: sphere_drop
model: "normal=hysteretic_linear(restitution=0.5) body=gravity body=air_drag(air_density=10)"
replicates: 2
base: {diameter_mm: 3, max_time_s: 2}
design: {kind: one_factor, factors: {drop_height_m: [0.05, 0.3, 1, 2]}}
YAML
"$cli" run "$dir/cutter.yaml" --db "$dir/cutter.db" --report "$dir/cutter.html" --quiet > /dev/null
"$cli" run "$dir/drops.yaml" --db "$dir/drops.db" --quiet > /dev/null
"$cli" report 1 --db "$dir/drops.db" --out "$dir/drops.html"
check="$here/tests/report/check_report.py"
python3 "$check" --chromium "$chromium" --html "$dir/cutter.html" --png "$dir/report-cutter.png" \
  --expect fig-extraction-aperture_mm=5:2 --expect fig-bias-aperture_mm=1:2 \
  --expect fig-delimitation-aperture_mm=5:2 --height 2600
python3 "$check" --chromium "$chromium" --html "$dir/drops.html" --png "$dir/report-observables.png" \
  --expect fig-response-impact_speed_m_s=1:4 --expect fig-response-rebound_ratio=1:4 \
  --expect fig-response-restitution=1:4 --height 1800
if [[ -n "$docs" ]]; then
  cp "$dir/report-cutter.png" "$dir/report-observables.png" "$docs/"
  echo "browser_test: screenshots in $docs"
fi
