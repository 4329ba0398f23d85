#!/usr/bin/env python3
"""Pool the end-to-end checks of several runs (e2e.sh output folders): measurement and adjustment."""
import json
import math
import sys

runs = sys.argv[1:]
m = [json.load(open(f"{d}/measure_check.json")) for d in runs]
a = [json.load(open(f"{d}/adjust_check.json")) for d in runs]
vis = sum(x["visible"] for x in m)
found = sum(x["found"] for x in m)
print(f"runs {len(runs)}: visible {vis}, found {found} ({100.0 * found / vis:.2f} %), "
      f"wrong identities {sum(x['wrong_identities'] for x in m)}, extra {sum(x['extra'] for x in m)}")
pool = lambda key, w: math.sqrt(sum(x[key] ** 2 * x[w] for x in m) / sum(x[w] for x in m))
print(f"centre error RMS per coordinate (>= 15 px): {pool('rms_px_ge_min_diameter', 'n_ge_min_diameter'):.4f} px; "
      f"all: {pool('rms_px', 'found'):.4f} px")
print(f"actual error / reported sigma (RMS): {pool('error_over_sigma_rms', 'found'):.3f}")
print("per run: sigma0, RMS(point error / sigma), point error RMS (mm):")
for d, x in zip(runs, a):
    print(f"  {d.split('/')[-1]:10s} converged {x['converged']}  sigma0 {x['sigma0']:.3f}  "
          f"err/sigma {x['error_over_sigma_rms']:.3f}  {x['point_error_rms_mm']:.2f} mm")
conv = [x for x in a if x["converged"]]
print(f"pooled over {len(conv)} converged runs: sigma0 RMS {math.sqrt(sum(x['sigma0'] ** 2 for x in conv) / len(conv)):.3f}, "
      f"RMS(point error / sigma) {math.sqrt(sum(x['error_over_sigma_rms'] ** 2 for x in conv) / len(conv)):.3f}")
