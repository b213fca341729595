#!/usr/bin/env bash
# What the steps per resolved stage N (dt = t_resolved / N) do to the cutter's extraction
# and bias and to the lab tests' angles, against their replicate noise (docs/physics.md,
# "Time step"). Two sweeps at smoke, paired seeds, then each level against the reference:
#   cutter:    aperture 15 and 60 mm (1 and 4 d_max) x N, --cutter-replicates seeds
#   lab tests: the three tests x N, --lab-replicates seeds
#   bash bench/time-step.sh [--crosscut PATH] [--dir DIR] [--levels 5,8,10,20]
#        [--lab-levels 5,10] [--reference 20] [--lab-reference 10] [--cutter-replicates 8]
#        [--lab-replicates 3]
#        [--analyse-only]
# --analyse-only reads DIR/cutter.db and DIR/lab*.db as earlier runs left them (a run of
# more seeds of a lab test into DIR/lab-more.db joins the comparison).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cli="$here/build/client/crosscut" dir="" levels="5,8,10,20" lab_levels="5,10" reference=20 lab_reference=10
cutter_replicates=8 lab_replicates=3 analyse_only=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --crosscut) cli="$2"; shift 2 ;;
    --dir) dir="$2"; shift 2 ;;
    --levels) levels="$2"; shift 2 ;;
    --lab-levels) lab_levels="$2"; shift 2 ;;
    --reference) reference="$2"; shift 2 ;;
    --lab-reference) lab_reference="$2"; shift 2 ;;
    --cutter-replicates) cutter_replicates="$2"; shift 2 ;;
    --lab-replicates) lab_replicates="$2"; shift 2 ;;
    --analyse-only) analyse_only=1; shift ;;
    *) echo "time-step.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ -n "$dir" ]] || dir="$(mktemp -d /tmp/crosscut-time-step.XXXXXX)"
mkdir -p "$dir"
[[ ",$levels," == *",$reference,"* ]] || { echo "time-step.sh: --reference $reference is not among --levels $levels" >&2; exit 2; }
[[ ",$lab_levels," == *",$lab_reference,"* ]] || { echo "time-step.sh: --lab-reference $lab_reference is not among --lab-levels $lab_levels" >&2; exit 2; }

if ((analyse_only == 0)); then
  cat > "$dir/cutter.yaml" <<EOF
name: time step, cutter at 1 and 4 d_max
scenario: cutter
scale: smoke
replicates: $cutter_replicates
seeds: {policy: paired, first: 1}
design:
  kind: full_factorial
  factors:
    aperture_mm: [15, 60]
    steps_per_stage: [$levels]
EOF
  cat > "$dir/lab.yaml" <<EOF
name: time step, the three lab tests
scenario: [lifting_cylinder, shear_box, draw_down]
scale: smoke
replicates: $lab_replicates
seeds: {policy: paired, first: 1}
design:
  kind: one_factor
  factors:
    steps_per_stage: [$lab_levels]
EOF
  for sweep in cutter lab; do
    echo "time-step: $sweep sweep -> $dir/$sweep.db" >&2
    "$cli" run "$dir/$sweep.yaml" --db "$dir/$sweep.db" --threads 1 --quiet --report "$dir/$sweep.html" > "$dir/$sweep.txt"
  done
fi

python3 - "$dir" "$reference" "$lab_reference" <<'PY'
import glob, math, re, sqlite3, sys
from collections import defaultdict

directory, cutter_reference, lab_reference = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])

def steps(level):
    m = re.search(r"steps_per_stage=([0-9.]+)", level)
    return float(m.group(1)) if m else float(level)

def paired(values, reference):
    """values: {(key, N): {seed: x}} -> rows of (key, N, n, mean diff, SE, z, ref sd)."""
    rows = []
    for (key, n_steps), by_seed in sorted(values.items()):
        if n_steps == reference: continue
        ref = values.get((key, reference), {})
        d = [by_seed[s] - ref[s] for s in by_seed if s in ref]
        if len(d) < 2: continue
        mean = sum(d) / len(d)
        sd = math.sqrt(sum((x - mean) ** 2 for x in d) / (len(d) - 1))
        se = sd / math.sqrt(len(d))
        r = list(ref.values())
        rm = sum(r) / len(r)
        ref_sd = math.sqrt(sum((x - rm) ** 2 for x in r) / (len(r) - 1)) if len(r) > 1 else float("nan")
        z = mean / se if se > 0 else (0.0 if mean == 0 else float("inf"))
        rows.append((key, n_steps, len(d), rm, mean, se, z, ref_sd))
    return rows

def chi2_sf(x, k):
    """P(chi^2_k > x): the regularized upper incomplete gamma Q(k/2, x/2)."""
    a, x = k / 2.0, x / 2.0
    if x <= 0: return 1.0
    if x < a + 1:  # series for P, then Q = 1 - P
        term = total = 1.0 / a
        n = a
        while term > total * 1e-15:
            n += 1; term *= x / n; total += term
        return 1.0 - total * math.exp(-x + a * math.log(x) - math.lgamma(a))
    b, c, d = x + 1 - a, 1e300, 1 / (x + 1 - a)  # continued fraction for Q
    h = d
    for i in range(1, 10000):
        an = -i * (i - a); b += 2
        d = an * d + b; d = 1e-300 if abs(d) < 1e-300 else d
        c = b + an / c; c = 1e-300 if abs(c) < 1e-300 else c
        d = 1 / d; delta = d * c; h *= delta
        if abs(delta - 1) < 1e-15: break
    return h * math.exp(-x + a * math.log(x) - math.lgamma(a))

def betainc(a, b, x):
    """Regularized incomplete beta I_x(a, b), by its continued fraction (Lentz)."""
    if x <= 0: return 0.0
    if x >= 1: return 1.0
    if x > (a + 1) / (a + b + 2): return 1.0 - betainc(b, a, 1 - x)
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log(1 - x)) / a
    f, c, d = 1.0, 1.0, 0.0
    for i in range(0, 400):
        m = i // 2
        if i == 0: num = 1.0
        elif i % 2 == 0: num = m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m))
        else: num = -((a + m) * (a + b + m) * x) / ((a + 2 * m) * (a + 2 * m + 1))
        d = 1 + num * d; d = 1e-300 if abs(d) < 1e-300 else d; d = 1 / d
        c = 1 + num / c; c = 1e-300 if abs(c) < 1e-300 else c
        f *= c * d
        if abs(c * d - 1) < 1e-14: break
    return front * (f - 1)

def t_two_sided_p(t, dof):
    """P(|T_dof| > |t|)."""
    return betainc(dof / 2.0, 0.5, dof / (dof + t * t))

def show(title, unit, rows, reference):
    print(f"\n{title} (each N against N = {reference:g}, paired seeds; t = mean difference / its SE, n - 1 dof)")
    print(f"{'what':<40} {'N':>3} {'n':>3} {'at ref':>9} {'diff':>9} {'+/- SE':>8} {'t':>6} {'p':>5} {'ref sd':>8}  verdict")
    beyond = 0
    for key, n_steps, n, rm, mean, se, t, ref_sd in rows:
        p = t_two_sided_p(t, n - 1) if se > 0 else 1.0
        verdict = "within noise" if p >= 0.05 else "BEYOND NOISE"
        beyond += p < 0.05
        print(f"{key:<40} {n_steps:>3g} {n:>3} {rm:>9.2f} {mean:>+9.2f} {se:>8.2f} {t:>+6.1f} {p:>5.2f} {ref_sd:>8.2f}  {verdict} ({unit})")
    print(f"{beyond} of {len(rows)} beyond noise (paired t test, p < 0.05)")
    # Per N, all rows together by Fisher's method: -2 sum ln p against chi^2 with 2 dof a
    # row (rows whose difference is 0 with SE 0, a group no run sampled, carry nothing).
    for n_steps in sorted({r[1] for r in rows}):
        ps = [t_two_sided_p(r[6], r[2] - 1) for r in rows if r[1] == n_steps and r[5] > 0]
        if ps:
            x = -2.0 * sum(math.log(max(p, 1e-300)) for p in ps)
            print(f"  N = {n_steps:g}: Fisher's chi^2 = {x:.1f} over {len(ps)} rows, p = {chi2_sf(x, 2 * len(ps)):.2f}")

def wall(db):
    out = defaultdict(list)
    for level, seconds in db.execute("SELECT j.level, r.wall_seconds FROM jobs j JOIN results r ON r.job_id = j.id"):
        out[steps(level)].append(seconds)
    return {n: sum(v) / len(v) for n, v in out.items()}

def steps_per_job(db):
    out = defaultdict(list)
    for level, n in db.execute("SELECT j.level, r.steps FROM jobs j JOIN results r ON r.job_id = j.id"):
        out[steps(level)].append(n)
    return {n: sum(v) / len(v) for n, v in out.items()}

cutter = sqlite3.connect(f"{directory}/cutter.db")
extraction, bias = defaultdict(dict), defaultdict(dict)
for level, seed, diameter, e in cutter.execute(
        "SELECT e.level, j.seed, e.diameter_mm, e.extraction_pct FROM v_job_extraction e JOIN jobs j ON j.id = e.job_id"):
    aperture = re.search(r"aperture_mm=([0-9.]+)", level).group(1)
    extraction[(f"A {aperture} mm, {diameter:g} mm group", steps(level))][seed] = e
for level, seed, b in cutter.execute(
        "SELECT b.level, j.seed, b.bias_pct FROM v_job_bias b JOIN jobs j ON j.id = b.job_id"):
    aperture = re.search(r"aperture_mm=([0-9.]+)", level).group(1)
    bias[(f"A {aperture} mm, bias", steps(level))][seed] = b
show("Cutter extraction, Eq. 1", "%", paired(extraction, cutter_reference), cutter_reference)
show("Cutter bias", "%", paired(bias, cutter_reference), cutter_reference)

# Every lab*.db in the directory: more seeds of a test come from another run beside it.
angles = defaultdict(dict)
for path in sorted(glob.glob(f"{directory}/lab*.db")):
    for scenario, level, seed, name, value in sqlite3.connect(path).execute(
            "SELECT j.scenario, j.level, j.seed, o.name, o.value FROM observables o JOIN jobs j ON j.id = o.job_id "
            "WHERE o.value IS NOT NULL AND o.name LIKE '%angle_deg' AND j.state = 'done'"):
        angles[(f"{scenario}.{name}", steps(level))][seed] = value
lab = sqlite3.connect(f"{directory}/lab.db")
show("Lab-test angles", "deg", paired(angles, lab_reference), lab_reference)

print("\nMean time steps and wall time per job (one thread; wall shares the machine), by N:")
for name, db in (("cutter", cutter), ("lab tests", lab)):
    w, st = wall(db), steps_per_job(db)
    print(f"  {name:<10}" + "  ".join(f"N={n:g}: {st[n]:.0f} steps, {s:.0f} s" for n, s in sorted(w.items())))
PY
