#!/usr/bin/env bash
# Is one run's stroke-jackknife SE honest? (docs/cutter.md, "Strokes as units"). Runs
# `crosscut sim cutter --cuts K` once per seed and sets, per size group, the SE each run
# claims for itself against the spread the runs actually show between seeds:
#   Eq. 1:    sd over the seeds of extraction_pct  vs  rms of extraction_se_pct
#   FSE-free: sd over the seeds of fse_free_extraction_pct  vs  rms of the reported SE
#             (the larger of counting and stroke jackknife) and of the stroke SE alone
# An honest SE has claimed / actual near 1; the sd of N seeds is itself uncertain by a
# factor 1 +/- 1/sqrt(2 (N - 1)), printed beside it.
#   bash bench/stroke-se.sh [--crosscut PATH] [--dir DIR] [--seeds 20] [--cuts 8]
#        [--aperture 60] [--scale smoke] [--jobs 2] [--analyse-only]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cli="$here/build/client/crosscut" dir="" seeds=20 cuts=8 aperture=60 scale=smoke jobs=2
analyse_only=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --crosscut) cli="$2"; shift 2 ;;
    --dir) dir="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --cuts) cuts="$2"; shift 2 ;;
    --aperture) aperture="$2"; shift 2 ;;
    --scale) scale="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --analyse-only) analyse_only=1; shift ;;
    *) echo "stroke-se.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
((cuts >= 3)) || { echo "stroke-se.sh: --cuts $cuts must be at least 3 (the jackknife needs 3)" >&2; exit 2; }
[[ -n "$dir" ]] || dir="$(mktemp -d /tmp/crosscut-stroke-se.XXXXXX)"
mkdir -p "$dir"
run_one() {  # seed
  local out="$dir/$scale-A$aperture-cuts$cuts-seed$1.json"
  [[ -s "$out" ]] && return 0
  "$cli" sim cutter --scale "$scale" --aperture "$aperture" --cuts "$cuts" --seed "$1" \
    --threads 1 --format json >"$out.part" 2>"$out.log"
  mv "$out.part" "$out"
}
if ((analyse_only == 0)); then
  echo "stroke-se.sh: $seeds seeds of $cuts strokes, A $aperture mm at $scale -> $dir" >&2
  for ((s = 1; s <= seeds; ++s)); do
    run_one "$s" &
    while (($(jobs -rp | wc -l) >= jobs)); do wait -n; done
  done
  wait
fi
python3 - "$dir" "$scale" "$aperture" "$cuts" "$seeds" <<'EOF'
import json, math, sys
directory, scale, aperture, cuts, seeds = sys.argv[1:6]
runs = []
for s in range(1, int(seeds) + 1):
    with open(f"{directory}/{scale}-A{aperture}-cuts{cuts}-seed{s}.json") as f:
        runs.append(json.load(f))
n = len(runs)
def sd(xs):
    m = sum(xs) / len(xs)
    return math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1))
def rms(xs):
    return math.sqrt(sum(x * x for x in xs) / len(xs))
print(f"{n} runs of {cuts} strokes, A {aperture} mm, {scale}; the sd of {n} seeds is uncertain "
      f"by a factor 1 +/- {1 / math.sqrt(2 * (n - 1)):.2f}")
print(f"{'group mm':>8} {'lot/run':>7} | {'Eq.1 mean':>9} {'sd':>6} {'claimed':>7} {'ratio':>5} | "
      f"{'FSE-free':>8} {'sd':>6} {'claimed':>7} {'ratio':>5} {'stroke':>6} {'ratio':>5}")
for g in range(len(runs[0]["groups"])):
    rows = [r["groups"][g] for r in runs]
    e = [x["extraction_pct"] for x in rows if x["lot_count"] > 0]
    e_se = [x["extraction_se_pct"] for x in rows if x["extraction_se_pct"] is not None]
    f = [x["fse_free_extraction_pct"] for x in rows if x["fse_free_extraction_pct"] is not None]
    f_se = [x["fse_free_extraction_se_pct"] for x in rows if x["fse_free_extraction_se_pct"] is not None]
    f_st = [x["fse_free_stroke_se_pct"] for x in rows if x["fse_free_stroke_se_pct"] is not None]
    lot = sum(x["lot_count"] for x in rows) / n
    def cols(values, claimed):
        if len(values) < 3 or not claimed:
            return f"{'-':>9} {'-':>6} {'-':>7} {'-':>5}"
        s = sd(values)
        return (f"{sum(values) / len(values):9.1f} {s:6.2f} {rms(claimed):7.2f} "
                f"{rms(claimed) / s if s > 0 else float('inf'):5.2f}")
    stroke = f"{rms(f_st):6.2f} {rms(f_st) / sd(f) if len(f) > 2 and sd(f) > 0 else float('nan'):5.2f}" if f_st else f"{'-':>6} {'-':>5}"
    print(f"{rows[0]['ore_diameter_mm']:>8} {lot:7.1f} | {cols(e, e_se)} | {cols(f, f_se)[0:]} {stroke}"
          f"   (SEs from {len(e_se)} / {len(f_se)} runs)")
EOF
