#!/usr/bin/env python3
"""End-to-end check of render -> measure -> adjust against the rendered truth.

Compares the adjusted points of a cib-result/1 with the true points of truth.json (same object
frame: the datum of the spec, alpha of I-00 = 0, is the truth's frame) and reports sigma0, the
RMS of (error / sigma) per coordinate, and block parameter errors.

    check_adjust.py SESSION_DIR/truth.json RESULT.json [--json OUT]
"""
import argparse
import json
import math
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("truth")
    ap.add_argument("result")
    ap.add_argument("--json")
    a = ap.parse_args()
    truth = json.load(open(a.truth))
    res = json.load(open(a.result))
    tp = {p["id"]: p for p in truth["points"]}
    z, err = [], []
    for p in res["points"]:
        q = tp.get(p["id"])
        if q is None:  # a point the measurement named itself (uncoded): the nearest true point
            q = min(tp.values(), key=lambda t: sum((p[k] - t[k]) ** 2 for k in "XYZ"))
            if sum((p[k] - q[k]) ** 2 for k in "XYZ") > 0.25:
                continue
        for i, k in enumerate("XYZ"):
            e = p[k] - q[k]
            err.append(e * e)
            if p.get("sigma") and p["sigma"][i] > 0:
                z.append(e / p["sigma"][i])
    tb = {b["id"]: b for b in truth["blocks"]}
    blocks = []
    for b in res["blocks"]:
        t = tb[b["id"]]
        ta = {im["id"]: im["alpha"] for im in t["images"]}
        da = [im["alpha"] - ta[im["id"]] for im in b["images"]]
        blocks.append({"id": b["id"],
                       "d_omega_deg": b["omega"] - t["omega"], "d_phi_deg": b["phi"] - t["phi"],
                       "d_kappa_deg": b["kappa"] - t["kappa"], "d_radius_mm": 1000 * (b["radius"] - t["radius"]),
                       "alpha_rms_deg": math.sqrt(sum(x * x for x in da) / len(da)) if da else float("nan")})
    out = {"converged": res.get("converged"), "sigma0": res.get("sigma0"), "points": len(res["points"]),
           "point_error_rms_mm": 1000 * math.sqrt(sum(err) / len(err)) if err else float("nan"),
           "error_over_sigma_rms": math.sqrt(sum(x * x for x in z) / len(z)) if z else float("nan"),
           "blocks": blocks}
    for k, v in out.items():
        print(f"{k:22s} {v}")
    if a.json:
        json.dump(out, open(a.json, "w"), indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
