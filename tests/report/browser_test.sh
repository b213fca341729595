#!/usr/bin/env bash
# The HTML reports in a real browser (docs/report.md): a small cutter sweep, a sphere-drop
# sweep, and the loop on synthetic drops with a hidden air drag (compare, diagnose, fit,
# history) are run, the paper's calibration equations optimised, each reported, rendered by headless Chromium, and checked by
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
# Seeds 8 and 9 put a 15 mm particle in the lot at both apertures, so every figure has
# every series at both levels (at 1 d_max a smoke stroke's lot held one in 4 seeds of 10),
# but the one without the FSE: no 13.3 mm particle headed between the lips at 1 d_max, so
# that group has no point there.
seeds: {policy: paired, first: 8}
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
  --expect fig-delimitation-aperture_mm=5:2 --expect fig-fse-free-aperture_mm=5:* --height 3200
python3 "$check" --chromium "$chromium" --html "$dir/drops.html" --png "$dir/report-observables.png" \
  --expect fig-response-impact_speed_m_s=1:4 --expect fig-response-rebound_ratio=1:4 \
  --expect fig-response-restitution=1:4 --height 1800
# The loop's pages: ten drop rows (data/conditions/drops.csv) measured on a model with air drag.
bare="normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.6) body=gravity"
loop=(--db "$dir/loop.db")
"$cli" synth --truth "$bare body=air_drag(air_density=4.3)" --conditions "$here/data/conditions/drops.csv" \
  --noise impact_speed_m_s=0.01,rebound_ratio=0.002 --seed 3 --db "$dir/truth.db" --out "$dir/drops.csv" --quiet
"$cli" model save bare "$bare" "${loop[@]}" > /dev/null
"$cli" measurements import "$dir/drops.csv" --name drops "${loop[@]}" > /dev/null
"$cli" compare --model bare --measurements drops "${loop[@]}" --quiet > /dev/null
"$cli" diagnose --model bare --measurements drops --candidates air_drag,adhesion_wall,capillary_bridge \
  --replicates 1 --report "$dir/diagnose.html" "${loop[@]}" --quiet > /dev/null
"$cli" fit --model bare --add air_drag --measurements drops --save dragged "${loop[@]}" --quiet > /dev/null
"$cli" report --compare 1 --out "$dir/compare.html" "${loop[@]}"
"$cli" report --history --out "$dir/history.html" "${loop[@]}"
python3 "$check" --chromium "$chromium" --html "$dir/compare.html" --png "$dir/report-compare.png" \
  --expect fig-z=2:5 --expect fig-measured-sphere_drop.rebound_ratio=2:5 \
  --expect fig-measured-sphere_drop.impact_speed_m_s=2:5 --height 2200
# diagnose weighs the three candidates --candidates names.
python3 "$check" --chromium "$chromium" --html "$dir/diagnose.html" --png "$dir/report-diagnose.png" \
  --expect fig-candidates=1:3 --height 1400
python3 "$check" --chromium "$chromium" --html "$dir/history.html" --png "$dir/report-history.png" \
  --expect fig-history=1:2 --height 900
# The calibration's page from the paper's equations (docs/calibration.md): no simulation.
"$cli" calibrate optimize --report "$dir/calibration.html" > /dev/null 2> "$dir/calibration.log"
python3 "$check" --chromium "$chromium" --html "$dir/calibration.html" --png "$dir/report-calibration.png" \
  --expect fig-response-lifting_cylinder.repose_angle_deg=3:22 \
  --expect fig-response-draw_down.internal_friction_angle_deg=3:22 --expect fig-desirability=3:22 \
  --height 2600
if [[ -n "$docs" ]]; then
  cp "$dir"/report-*.png "$docs/"
  echo "browser_test: screenshots in $docs"
fi
