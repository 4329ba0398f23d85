#!/usr/bin/env python3
"""Start-up of `cib`: what each command loads and what a whole `cib adjust` costs.

    startup.py BUILD_DIR [--before OLD_BUILD_DIR] [--project P.json --truth T.json] [--runs N]
               [--pycolmap]

Prints one JSON document (docs/benchmarks.md, "Start-up and the whole cib adjust process"):
  * "libraries": shared libraries the dynamic loader maps (ldd, as issue 13 counted) for `cib` and
    each program cib-* beside it, and how many are OpenCV's;
  * "help_s": wall time of `cib --help`, best and median of N;
  * with --project: "adjust_s", the whole `cib adjust P --out R --quiet` process (every statistic,
    the command's default); "in_process_s", the same adjustment inside one process (bench_adjust:
    solve with every statistic); with --pycolmap, "pycolmap_s", pycolmap's bundle adjustment alone
    on the same observations (tools/bench/adjust/pycolmap_compare.py: run this script with a Python
    that has pycolmap). With --before, the same for an older build. Everything runs interleaved, one
    of each per round, so that the ratios compare like with like on a loaded machine.
"""
import argparse
import glob
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def libraries(path):
    out = subprocess.run(["ldd", path], capture_output=True, text=True, check=True).stdout.splitlines()
    libs = [l for l in out if "=>" in l or l.strip().startswith("/")]
    return {"count": len(libs), "opencv": sum("libopencv" in l for l in libs)}


def wall(cmd):
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def summary(xs):
    return {"best": min(xs), "median": statistics.median(xs), "runs": len(xs)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--before")
    ap.add_argument("--project")
    ap.add_argument("--truth")
    ap.add_argument("--runs", type=int, default=11)
    ap.add_argument("--pycolmap", action="store_true")
    a = ap.parse_args()
    builds = {"after": a.build}
    if a.before:
        builds["before"] = a.before
    cib = {k: os.path.join(b, "host", "cli", "cib") for k, b in builds.items()}
    out = {}
    for k, b in builds.items():
        exes = [cib[k]] + sorted(glob.glob(os.path.join(b, "host", "cli", "cib-*")))
        out[k] = {"libraries": {os.path.basename(e): libraries(e) for e in exes}}
    times = {k: {"help": [], "adjust": []} for k in builds}
    inproc, colmap = [], []
    result = os.path.join(tempfile.mkdtemp(), "result.json")
    bench = os.path.join(a.build, "tools", "bench", "adjust", "bench_adjust")
    for _ in range(a.runs):
        for k in builds:
            times[k]["help"].append(wall([cib[k], "--help"]))
            if a.project:
                times[k]["adjust"].append(wall([cib[k], "adjust", a.project, "--out", result, "--quiet"]))
        if a.project:
            r = subprocess.run([bench, a.project, a.truth, "--repeat", "1", "--no-free"], capture_output=True,
                               text=True, check=True)
            inproc.append(json.loads(r.stdout)["circular"]["solve_with_statistics_s"])
            if a.pycolmap:
                r = subprocess.run([sys.executable, os.path.join(HERE, "..", "adjust", "pycolmap_compare.py"),
                                    a.project, a.truth, "--repeat", "1"], capture_output=True, text=True, check=True)
                colmap.append(json.loads(r.stdout)["ba_s"])
    for k in builds:
        out[k]["help_s"] = summary(times[k]["help"])
        if a.project:
            out[k]["adjust_s"] = summary(times[k]["adjust"])
    if a.project:
        out["in_process_s"] = summary(inproc)
        w = times["after"]["adjust"]
        out["after"]["adjust_over_in_process_median"] = statistics.median(x / y for x, y in zip(w, inproc))
        if colmap:
            out["pycolmap_s"] = summary(colmap)
            out["after"]["adjust_over_pycolmap_median"] = statistics.median(x / y for x, y in zip(w, colmap))
            out["after"]["adjust_over_pycolmap_max"] = max(x / y for x, y in zip(w, colmap))
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
