#!/usr/bin/env python3
"""Honest outcomes: every command of `cib` run on broken inputs, each outcome sorted (docs/errors.md).

    campaign.py --cib build/ci/host/cli/cib [--work DIR] [--only measure,render] [--json OUT]
                [--markdown] [--check]

Every case is an input that is wrong (or legal but suspicious), with the field its message must
name. An outcome is one of
  named       refused (exit 2) and the message names the field (and the value, where one is given)
  unnamed     refused (exit 2), the field not named; or exit 1 without a reason
  failure     exit 1 with a reason on stderr (the job could not be done and it says why)
  warned      exit 0 with a warning that names the field (legal but suspicious input)
  silent      exit 0 on a wrong input, or a suspicious one without its warning
  crash       a signal, a sanitizer report, or an exit status other than 0, 1, 2
  hang        still running after the case's time limit
The goal is zero in unnamed, silent, crash and hang. --check exits 1 otherwise.
--markdown prints the table of docs/benchmarks.md (cases per command and category).
"""
import argparse
import copy
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import time
from collections import OrderedDict

OUTCOMES = ["named", "unnamed", "failure", "warned", "silent", "crash", "hang"]
BAD = ["unnamed", "silent", "crash", "hang"]


class Case:
    def __init__(self, command, category, name, args, field=None, value=None, expect="refuse", timeout=60,
                 stdin=None):
        self.command, self.category, self.name = command, category, name
        self.args, self.field, self.value, self.expect = args, field, value, expect
        self.timeout, self.stdin = timeout, stdin


# ---- JSON paths: "blocks[0].images[1].id" ------------------------------------------------------

def _steps(path):
    out = []
    for part in path.split("."):
        m = re.match(r"^([^\[]*)((?:\[\d+\])*)$", part)
        if m.group(1):
            out.append(m.group(1))
        out += [int(i) for i in re.findall(r"\[(\d+)\]", m.group(2))]
    return out


def mutate(doc, path, value=None, delete=False):
    d = copy.deepcopy(doc)
    steps = _steps(path)
    node = d
    for s in steps[:-1]:
        node = node[s]
    if delete:
        del node[steps[-1]]
    else:
        node[steps[-1]] = value
    return d


def raw(doc, path, text):
    """The document as text with the value at path replaced by raw text (1e400, NaN)."""
    marker = "__CIB_RAW__"
    return json.dumps(mutate(doc, path, marker), indent=1).replace('"%s"' % marker, text)


# ---- running one case -------------------------------------------------------------------------

def classify(case, rc, out, err, elapsed, timed_out):
    text = err
    if timed_out:
        return "hang"
    if rc < 0 or rc not in (0, 1, 2) or "Sanitizer" in err or "runtime error:" in err:
        return "crash"
    named = case.field is None or case.field in text
    if named and case.value is not None:
        named = case.value in text
    if rc == 2:
        return "named" if named else "unnamed"
    if rc == 1:
        return "failure" if err.strip() else "unnamed"
    if case.expect == "warn" and named and "warning" in text:
        return "warned"
    return "silent"


def run_case(cib, case, cwd):
    t0 = time.time()
    try:
        p = subprocess.run([cib] + case.args, cwd=cwd, capture_output=True, text=True, timeout=case.timeout,
                           input=case.stdin if case.stdin is not None else "")
        rc, out, err, timed_out = p.returncode, p.stdout, p.stderr, False
    except subprocess.TimeoutExpired as e:
        rc, out, err, timed_out = None, e.stdout or "", e.stderr or "", True
        out = out.decode(errors="replace") if isinstance(out, bytes) else out
        err = err.decode(errors="replace") if isinstance(err, bytes) else err
    elapsed = time.time() - t0
    return classify(case, rc, out, err, elapsed, timed_out), rc, err.strip().splitlines()[:3], elapsed


# ---- fixtures ---------------------------------------------------------------------------------

def sh(cib, args, cwd):
    p = subprocess.run([cib] + args, cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("campaign: fixture `cib %s` failed (%d): %s" % (" ".join(args), p.returncode, p.stderr))
    return p


def fixtures(cib, work):
    """The default scene rendered (two blocks of 30 stops), its project and result."""
    fx = {}
    sh(cib, ["render", "--emit-default-scene", "scene.json"], work)
    fx["scene"] = json.load(open(os.path.join(work, "scene.json")))
    sh(cib, ["render", "scene.json", "--out", "session"], work)
    fx["session"] = json.load(open(os.path.join(work, "session", "session.json")))
    sh(cib, ["measure", "session", "--out", "project.json"], work)
    fx["project"] = json.load(open(os.path.join(work, "project.json")))
    p = subprocess.run([cib, "adjust", "project.json", "--out", "result.json"], cwd=work, capture_output=True, text=True)
    if not os.path.exists(os.path.join(work, "result.json")):
        sys.exit("campaign: fixture `cib adjust` wrote no result: " + p.stderr)
    fx["result"] = json.load(open(os.path.join(work, "result.json")))
    # An LCM log of three events, written as lcm-logger writes them.
    with open(os.path.join(work, "good.lcmlog"), "wb") as f:
        for i in range(3):
            ch, data = b"CIB_TEST", bytes(range(16))
            f.write(struct.pack(">IqqII", 0xEDA1DA01, i, 1000 * i, len(ch), len(data)) + ch + data)
    return fx


class Writer:
    """Writes each case's input into its own folder under work/cases."""

    def __init__(self, work):
        self.root = os.path.join(work, "cases")
        os.makedirs(self.root, exist_ok=True)
        self.n = 0

    def folder(self):
        self.n += 1
        d = os.path.join(self.root, "%04d" % self.n)
        os.makedirs(d)
        return d

    def file(self, name, content):
        d = self.folder()
        path = os.path.join(d, name)
        with open(path, "w") as f:
            f.write(content if isinstance(content, str) else json.dumps(content, indent=1))
        return path

    def session(self, work, meta, frames="link"):
        """A session folder: session.json (dict or raw text) and the fixture's frames."""
        d = self.folder()
        with open(os.path.join(d, "session.json"), "w") as f:
            f.write(meta if isinstance(meta, str) else json.dumps(meta, indent=1))
        src = os.path.join(work, "session")
        for name in os.listdir(src):
            if not name.endswith(".png"):
                continue
            if frames == "link":
                os.symlink(os.path.join(src, name), os.path.join(d, name))
            elif frames == "corrupt":
                data = open(os.path.join(src, name), "rb").read()
                open(os.path.join(d, name), "wb").write(data[:len(data) // 3])
            elif frames == "dirs":
                os.makedirs(os.path.join(d, name))
        return d


# ---- the cases --------------------------------------------------------------------------------

def measure_cases(w, work, fx):
    s = fx["session"]
    cases = []

    def meta(cat, name, doc, field, value=None, expect="refuse"):
        d = w.session(work, doc)
        cases.append(Case("measure", cat, name, ["measure", d, "--out", os.path.join(d, "p.json")], field, value, expect))

    meta("session.json syntax", "not JSON", "{not json", "session.json")
    meta("session.json syntax", "truncated", json.dumps(s)[:200], "session.json")
    meta("session.json syntax", "camera.k1 = 1e400", raw(s, "camera.k1", "1e400"), "camera.k1", "1e400")
    meta("session.json syntax", "camera.c = NaN", raw(s, "camera.c", "NaN"), "camera.c")
    meta("session.json syntax", "a list at the top", "[]", "(document)")
    meta("format", "format missing", mutate(s, "format", delete=True), "format")
    meta("format", "format cib-scene/1", mutate(s, "format", "cib-scene/1"), "format", "cib-scene/1")
    for field, value, shown in [("width", 0, "0"), ("width", -5, "-5"), ("width", 1.5, "1.5"), ("width", "x", '"x"'),
                                ("height", 0, "0"), ("c", 0, "0"), ("c", -1, "-1"), ("a", 0, "0"), ("a", -1, "-1"),
                                ("cx", "a", '"a"'), ("k1", [1], "an array"), ("width", 10**9, "1000000000")]:
        meta("camera", "camera.%s = %s" % (field, json.dumps(value)), mutate(s, "camera." + field, value),
             "camera." + field, shown)
    meta("camera", "camera missing", mutate(s, "camera", delete=True), "camera")
    meta("camera", "camera = 3", mutate(s, "camera", 3), "camera", "3")
    meta("camera", "camera.c missing", mutate(s, "camera.c", delete=True), "camera.c")
    meta("camera", "camera.k1 = 1e6 (corner moves off the frame)", mutate(s, "camera.k1", 1e6), "camera.k1", expect="warn")
    meta("camera", "camera.a = 1.5", mutate(s, "camera.a", 1.5), "camera.a", expect="warn")
    meta("blocks", "blocks missing", mutate(s, "blocks", delete=True), "blocks")
    meta("blocks", "blocks = []", mutate(s, "blocks", []), "blocks")
    meta("blocks", "blocks = 3", mutate(s, "blocks", 3), "blocks", "3")
    meta("blocks", "blocks[0] = 3", mutate(s, "blocks[0]", 3), "blocks[0]", "3")
    meta("blocks", "blocks[0].id missing", mutate(s, "blocks[0].id", delete=True), "blocks[0].id")
    meta("blocks", "blocks[0].id empty", mutate(s, "blocks[0].id", ""), "blocks[0].id")
    meta("blocks", "blocks[1].id = blocks[0].id", mutate(s, "blocks[1].id", s["blocks"][0]["id"]), "blocks[1].id")
    meta("blocks", "blocks[0].radius = 0", mutate(s, "blocks[0].radius", 0), "blocks[0].radius", "0")
    meta("blocks", "blocks[0].radius = -0.5", mutate(s, "blocks[0].radius", -0.5), "blocks[0].radius", "-0.5")
    meta("blocks", "blocks[0].omega = \"x\"", mutate(s, "blocks[0].omega", "x"), "blocks[0].omega")
    meta("images", "images missing", mutate(s, "blocks[0].images", delete=True), "blocks[0].images")
    meta("images", "images = []", mutate(s, "blocks[0].images", []), "blocks[0].images")
    dup = mutate(s, "blocks[0].images[1].id", s["blocks"][0]["images"][0]["id"])
    meta("images", "two frames, one image id", dup, "blocks[0].images[1].id", s["blocks"][0]["images"][0]["id"])
    dup2 = mutate(s, "blocks[1].images[0].id", s["blocks"][0]["images"][0]["id"])
    meta("images", "one image id in both blocks", dup2, "blocks[1].images[0].id")
    meta("images", "alpha missing", mutate(s, "blocks[0].images[0].alpha", delete=True), "blocks[0].images[0].alpha")
    meta("images", "alpha = \"x\"", mutate(s, "blocks[0].images[0].alpha", "x"), "blocks[0].images[0].alpha", '"x"')
    meta("images", "stop = -1", mutate(s, "blocks[0].images[0].stop", -1), "blocks[0].images[0].stop", "-1")
    meta("images", "stop = 1.5", mutate(s, "blocks[0].images[0].stop", 1.5), "blocks[0].images[0].stop", "1.5")
    meta("images", "file = ../x.png", mutate(s, "blocks[0].images[0].file", "../x.png"), "blocks[0].images[0].file")
    meta("images", "file = /etc/passwd", mutate(s, "blocks[0].images[0].file", "/etc/passwd"), "blocks[0].images[0].file")
    meta("targets", "targets = 3", mutate(s, "targets", 3), "targets", "3")
    meta("targets", "kind = \"laser\"", mutate(s, "targets[0].kind", "laser"), "targets[0].kind", "laser")
    meta("targets", "code missing", mutate(s, "targets[0].code", delete=True), "targets[0].code")
    meta("targets", "code = 5000", mutate(s, "targets[0].code", 5000), "targets[0].code", "5000")
    meta("targets", "code = 0 (no white centre)", mutate(s, "targets[0].code", 0), "targets[0].code", "0")
    meta("targets", "code twice", mutate(s, "targets[1].code", s["targets"][0]["code"]), "targets[1].code")
    meta("targets", "point twice", mutate(s, "targets[1].point", s["targets"][0]["point"]), "targets[1].point")
    meta("targets", "diameter = -1", mutate(s, "targets[0].diameter", -1), "targets[0].diameter", "-1")
    meta("distances", "d = 0", mutate(s, "distances[0].d", 0), "distances[0].d", "0")
    meta("distances", "d = -2", mutate(s, "distances[0].d", -2), "distances[0].d", "-2")
    meta("distances", "sigma = 0", mutate(s, "distances[0].sigma", 0), "distances[0].sigma", "0")
    meta("distances", "from unknown", mutate(s, "distances[0].from", "NOPE"), "distances[0].from", "NOPE")
    meta("distances", "from = to", mutate(s, "distances[0].to", s["distances"][0]["from"]), "distances[0].to")
    # Frames.
    for how, name in [("none", "every frame missing"), ("corrupt", "every frame truncated"), ("dirs", "every frame a folder")]:
        d = w.session(work, s, frames=how)
        cases.append(Case("measure", "frames", name, ["measure", d, "--out", os.path.join(d, "p.json")], expect="fail"))
    d = w.session(work, s)
    first = os.path.join(d, s["blocks"][0]["images"][0]["file"])
    os.remove(first)
    open(first, "wb").write(b"\x89PNG\r\n\x1a\n garbage")
    cases.append(Case("measure", "frames", "one frame corrupt", ["measure", d, "--out", os.path.join(d, "p.json")],
                      "unreadable", expect="warn"))
    # Options.
    d = w.session(work, s)
    for value in ["-5", "0", "nan", "inf"]:
        cases.append(Case("measure", "options", "--max-blur " + value,
                          ["measure", d, "--out", os.path.join(d, "p.json"), "--max-blur", value], "--max-blur"))
    cases.append(Case("measure", "options", "--max-blur abc", ["measure", d, "--out", "p.json", "--max-blur", "abc"], "--max-blur"))
    cases.append(Case("measure", "options", "--out in a missing folder", ["measure", d, "--out", "/nonexistent/p.json"], "--out"))
    cases.append(Case("measure", "options", "--out a folder", ["measure", d, "--out", d], "--out"))
    cases.append(Case("measure", "options", "folder missing", ["measure", "/nonexistent", "--out", "p.json"], "session.json"))
    return cases


def render_cases(w, work, fx):
    s = fx["scene"]
    cases = []

    def scene(cat, name, doc, field, value=None, expect="refuse", extra=()):
        path = w.file("scene.json", doc)
        cases.append(Case("render", cat, name, ["render", path, "--out", os.path.join(os.path.dirname(path), "out")] +
                          list(extra), field, value, expect, timeout=120))

    scene("scene syntax", "not JSON", "{", "scene.json")
    scene("scene syntax", "camera.c = 1e400", raw(s, "camera.c", "1e400"), "camera.c", "1e400")
    scene("format", "format missing", mutate(s, "format", delete=True), "format")
    for field, value, shown in [("width", 0, "0"), ("c", -1, "-1"), ("a", 0, "0"), ("height", "big", '"big"')]:
        scene("camera", "camera.%s = %s" % (field, json.dumps(value)), mutate(s, "camera." + field, value),
              "camera." + field, shown)
    scene("camera", "camera 100000 x 100000 (size over the budget)",
          mutate(mutate(s, "camera.width", 100000), "camera.height", 100000), "camera.width", expect="refuse")
    scene("imaging", "imaging = 3", mutate(s, "imaging", 3), "imaging", "3")
    scene("imaging", "blur_px = 1e4 (over the budget)", mutate(s, "imaging.blur_px", 1e4), "imaging.blur_px", "10000")
    scene("imaging", "blur_px = -1", mutate(s, "imaging.blur_px", -1), "imaging.blur_px", "-1")
    scene("imaging", "motion_blur_px = 1e6", mutate(s, "imaging.motion_blur_px", 1e6), "imaging.motion_blur_px")
    scene("imaging", "noise_grey = -1", mutate(s, "imaging.noise_grey", -1), "imaging.noise_grey", "-1")
    scene("imaging", "exposure_sigma = -0.1", mutate(s, "imaging.exposure_sigma", -0.1), "imaging.exposure_sigma", "-0.1")
    scene("imaging", "background = 2", mutate(s, "imaging.background", 2), "imaging.background", "2")
    scene("imaging", "white_grey = 0", mutate(s, "imaging.white_grey", 0), "imaging.white_grey", "0")
    scene("blocks", "blocks = 3", mutate(s, "blocks", 3), "blocks", "3")
    scene("blocks", "blocks = []", mutate(s, "blocks", []), "blocks")
    scene("blocks", "radius = -0.5", mutate(s, "blocks[0].radius", -0.5), "blocks[0].radius", "-0.5")
    scene("blocks", "stops = 0", mutate(s, "blocks[0].stops", 0), "blocks[0].stops", "0")
    scene("blocks", "stops = 1.5", mutate(s, "blocks[0].stops", 1.5), "blocks[0].stops", "1.5")
    scene("blocks", "stops = 5000", mutate(s, "blocks[0].stops", 5000), "blocks[0].stops", "5000")
    scene("blocks", "step = 0", mutate(s, "blocks[0].step", 0), "blocks[0].step", "0")
    scene("blocks", "alpha_jitter = -1", mutate(s, "blocks[0].alpha_jitter", -1), "blocks[0].alpha_jitter", "-1")
    scene("blocks", "nominal = 3", mutate(s, "blocks[0].nominal", 3), "blocks[0].nominal", "3")
    scene("blocks", "id twice", mutate(s, "blocks[1].id", s["blocks"][0]["id"]), "blocks[1].id")
    scene("targets", "targets missing", mutate(s, "targets", delete=True), "targets")
    scene("targets", "center = 3", mutate(s, "targets[0].center", 3), "targets[0].center", "3")
    scene("targets", "center = [1, 2]", mutate(s, "targets[0].center", [1, 2]), "targets[0].center", "an array of 2")
    scene("targets", "center = [1, \"x\", 2]", mutate(s, "targets[0].center", [1, "x", 2]), "targets[0].center[1]")
    scene("targets", "normal = [0, 0, 0]", mutate(s, "targets[0].normal", [0, 0, 0]), "targets[0].normal")
    scene("targets", "diameter = 0", mutate(s, "targets[0].diameter", 0), "targets[0].diameter", "0")
    scene("targets", "code = 1 (no white centre)", mutate(s, "targets[0].code", 1), "targets[0].code", "1")
    scene("targets", "kind = \"x\"", mutate(s, "targets[0].kind", "x"), "targets[0].kind")
    scene("targets", "id twice", mutate(s, "targets[1].id", s["targets"][0]["id"]), "targets[1].id")
    scene("poles", "poles = 3", mutate(s, "poles", 3), "poles", "3")
    scene("poles", "top below bottom", mutate(s, "poles[0].top", -5), "poles[0].top")
    scene("poles", "radius = -1", mutate(s, "poles[0].radius", -1), "poles[0].radius", "-1")
    scene("distances", "d = -1", mutate(s, "distances[0].d", -1), "distances[0].d", "-1")
    scene("distances", "sigma = -1", mutate(s, "distances[0].sigma", -1), "distances[0].sigma", "-1")
    scene("distances", "from unknown", mutate(s, "distances[0].from", "NOPE"), "distances[0].from", "NOPE")
    small = mutate(s, "blocks", [dict(s["blocks"][0], stops=2)])  # two frames: the warning, then a quick render
    scene("distances", "d far from the targets' distance", mutate(small, "distances[0].d", 5.0), "distances[0].d",
          expect="warn")
    path = w.file("scene.json", s)
    out = os.path.join(os.path.dirname(path), "out")
    for flag, value, field in [("--noise", "-1", "--noise"), ("--noise", "nan", "--noise"), ("--noise", "300", "--noise"),
                               ("--blur", "nan", "--blur"), ("--blur", "-1", "--blur"), ("--blur", "1e4", "--blur"),
                               ("--seed", "-1", "--seed"), ("--noise", "x", "--noise")]:
        cases.append(Case("render", "options", "%s %s" % (flag, value), ["render", path, "--out", out, flag, value], field))
    cases.append(Case("render", "options", "--out missing", ["render", path], "--out"))
    cases.append(Case("render", "options", "scene file missing", ["render", "/nonexistent.json", "--out", out], "/nonexistent.json"))
    cases.append(Case("render", "options", "--calibration sun", ["render", "--calibration", "sun", "--out", out], "--calibration"))
    cases.append(Case("render", "options", "--calibration board --poses 0",
                      ["render", "--calibration", "board", "--poses", "0", "--out", out], "--poses"))
    cases.append(Case("render", "options", "--calibration field --tilt 100",
                      ["render", "--calibration", "field", "--tilt", "100", "--out", out], "--tilt"))
    cases.append(Case("render", "options", "--calibration board --blur 1e4",
                      ["render", "--calibration", "board", "--blur", "1e4", "--out", out], "--blur"))
    return cases


def replay_cases(w, work, fx):
    cases = []
    text = w.file("notes.txt", "these are not the messages you are looking for\n")
    cases.append(Case("replay", "log file", "a text file", ["replay", text], "not an LCM log"))
    cases.append(Case("replay", "log file", "a folder", ["replay", os.path.dirname(text)], "directory"))
    cases.append(Case("replay", "log file", "missing", ["replay", "/nonexistent.lcmlog"], "/nonexistent.lcmlog"))
    good = open(os.path.join(work, "good.lcmlog"), "rb").read()
    cut = w.file("cut.lcmlog", "")
    open(cut, "wb").write(good[:-10])
    cases.append(Case("replay", "log file", "end of the log cut off", ["replay", cut], expect="fail"))
    junk = w.file("junk.lcmlog", "")
    open(junk, "wb").write(good + b"\x00" * 7 + b"junk")
    cases.append(Case("replay", "log file", "garbage after the events", ["replay", junk], expect="fail"))
    for value in ["-1", "nan", "inf"]:
        cases.append(Case("replay", "options", "--listen --seconds " + value, ["replay", "--listen", "--seconds", value],
                          "--seconds", timeout=10))
    cases.append(Case("replay", "options", "no log and no --listen", ["replay"], "log"))
    cases.append(Case("replay", "options", "a log and --listen", ["replay", cut, "--listen"], "log"))
    return cases


def run_cases(w, work, fx):
    cases = []
    sessions = os.path.join(work, "sessions")
    for sid in ["../../escape", "a/b", ".hidden", "x" * 200]:
        cases.append(Case("run", "--session", "--session " + sid[:20],
                          ["run", "--emulator", "--yes", "--no-bus", "--output", sessions, "--session", sid], "--session"))
    cases.append(Case("run", "port", "--port /dev/ttyNOPE", ["run", "--yes", "--no-bus", "--output", sessions, "--port",
                                                              "/dev/ttyNOPE", "--session", "port1"], "/dev/ttyNOPE", timeout=15))
    cases.append(Case("run", "port", "--port /dev/ttyS0 (the console)",
                      ["run", "--yes", "--no-bus", "--output", sessions, "--port", "/dev/ttyS0", "--session", "port2"],
                      "/dev/ttyS0", timeout=15))
    cases.append(Case("run", "port", "no station connected (auto)",
                      ["run", "--yes", "--no-bus", "--output", sessions, "--session", "port3"], expect="fail", timeout=15))
    for name, toml, field in [("unknown key", "[mechanics]\ngear_rato = 3\n", "mechanics.gear_rato"),
                              ("gear ratio -3", "[mechanics]\ngear_ratio = -3\n", "mechanics.gear_ratio"),
                              ("stops 1", "[blocks]\nstops = 1\n", "blocks.stops"),
                              ("not TOML", "[mechanics\n", "station.toml"),
                              ("scene missing", "[camera]\nscene = \"/nonexistent.json\"\n", "/nonexistent.json")]:
        path = w.file("station.toml", toml)
        cases.append(Case("run", "station.toml", name, ["run", "-c", path, "--emulator", "--yes", "--no-bus", "--output",
                                                         sessions], field, timeout=30))
    cases.append(Case("run", "options", "--camera-drop-rate 2",
                      ["run", "--emulator", "--yes", "--output", sessions, "--camera-drop-rate", "2"], "--camera-drop-rate"))
    cases.append(Case("resume", "session folder", "missing", ["resume", "/nonexistent"], "/nonexistent"))
    empty = w.folder()
    cases.append(Case("resume", "session folder", "not a session", ["resume", empty, "--emulator", "--yes", "--no-bus"],
                      "manifest.json", timeout=30))
    return cases


def adjust_cases(w, work, fx):
    p = fx["project"]
    cases = []

    def project(cat, name, doc, field, value=None, expect="refuse"):
        path = w.file("project.json", doc)
        cases.append(Case("adjust", cat, name, ["adjust", path, "--out", path + ".result.json"], field, value, expect,
                          timeout=120))

    project("syntax", "not JSON", "{", "project.json")
    project("syntax", "camera.k1 = 1e400", raw(p, "camera.k1", "1e400"), "camera.k1", "1e400")
    project("camera", "camera.c = 0", mutate(p, "camera.c", 0), "camera.c", "0")
    project("camera", "camera.width = 0", mutate(p, "camera.width", 0), "camera.width", "0")
    project("camera", "camera.a = -1 (mirror image)", mutate(p, "camera.a", -1), "camera.a", "-1")
    project("camera", "camera.k1 = 1e6", mutate(p, "camera.k1", 1e6), "camera.k1")
    project("camera", "camera.k1 = 1e308", mutate(p, "camera.k1", 1e308), "camera.k1")
    dup = copy.deepcopy(p)
    dup["observations"] = dup["observations"] + dup["observations"][:1]
    project("observations", "one observation twice", dup, "observations")
    many = copy.deepcopy(p)
    many["observations"] = many["observations"] * 20
    project("observations", "the whole list 20 times", many, "observations")
    project("observations", "sigma = 0", mutate(p, "observations[0].sigma", 0), "observations[0].sigma", "0")
    project("observations", "sigma = -1", mutate(p, "observations[0].sigma", -1), "observations[0].sigma", "-1")
    project("observations", "u = \"x\"", mutate(p, "observations[0].u", "x"), "observations[0].u")
    project("observations", "unknown image", mutate(p, "observations[0].image", "NOPE"), "observations[0].image")
    project("blocks", "radius = 0", mutate(p, "blocks[0].radius", 0), "blocks[0].radius", "0")
    project("blocks", "blocks = 3", mutate(p, "blocks", 3), "blocks", "3")
    project("distances", "d = -1", mutate(p, "distances[0].d", -1), "distances[0].d", "-1")
    return cases


def export_cases(w, work, fx):
    r, p = fx["result"], os.path.join(work, "project.json")
    cases = []
    out = os.path.join(work, "colmap")

    def result(cat, name, doc, field, value=None, args=None):
        path = w.file("result.json", doc)
        cases.append(Case("export", cat, name, ["export", path, "--project", p] + (args or ["--colmap", out]), field, value))

    result("result", "not JSON", "{", "result")
    result("result", "format missing", mutate(r, "format", delete=True), "format")
    result("result", "blocks = 3", mutate(r, "blocks", 3), "blocks", "3")
    result("result", "points[0].X = \"x\"", mutate(r, "points[0].X", "x"), "points[0].X")
    result("result", "points[0].sigma = 3", mutate(r, "points[0].sigma", 3), "points[0].sigma", args=["--ply", out + ".ply"])
    result("result", "images[0].alpha missing", mutate(r, "blocks[0].images[0].alpha", delete=True), "blocks[0].images[0].alpha")
    good = os.path.join(work, "result.json")
    cases.append(Case("export", "options", "--colmap and --ply", ["export", good, "--project", p, "--colmap", out, "--ply",
                                                                   out + ".ply"], "--colmap"))
    cases.append(Case("export", "options", "no project, no camera", ["export", good, "--colmap", out], "--project"))
    cases.append(Case("export", "options", "--colmap into a file", ["export", good, "--project", p, "--colmap", p], "--colmap"))
    return cases


BUILDERS = OrderedDict([("measure", measure_cases), ("render", render_cases), ("replay", replay_cases),
                        ("run", run_cases), ("adjust", adjust_cases), ("export", export_cases)])


def markdown(results):
    rows = OrderedDict()
    for r in results:
        key = (r["command"], r["category"])
        rows.setdefault(key, {o: 0 for o in OUTCOMES})
        rows[key][r["outcome"]] += 1
    head = ["command", "inputs", "cases"] + OUTCOMES
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    total = {o: 0 for o in OUTCOMES}
    for (cmd, cat), c in rows.items():
        lines.append("| %s | %s | %d | %s |" % (cmd, cat, sum(c.values()), " | ".join(str(c[o]) for o in OUTCOMES)))
        for o in OUTCOMES:
            total[o] += c[o]
    lines.append("| **all** | | **%d** | %s |" % (sum(total.values()), " | ".join("**%d**" % total[o] for o in OUTCOMES)))
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cib", required=True)
    ap.add_argument("--work", help="folder for the fixtures and cases (default: a temporary one, removed)")
    ap.add_argument("--only", help="comma-separated commands: " + ",".join(BUILDERS))
    ap.add_argument("--json", help="write every case and its outcome here")
    ap.add_argument("--markdown", action="store_true", help="print the table of docs/benchmarks.md")
    ap.add_argument("--check", action="store_true", help="exit 1 unless unnamed, silent, crash and hang are all zero")
    a = ap.parse_args()
    cib = os.path.abspath(a.cib)
    work = a.work or tempfile.mkdtemp(prefix="cib-campaign-")
    os.makedirs(work, exist_ok=True)
    fx = fixtures(cib, work)
    w = Writer(work)
    only = a.only.split(",") if a.only else list(BUILDERS)
    results = []
    t0 = time.time()
    for name in only:
        for case in BUILDERS[name](w, work, fx):
            outcome, rc, err, elapsed = run_case(cib, case, work)
            results.append({"command": case.command, "category": case.category, "case": case.name, "outcome": outcome,
                            "exit": rc, "stderr": err, "field": case.field, "seconds": round(elapsed, 2)})
            mark = "  " if outcome in ("named", "failure", "warned") else "!!"
            print("%s %-8s %-22s %-45s %-8s %s" % (mark, case.command, case.category[:22], case.name[:45], outcome,
                                                   (err[0] if err else "")[:150]), flush=True)
    print("%d cases in %.0f s" % (len(results), time.time() - t0))
    if a.json:
        json.dump(results, open(a.json, "w"), indent=1)
    if a.markdown:
        print(markdown(results))
    if not a.work:
        shutil.rmtree(work, ignore_errors=True)
    bad = [r for r in results if r["outcome"] in BAD]
    if a.check and bad:
        print("campaign: %d cases ended %s" % (len(bad), "/".join(BAD)), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
