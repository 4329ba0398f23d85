#!/usr/bin/env python3
"""Compare a measured cib-project/1 (cib measure) with the truth of a rendered session (cib render).

Observations the measurement left out of the adjustment (points whose rays meet too narrowly,
listed under measurement.observations_left_out) count as found and are checked like the others.

Reports: visible targets found, wrong identities, extra observations, centre error RMS (all and
for circles >= 15 px), the ratio of the actual error to the reported sigma, and the frames set
aside. Standard library only.

    compare.py SESSION_DIR/truth.json PROJECT.json [--json OUT]
"""
import argparse
import json
import math
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("truth")
    ap.add_argument("project")
    ap.add_argument("--json", help="write the numbers as JSON here")
    ap.add_argument("--min-diameter", type=float, default=15.0)
    a = ap.parse_args()
    truth = json.load(open(a.truth))
    proj = json.load(open(a.project))
    bad_frames = {f["image"] for f in proj.get("measurement", {}).get("frames", []) if not f["usable"]}
    tobs = {(o["image"], o["point"]): o for o in truth["observations"]}
    # Truth of every projected target (visible or not) to catch wrong identities.
    where = {}
    for o in truth["observations"]:
        where.setdefault(o["image"], []).append((o["point"], o["u"], o["v"]))
    for f in truth.get("frames", []):
        for h in f["not_visible"]:
            where.setdefault(f["image"], []).append((h["point"], h["u"], h["v"]))
    # Points the measurement named itself (uncoded targets, "N001"...): each is identified with the
    # truth target nearest to most of its observations; an observation near another target is a
    # wrong identity, and two measured points on one target count as wrong too.
    truth_ids = {p["id"] for p in truth["points"]}
    votes = {}
    for o in proj["observations"] + proj.get("measurement", {}).get("observations_left_out", []):
        if o["point"] in truth_ids:
            continue
        cand = [(math.hypot(u - o["u"], v - o["v"]), p) for p, u, v in where.get(o["image"], [])]
        if cand and min(cand)[0] < 5:
            votes.setdefault(o["point"], {}).setdefault(min(cand)[1], 0)
            votes[o["point"]][min(cand)[1]] += 1
    alias, taken, duplicate = {}, {}, 0
    for mid, v in votes.items():
        tid = max(v, key=v.get)
        if tid in taken:
            duplicate += 1
            continue
        alias[mid] = tid
        taken[tid] = mid
    found = wrong = extra = 0
    errs, errs_big, ratios = [], [], []
    measured = proj["observations"] + proj.get("measurement", {}).get("observations_left_out", [])
    for o in measured:
        key = (o["image"], alias.get(o["point"], o["point"]))
        t = tobs.get(key)
        if t is None:
            # Is another target there? Then the identity is wrong; otherwise an unexpected extra.
            near = [p for p, u, v in where.get(o["image"], []) if math.hypot(u - o["u"], v - o["v"]) < 5]
            if near and key[1] not in near:
                wrong += 1
            else:
                extra += 1
            continue
        dx, dy = o["u"] - t["u"], o["v"] - t["v"]
        e2 = dx * dx + dy * dy
        if e2 > 25:
            wrong += 1
            continue
        found += 1
        errs.append(e2)
        if t["diameter_px"] >= a.min_diameter:
            errs_big.append(e2)
        if o.get("sigma", 0) > 0:
            ratios.append((dx / o["sigma"]) ** 2 + (dy / o["sigma"]) ** 2)
    visible = sum(1 for k in tobs if k[0] not in bad_frames)
    rms = lambda v: math.sqrt(sum(v) / (2 * len(v))) if v else float("nan")  # per coordinate
    res = {
        "visible": visible,
        "found": found,
        "found_fraction": found / visible if visible else float("nan"),
        "wrong_identities": wrong + duplicate,
        "extra": extra,
        "measured_point_ids": len(alias),
        "duplicate_points": duplicate,
        "rms_px": rms(errs),
        "rms_px_ge_min_diameter": rms(errs_big),
        "n_ge_min_diameter": len(errs_big),
        "error_over_sigma_rms": math.sqrt(sum(ratios) / (2 * len(ratios))) if ratios else float("nan"),
        "frames_set_aside": sorted(bad_frames),
    }
    for k, v in res.items():
        print(f"{k:28s} {v}")
    if a.json:
        json.dump(res, open(a.json, "w"), indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
