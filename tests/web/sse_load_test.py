#!/usr/bin/env python3
"""The live stream under load: 50 viewers of GET /events on 127.0.0.1 for a whole emulator session
(a bounded loop: each viewer stops at the session's end or after --timeout), against the same
session with no viewer, side by side in one run. Checks: both sessions store every frame and get
every stop (none lost), the block shooting time with viewers is within 20 % of the one without (not
delayed by them), every viewer saw every trigger of its session, and prints the page-update latency
after a trigger (SSE receipt minus the trigger's time on the bus) over all viewers: median, 95 %,
max — reported in docs/benchmarks.md; the median must be <= 200 ms. Exit 0, 1, or 77 (skipped).

    sse_load_test.py --cibd build/ci/host/cli/cibd --emulator build/ci/firmware/ports/host/cibfw-sim
"""
import argparse
import http.client
import json
import os
import re
import statistics
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import station_harness as h  # noqa: E402


def viewer(port, timeout_s, out):
    """Reads /events until the session ended (or the time is up); records each trigger's latency."""
    triggers, lat, end = 0, [], time.monotonic() + timeout_s
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=15)
    conn.request("GET", "/events")
    r = conn.getresponse()
    if r.status != 200:
        out.append({"error": f"HTTP {r.status}: {r.read()[:200]!r}"})
        return
    event = None
    while time.monotonic() < end:
        line = r.fp.readline()
        if not line:
            break
        line = line.decode().rstrip("\n")
        if line.startswith("event: "):
            event = line[7:]
        elif line.startswith("data: ") and event == "trigger":
            t = json.loads(line[6:])
            triggers += 1
            lat.append(time.time() * 1000 - t["bus_utime"] / 1000)
        elif line.startswith("data: ") and event == "session":
            if json.loads(line[6:])["phase"] == "ended":
                break
    conn.close()
    out.append({"triggers": triggers, "latencies_ms": lat})


def run_session(st, viewers, timeout_s):
    results, threads = [], []
    for _ in range(viewers):
        t = threading.Thread(target=viewer, args=(st.port, timeout_s, results), daemon=True)
        t.start()
        threads.append(t)
    end = time.monotonic() + 20
    while viewers and st.status()["web"]["viewers"] < viewers and time.monotonic() < end:
        time.sleep(0.1)
    assert st.status()["web"]["viewers"] == viewers, st.status()["web"]
    code, answer = st.post("start", {"operator_turn": False})
    assert code == 200, answer
    s = st.wait_phase(["ended"], timeout_s, "(the session)")
    for t in threads:
        t.join(30)
    return s, results


def block_seconds(session_dir):
    with open(os.path.join(session_dir, "report.txt")) as f:
        m = re.search(r"block shooting time:\s+I ([0-9.]+) s, II ([0-9.]+) s wall", f.read())
    return float(m.group(1)) + float(m.group(2))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cibd", required=True)
    ap.add_argument("--emulator", required=True)
    ap.add_argument("--viewers", type=int, default=50)
    ap.add_argument("--stops", type=int, default=16)
    ap.add_argument("--timeout", type=float, default=240)
    args = ap.parse_args()
    if not h.multicast_loops_back():
        print("SKIPPED: LCM multicast does not loop back: ip route add 224.0.0.0/4 dev lo")
        return h.SKIP
    st = h.Station(args.cibd, args.emulator, stops=args.stops)
    try:
        quiet, _ = run_session(st, 0, args.timeout)
        loaded, results = run_session(st, args.viewers, args.timeout)
        failed = []
        n_stops = 2 * args.stops
        for name, s in (("without viewers", quiet), (f"with {args.viewers} viewers", loaded)):
            if not s["message"].startswith("exit 0"):
                failed.append(f"session {name}: {s['message']}")
            print(f"session {name}: {s['frames']} frames, {s['flagged']} flagged, {s['reshoots']} re-shot: {s['message']}")
        t0, t1 = block_seconds(quiet["session"]), block_seconds(loaded["session"])
        print(f"block shooting time (wall): {t0:.2f} s without viewers, {t1:.2f} s with {args.viewers} (ratio {t1 / t0:.3f})")
        if t1 > 1.2 * t0:
            failed.append(f"the viewers delayed the session: {t1:.2f} s against {t0:.2f} s")
        errors = [r["error"] for r in results if "error" in r]
        if errors or len(results) != args.viewers:
            failed.append(f"{len(results)} viewers reported, errors: {errors[:3]}")
        lat = [x for r in results for x in r.get("latencies_ms", [])]
        short = [r["triggers"] for r in results if r.get("triggers", 0) < n_stops]
        if short:
            failed.append(f"viewers that missed triggers (of {n_stops} at least): {short[:5]}")
        if lat:
            lat.sort()
            med, p95 = statistics.median(lat), lat[int(0.95 * (len(lat) - 1))]
            print(f"page update after a trigger over {len(results)} viewers x {len(lat) // max(1, len(results))} "
                  f"triggers: median {med:.1f} ms, 95 % {p95:.1f} ms, max {lat[-1]:.1f} ms")
            if med > 200:
                failed.append(f"median latency {med:.1f} ms > 200 ms")
        else:
            failed.append("no trigger reached the viewers")
        web = st.status()["web"]
        print(f"frames dropped for slow viewers: {web['frames_dropped']}")
        for f in failed:
            print("FAILED:", f)
        print("1 passed, 0 failed" if not failed else "0 passed, 1 failed")
        return 1 if failed else 0
    finally:
        st.stop()


if __name__ == "__main__":
    sys.exit(main())
