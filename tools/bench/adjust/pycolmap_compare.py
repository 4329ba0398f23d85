#!/usr/bin/env python3
"""The same observations adjusted by COLMAP's bundle adjustment through PyPI's pycolmap (4.x).

    pycolmap_compare.py PROJECT.json TRUTH.json [--repeat N]

Reads a cib-project/1 written by `cib simulate heikkinen --write-project DIR` and its truth.json,
builds a COLMAP reconstruction with one fixed PINHOLE camera, the project's initial poses and points,
and times pycolmap.bundle_adjustment on one thread (no statistics). Prints one JSON line: time,
RMS point error after a similarity transform to the truth, and the conversion check (the truth
reprojected through COLMAP against our own projection of the truth, which must agree to < 1e-6 px).

Conventions: our camera looks along -z with y up (image x = u - cx, y = cy - v); COLMAP's looks along
+z with v down, so cam_colmap = diag(1, -1, -1) * cam_ours. Our pixel origin is the centre of the
top-left pixel (OpenCV); COLMAP's is its corner, so u_colmap = u + 0.5 (and cx likewise).
"""
import json
import math
import sys
import time

import numpy as np
import pycolmap


def rot_opk(o, p, k):
    so, co, sp, cp, sk, ck = math.sin(o), math.cos(o), math.sin(p), math.cos(p), math.sin(k), math.cos(k)
    return np.array([[cp * ck, co * sk + so * sp * ck, so * sk - co * sp * ck],
                     [-cp * sk, co * ck - so * sp * sk, so * ck + co * sp * sk],
                     [sp, -so * cp, co * cp]])


def circular_pose(block, image, order):
    """R (object to camera) and C of host/adjust/camera_model.h CircularPose, angles in degrees."""
    r0 = rot_opk(*(math.radians(block[k]) for k in ("omega", "phi", "kappa")))
    a, t, n = (math.radians(image.get(k, 0.0)) for k in ("alpha", "theta", "nu"))
    ry = np.array([[math.cos(a), 0, -math.sin(a)], [0, 1, 0], [math.sin(a), 0, math.cos(a)]])
    rx = np.array([[1, 0, 0], [0, math.cos(n), math.sin(n)], [0, -math.sin(n), math.cos(n)]])
    rz = np.array([[math.cos(t), math.sin(t), 0], [-math.sin(t), math.cos(t), 0], [0, 0, 1]])
    m = rz @ rx @ ry
    r = r0 @ m if order == "eq28" else m @ r0
    rad, h = block["radius"], block.get("height", 0.0)
    c = np.array([rad * math.cos(a) * math.cos(t), h + rad * math.sin(t), -rad * math.sin(a) * math.cos(t)])
    return r, c


def project_ours(cam, r, c, x):
    pc = r @ (x - c)
    return np.array([cam["cx"] - cam["c"] * pc[0] / pc[2], cam["cy"] + cam["c"] * pc[1] / pc[2]])


FLIP = np.diag([1.0, -1.0, -1.0])


def build(project, poses, points):
    cam = project["camera"]
    rec = pycolmap.Reconstruction()
    camera = pycolmap.Camera(model="PINHOLE", width=cam["width"], height=cam["height"],
                             params=[cam["c"], cam["c"], cam["cx"] + 0.5, cam["cy"] + 0.5], camera_id=1)
    rec.add_camera_with_trivial_rig(camera)
    obs_by_image = {}
    for o in project["observations"]:
        obs_by_image.setdefault(o["image"], []).append(o)
    point_ids = {}
    for pid, x in points.items():
        point_ids[pid] = rec.add_point3D(np.asarray(x, dtype=float), pycolmap.Track())
    image_id = 0
    for name, (r, c) in poses.items():
        image_id += 1
        obs = obs_by_image.get(name, [])
        kp = np.array([[o["u"] + 0.5, o["v"] + 0.5] for o in obs], dtype=float).reshape(-1, 2)
        img = pycolmap.Image(name=name, keypoints=kp, camera_id=1, image_id=image_id)
        rc = FLIP @ r
        cam_from_world = pycolmap.Rigid3d(pycolmap.Rotation3d(rc), -rc @ c)
        rec.add_image_with_trivial_frame(img, cam_from_world)
        for k, o in enumerate(obs):
            rec.add_observation(point_ids[o["point"]], pycolmap.TrackElement(image_id, k))
    return rec, point_ids


def similarity_rms(src, dst):
    """RMS of dst - (s R src + t) after the least-squares similarity (Umeyama)."""
    mu_s, mu_d = src.mean(0), dst.mean(0)
    a, b = src - mu_s, dst - mu_d
    u, d, vt = np.linalg.svd(b.T @ a / len(src))
    s_mat = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        s_mat[2, 2] = -1
    rot = u @ s_mat @ vt
    scale = np.trace(np.diag(d) @ s_mat) / (a ** 2).sum(1).mean()
    moved = scale * a @ rot.T + mu_d
    return float(np.sqrt(((moved - dst) ** 2).sum() / (3 * len(src))))


def main():
    project = json.load(open(sys.argv[1]))
    truth = json.load(open(sys.argv[2]))
    repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 3
    order = project.get("rotation_order", "eq28")
    cam = project["camera"]
    tb = {b["id"]: b for b in truth["blocks"]}
    t_images = {im["id"]: (b, im) for b in truth["blocks"] for im in b["images"]}
    t_points = {p["id"]: np.array([p["X"], p["Y"], p["Z"]]) for p in truth["points"]}
    init_poses = {im["id"]: circular_pose(b, im, order) for b in project["blocks"] for im in b["images"]}
    init_points = {p["id"]: [p["X"], p["Y"], p["Z"]] for p in project["points"]}

    # Conversion check: the truth through COLMAP against our projection of the truth.
    true_poses = {name: circular_pose(dict(tb[b["id"]]), im, order) for name, (b, im) in t_images.items()}
    rec, ids = build(project, true_poses, {k: v.tolist() for k, v in t_points.items()})
    worst = 0.0
    for image in rec.images.values():
        r, c = true_poses[image.name]
        for p2d in image.points2D:
            x = rec.points3D[p2d.point3D_id].xyz
            uv_colmap = image.project_point(x)
            uv_ours = project_ours(cam, r, c, x) + 0.5
            worst = max(worst, float(np.abs(uv_colmap - uv_ours).max()))

    best = 1e30
    rms = None
    for _ in range(repeat):
        rec, ids = build(project, init_poses, init_points)
        opts = pycolmap.BundleAdjustmentOptions()
        opts.refine_focal_length = False
        opts.refine_principal_point = False
        opts.refine_extra_params = False
        opts.print_summary = False
        opts.ceres.solver_options.num_threads = 1
        t0 = time.perf_counter()
        pycolmap.bundle_adjustment(rec, opts)
        best = min(best, time.perf_counter() - t0)
        names = list(ids)
        est = np.array([rec.points3D[ids[n]].xyz for n in names])
        ref = np.array([t_points[n] for n in names])
        rms = similarity_rms(est, ref)
    errs = []
    for image in rec.images.values():
        for p2d in image.points2D:
            errs.append(np.linalg.norm(image.project_point(rec.points3D[p2d.point3D_id].xyz) - p2d.xy))
    print(json.dumps({"pycolmap": pycolmap.__version__, "conversion_check_px": worst, "ba_s": best,
                      "point_rms_after_similarity_m": rms,
                      "rms_reprojection_px": float(np.sqrt(np.mean(np.square(errs))))}))


if __name__ == "__main__":
    main()
