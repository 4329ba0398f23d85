#!/usr/bin/env python3
"""Does COLMAP see our adjustment? Loads a `cib export --colmap` model with pycolmap (PyPI), projects
every 3D point into every image that observes it with COLMAP's own camera model and poses, and
compares each reprojection error with our adjustment's residual of that observation.

    colmap_check.py MODEL_DIR RESULT.json [--max-diff PX] [--json]

Prints one line (or a JSON object): observations compared, COLMAP's mean and worst reprojection
error, ours, and the worst difference |e_colmap| - |v_ours| (px). Exit 1 if that difference exceeds
--max-diff (default 0.05 px), 2 if the model cannot be read.
"""
import argparse
import json
import math
import sys

import numpy as np
import pycolmap


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("model")
    ap.add_argument("result")
    ap.add_argument("--max-diff", type=float, default=0.05)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    try:
        rec = pycolmap.Reconstruction(a.model)
    except Exception as e:  # pycolmap raises its own types
        print("colmap_check: %s: cannot be read by pycolmap: %s" % (a.model, e), file=sys.stderr)
        return 2
    result = json.load(open(a.result))
    ours = {}
    for o in result.get("observations", []):
        if not o.get("rejected", False) and "vx" in o:
            ours[(o["image"], o["point"])] = math.hypot(o["vx"], o["vy"])
    point_names = {}
    for i, p in enumerate(result.get("points", [])):
        point_names[i + 1] = p["id"]  # cib export numbers the points 1.. in result order
    colmap_err, our_err, diffs = [], [], []
    for image_id, image in rec.images.items():
        camera = rec.cameras[image.camera_id]
        for p2d in image.points2D:
            if not p2d.has_point3D():
                continue
            key = (image.name, point_names[p2d.point3D_id])
            if key not in ours:
                continue
            xyz = rec.points3D[p2d.point3D_id].xyz
            uv = camera.img_from_cam(image.cam_from_world() * xyz)
            e = float(np.linalg.norm(np.asarray(uv) - np.asarray(p2d.xy)))
            colmap_err.append(e)
            our_err.append(ours[key])
            diffs.append(abs(e - ours[key]))
    if not diffs:
        print("colmap_check: no observation of the result found in the model", file=sys.stderr)
        return 2
    out = {"model": camera.model.name, "observations": len(diffs),
           "colmap_mean_px": sum(colmap_err) / len(diffs), "colmap_max_px": max(colmap_err),
           "ours_mean_px": sum(our_err) / len(diffs), "ours_max_px": max(our_err), "max_diff_px": max(diffs)}
    if a.json:
        print(json.dumps(out))
    else:
        print("%s: %d observations; COLMAP reprojects with mean %.4f px, worst %.4f px; our residuals mean %.4f px, "
              "worst %.4f px; largest difference %.4f px" % (out["model"], out["observations"], out["colmap_mean_px"],
                                                               out["colmap_max_px"], out["ours_mean_px"],
                                                               out["ours_max_px"], out["max_diff_px"]))
    return 0 if out["max_diff_px"] <= a.max_diff else 1


if __name__ == "__main__":
    sys.exit(main())
