#!/usr/bin/env python3
"""Paired-seed comparison of two builds' scenario runs (docs/validation.md, issue 16).

Usage: paired_seeds.py BEFORE_DIR AFTER_DIR
Each directory holds `crosscut sim SCENARIO --seed N --format json` outputs named
SCENARIO-N.json; runs of one seed in both directories are paired. Prints, per scenario and
observable, both means, the mean paired difference with its standard error, and whether it
is beyond 2 SE.
"""
import glob
import json
import math
import os
import sys


def load(directory, scenario):
    runs = {}
    for path in glob.glob(os.path.join(directory, f"{scenario}-*.json")):
        seed = int(path.rsplit("-", 1)[1].split(".")[0])
        with open(path) as f:
            runs[seed] = json.load(f)
    return runs


def observables(scenario, run):
    if scenario == "cutter":
        out = {k: run[k] for k in ("grade_bias_pct", "sample_mass_kg", "lot_mass_kg", "ideal_increment_kg")}
        out["sample_over_ideal"] = run["sample_mass_kg"] / run["ideal_increment_kg"]
        for g in run["groups"]:
            out[f"extraction_{g['ore_diameter_mm']:g}mm_pct"] = g["extraction_pct"]
        return out
    out = {a["name"] + "_deg": a["angle_deg"] for a in run["angles"]}
    out["bulk_density_kg_m3"] = run["bulk_density_kg_m3"]
    return out


def main(before_dir, after_dir):
    for scenario in ("cutter", "lifting_cylinder", "draw_down", "shear_box"):
        before, after = load(before_dir, scenario), load(after_dir, scenario)
        seeds = sorted(set(before) & set(after))
        if not seeds:
            continue
        print(f"{scenario}, seeds {', '.join(map(str, seeds))}\n")
        print("| observable | before | after | paired difference +/- SE | beyond 2 SE |")
        print("|---|---|---|---|---|")
        for key in observables(scenario, before[seeds[0]]):
            xb = [observables(scenario, before[s])[key] for s in seeds]
            xa = [observables(scenario, after[s])[key] for s in seeds]
            d = [a - b for b, a in zip(xb, xa)]
            n = len(d)
            mean = sum(d) / n
            se = math.sqrt(sum((x - mean) ** 2 for x in d) / (n - 1) / n) if n > 1 else float("nan")
            beyond = "n/a" if n < 2 else ("yes" if abs(mean) > 2 * se else "no")
            print(f"| {key} | {sum(xb) / n:.4g} | {sum(xa) / n:.4g} | {mean:+.3g} +/- {se:.2g} | {beyond} |")
        print()


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
