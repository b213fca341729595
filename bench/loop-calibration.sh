#!/usr/bin/env bash
# Is compare's uncertainty honest? Draws N synthetic measurement sets from one truth model
# (crosscut synth, seeds 1..N, each with the truth's own replicate noise and measurement
# noise), compares the truth itself and a model that lacks one of its effects against each,
# and prints chi^2/dof per set. Calibrated: against the truth the mean chi^2/dof is near 1
# (within [0.7, 1.5]) with the spread of a chi^2 of that many degrees of freedom; against
# the model that lacks the effect it is >= 5. Exit 0 when both hold.
#
#   bench/loop-calibration.sh --sets 20 --scale smoke                 # the lifting cylinder
#   bench/loop-calibration.sh --preset sphere-drop --sets 20          # seconds (CI)
set -euo pipefail
trap 'echo "loop-calibration: failed; see $log" >&2' ERR
here="$(cd "$(dirname "$0")/.." && pwd)"
crosscut="$here/build/client/crosscut"
sets=20 scale=smoke replicates=3 repeats=3 dir="" preset=cylinder jobs=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --crosscut) crosscut="$2"; shift 2 ;;
    --sets) sets="$2"; shift 2 ;;
    --scale) scale="$2"; shift 2 ;;
    --replicates) replicates="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --preset) preset="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --dir) dir="$2"; shift 2 ;;
    *) echo "loop-calibration: unknown option $1" >&2; exit 2 ;;
  esac
done
paper='normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.9) rolling=rolling_epsd(mu_r=0.69) adhesion=adhesion_constant(f=0.58,distance_fraction=0.5) body=gravity'
case "$preset" in
  cylinder)  # the paper's model; the lacking one has no rolling resistance
    truth="$paper"
    lacking='normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.9) adhesion=adhesion_constant(f=0.58,distance_fraction=0.5) body=gravity'
    conditions="$here/data/conditions/lab-cylinder.csv"
    noise='repose_angle_deg=1.0,bulk_density_kg_m3=20' ;;
  sphere-drop)  # deterministic runs: the measurement noise alone; the lacking model has no wall adhesion
    truth='normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.9) adhesion=adhesion_wall(f=0.58) body=gravity'
    lacking='normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.9) body=gravity'
    conditions="$here/data/conditions/sphere-drop.csv"
    noise='restitution=0.01,rebound_height_m=0.0005' ;;
  *) echo "loop-calibration: --preset must be cylinder or sphere-drop" >&2; exit 2 ;;
esac
[[ -n "$dir" ]] || dir="$(mktemp -d /tmp/crosscut-calibration.XXXXXX)"
mkdir -p "$dir"
# The truth's runs and the comparisons live in separate files, as in a blind trial.
truth_db="$dir/truth.db" model_db="$dir/model.db"
rm -f "$truth_db"* "$model_db"*
log="$dir/log.txt"
: > "$log"
cc() { "$crosscut" --log-level warn "$@" 2>> "$log"; }
cc model save truth "$truth" --db "$model_db" > /dev/null
cc model save lacking "$lacking" --parent truth --db "$model_db" > /dev/null
field() { grep -o "\"$1\": [-0-9.e+]*" | head -1 | sed 's/.*: //'; }
start=$(date +%s)
printf "%4s  %6s  %14s  %16s\n" set dof "chi2/dof truth" "chi2/dof lacking" > "$dir/sets.txt"
for s in $(seq 1 "$sets"); do
  cc synth --truth "$truth" --conditions "$conditions" --noise "$noise" --seed "$s" \
    --scale "$scale" --repeats "$repeats" --jobs "$jobs" --db "$truth_db" --out "$dir/set-$s.csv" --quiet
  cc measurements import "$dir/set-$s.csv" --name "set-$s" --db "$model_db"
  t=$(cc compare --model truth --measurements "set-$s" --scale "$scale" --replicates "$replicates" \
        --jobs "$jobs" --db "$model_db" --format json --quiet)
  l=$(cc compare --model lacking --measurements "set-$s" --scale "$scale" --replicates "$replicates" \
        --jobs "$jobs" --db "$model_db" --format json --quiet)
  printf "%4d  %6s  %14.3f  %16.3f\n" "$s" "$(echo "$t" | field dof)" "$(echo "$t" | field chi2_per_dof)" \
    "$(echo "$l" | field chi2_per_dof)" | tee -a "$dir/sets.txt" >&2
done
elapsed=$(( $(date +%s) - start ))
# Over the sets: the mean of chi^2/dof against the truth, its sample sd against the chi^2
# distribution's sqrt(2 / dof), a Kolmogorov-Smirnov test of the sets' chi^2 against the
# chi^2 distribution of their dof (even dof: its CDF in closed form), and the smallest
# chi^2/dof against the lacking model.
awk -v preset="$preset" -v scale="$scale" -v elapsed="$elapsed" -v repeats="$repeats" \
    -v replicates="$replicates" '
  function chi2_cdf(x, k,   j, term, sum) {  # k even
    term = 1; sum = 1
    for (j = 1; j < k / 2; j++) { term *= (x / 2) / j; sum += term }
    return 1 - exp(-x / 2) * sum }
  NR > 1 { n++; dof = $2; x[n] = $3; sum += $3; if (n == 1 || $4 < lmin) lmin = $4; lsum += $4 }
  END {
    mean = sum / n; for (k = 1; k <= n; k++) ss += (x[k] - mean) ^ 2
    sd = sqrt(ss / (n - 1)); expected_sd = sqrt(2 / dof)
    # KS: the sorted chi^2 values against the chi^2 CDF; 1.36 / sqrt(n) at 5 %.
    for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (x[j] < x[i]) { t = x[i]; x[i] = x[j]; x[j] = t }
    ks = -1
    if (dof % 2 == 0) {
      ks = 0
      for (i = 1; i <= n; i++) {
        f = chi2_cdf(x[i] * dof, dof); lo = f - (i - 1) / n; hi = i / n - f
        if (lo > ks) ks = lo; if (hi > ks) ks = hi }
    }
    ks_critical = 1.36 / sqrt(n)
    # An odd dof has no closed-form CDF here: no KS test, and no pass.
    ok = mean >= 0.7 && mean <= 1.5 && lmin >= 5 && ks >= 0 && ks <= ks_critical
    printf "%s at %s: %d sets of %d rows (synth --repeats %d, compare --replicates %d), %d s\n", \
      preset, scale, n, dof, repeats, replicates, elapsed
    printf "against the truth: mean chi2/dof %.3f +/- %.3f (SE over the sets), sd %.3f where a chi2 of %d dof gives %.3f\n", \
      mean, sd / sqrt(n), sd, dof, expected_sd
    printf "Kolmogorov-Smirnov against the chi2 distribution of %d dof: D = %.3f (5 %% critical value %.3f)\n", dof, ks, ks_critical
    printf "against the model that lacks the effect: chi2/dof %.1f on average, %.1f at the least\n", lsum / n, lmin
    printf "{\"preset\": \"%s\", \"scale\": \"%s\", \"sets\": %d, \"dof\": %d, \"mean_chi2_per_dof\": %.4f, \"sd_chi2_per_dof\": %.4f, \"expected_sd\": %.4f, \"ks_d\": %.4f, \"ks_critical\": %.4f, \"lacking_min_chi2_per_dof\": %.2f, \"pass\": %s}\n", \
      preset, scale, n, dof, mean, sd, expected_sd, ks, ks_critical, lmin, ok ? "true" : "false"
    exit ok ? 0 : 1 }' "$dir/sets.txt"
