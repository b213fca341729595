#!/usr/bin/env bash
# Eq. 1 without the fundamental sampling error against the brute-force Eq. 1, on the same
# runs (docs/cutter.md, "Eq. 1 without the fundamental sampling error"). For each aperture,
# one `crosscut sim cutter --replicates N` at smoke, then per size group:
#   brute force: Eq. 1 of the summed lot and sample +/- its delete-one-run jackknife SE
#                (pooled as the estimator is; the mean of the runs' ratios is biased for a
#                group of a few particles a run)
#   FSE-free:    Eq. 1 of the summed mouth counts +/- the larger of its delete-one-run
#                jackknife SE and its counting SE (both printed)
#   z = (FSE-free - brute force) / sqrt(SE_b^2 + SE_f^2), agreement where |z| <= 2
#   the SE ratio SE_b / SE_f, which the estimator is for (at least 3 for the two coarsest)
#   bash bench/fse-free.sh [--crosscut PATH] [--dir DIR] [--seeds 40] [--apertures 15,60]
#        [--cuts 1] [--threads 2] [--analyse-only]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cli="$here/build/client/crosscut" dir="" seeds=40 apertures="15,60" cuts=1 threads=2 analyse_only=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --crosscut) cli="$2"; shift 2 ;;
    --dir) dir="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --apertures) apertures="$2"; shift 2 ;;
    --cuts) cuts="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --analyse-only) analyse_only=1; shift ;;
    *) echo "fse-free.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ -n "$dir" ]] || dir="$(mktemp -d /tmp/crosscut-fse-free.XXXXXX)"
mkdir -p "$dir"
IFS=, read -r -a aperture_list <<<"$apertures"
if ((analyse_only == 0)); then
  for a in "${aperture_list[@]}"; do
    out="$dir/cutter-A$a-cuts$cuts.json"
    echo "fse-free.sh: aperture $a mm, $seeds seeds, $cuts stroke(s) -> $out" >&2
    "$cli" sim cutter --scale smoke --aperture "$a" --cuts "$cuts" --seed 1 \
      --replicates "$seeds" --threads "$threads" --format json >"$out.part"
    mv "$out.part" "$out"
  done
fi
python3 - "$dir" "$cuts" "${aperture_list[@]}" <<'EOF'
import json, math, sys
directory, cuts, apertures = sys.argv[1], sys.argv[2], sys.argv[3:]
failed = 0
def tables(text):
    decoder, out, i = json.JSONDecoder(), [], 0
    while i < len(text):
        if text[i].isspace():
            i += 1
            continue
        value, i = decoder.raw_decode(text, i)
        out.append(value)
    return out  # per run, groups, summary
for a in apertures:
    per_run, groups, _ = tables(open(f"{directory}/cutter-A{a}-cuts{cuts}.json").read())
    print(f"\naperture {a} mm, smoke, {len(per_run)} runs of {cuts} stroke(s)")
    print(f"{'group mm':>8} {'ballistic':>9} {'brute force':>15} {'FSE-free':>15} "
          f"{'jackknife':>9} {'counting':>8} {'z':>6} {'SE ratio':>8}")
    for rank, g in enumerate(groups):
        # The brute force pooled as the estimator is: summed lot and sample, jackknife SE.
        b, sb = g["pooled_extraction_pct"], g["pooled_extraction_jackknife_se_pct"]
        f, sj, sc = g["fse_free_pct"], g["fse_free_jackknife_se_pct"], g["fse_free_counting_se_pct"]
        if f is None or sj is None or sc is None or sb is None:
            print(f"{g['ore_size_mm']:>8} FSE-free or an SE undefined")
            failed = 1
            continue
        sf = max(sj, sc)  # the SE crosscut reports: the larger of the two
        z = (f - b) / math.hypot(sb, sf) if math.hypot(sb, sf) > 0 else float("nan")
        ratio = sb / sf if sf > 0 else float("inf")
        ballistic = g.get("ballistic_count_total", "")
        print(f"{g['ore_size_mm']:>8} {ballistic:>9} {b:7.1f} +/- {sb:4.1f} {f:7.1f} +/- {sf:4.1f} "
              f"{sj:9.1f} {sc:8.1f} {z:+6.2f} {ratio:8.1f}")
        if not abs(z) <= 2:
            print(f"  FAIL: group {g['ore_size_mm']} mm differs beyond 2 combined SE")
            failed = 1
        if rank < 2 and not ratio >= 3:
            print(f"  FAIL: group {g['ore_size_mm']} mm SE ratio {ratio:.1f} below 3")
            failed = 1
print("\nfse-free.sh: " + ("every group agrees within 2 combined SE and the two coarsest "
                           "SEs are at least 3x smaller" if not failed else "see FAIL lines"))
sys.exit(failed)
EOF
