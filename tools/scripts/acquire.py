#!/usr/bin/env python3
"""Run a whole CIB Station acquisition by script, over the LCM bus, through a running cibd.

    cibd --emulator --config station.toml &          # or cibd --config station.toml on a real station
    python3 tools/scripts/acquire.py --url 'udpm://239.255.76.67:7667?ttl=0'

Steps: ask cibd for its status, home the axis (and wait until the firmware reports it homed), start a
session with RUN_BLOCK, follow its progress on CIB_SESSION and its block solutions on CIB_SOLUTION
until cibd says the session "ended", then print the outcome. Exit status 0 when the session
completed, 1 when it stopped (fault, not converged) or cibd refused, 2 for bad arguments or no cibd.

Every command is signed with the station's key (tools/scripts/cib_bus.py, as `cib home` does:
--key-file, else $CIB_BUS_KEY_FILE, else ~/.config/cib/bus.key) and the bus is opened with its
sockets on loopback (ttl=0), where cibd listens.

Needs the PyPI package `lcm` (tools/requirements.txt). The Python message types are generated at
start with `lcm-gen -p` from the repository's proto/*.lcm into a temporary folder (or --gen-dir),
never into the source tree.
"""
import argparse
import os
import random
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cib_bus  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TYPES = ["station_command", "command_result", "session_state", "block_solution", "status"]


def generate_types(gen_dir):
    """lcm-gen -p the bus types into gen_dir and make them importable as the package `cib`."""
    files = [os.path.join(REPO, "proto", t + ".lcm") for t in TYPES]
    subprocess.run(["lcm-gen", "-p", "--ppath", gen_dir] + files, check=True)
    sys.path.insert(0, gen_dir)


class Bus:
    def __init__(self, url, key):
        from cib import command_result, session_state, block_solution, status

        self.key = key
        self.lc = cib_bus.open_bus(url)
        self.results = {}
        self.sessions = []
        self.solutions = []
        self.status = None
        self.lc.subscribe("CIB_COMMAND_RESULT", lambda ch, d: self._keep(self.results, command_result.decode(d)))
        self.lc.subscribe("CIB_SESSION", lambda ch, d: self.sessions.append(session_state.decode(d)))
        self.lc.subscribe("CIB_SOLUTION", lambda ch, d: self.solutions.append(block_solution.decode(d)))
        self.lc.subscribe("CIB_STATUS", lambda ch, d: setattr(self, "status", status.decode(d)))

    @staticmethod
    def _stand_in(r):
        # While a session runs, its own bus bridge answers every command with this refusal; cibd's
        # answer follows and is the one that counts.
        return "commands go to cibd" in r.message

    @classmethod
    def _keep(cls, table, r):
        old = table.get(r.request_id)
        if old is None or (cls._stand_in(old) and not cls._stand_in(r)):
            table[r.request_id] = r

    def spin(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.lc.handle_timeout(max(1, int((end - time.monotonic()) * 1000)))

    def ask(self, action, timeout_s=5.0, **fields):
        """Publish a station_command and wait for its command_result (None: no answer)."""
        from cib import station_command

        c = station_command()
        c.utime = int(time.time() * 1e6)
        c.request_id = random.getrandbits(47)
        c.client = "tools/scripts/acquire.py"
        c.action = action
        c.mask = -1
        for k, v in fields.items():
            setattr(c, k, v)
        cib_bus.sign(c, self.key)
        self.lc.publish("CIB_COMMAND", c.encode())
        end = time.monotonic() + timeout_s
        stand_in_until = None
        while time.monotonic() < end:
            r = self.results.get(c.request_id)
            if r is not None and not self._stand_in(r):
                break
            if r is not None:
                stand_in_until = stand_in_until or time.monotonic() + 1.0
                if time.monotonic() > stand_in_until:
                    break
            self.lc.handle_timeout(100)
        return self.results.get(c.request_id)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--url", default="udpm://239.255.76.67:7667?ttl=0", help="LCM URL of cibd's bus")
    ap.add_argument("--gen-dir", default="", help="folder for the generated types (default: a temporary one)")
    ap.add_argument("--session-timeout", type=float, default=600.0, help="seconds to wait for the session")
    ap.add_argument("--stops", type=int, default=30, help="stops per block (must match cibd's station.toml)")
    ap.add_argument("--no-home", action="store_true", help="skip the explicit homing (the session homes anyway)")
    ap.add_argument("--key-file", default=None, help="the station's bus key (default: $CIB_BUS_KEY_FILE, "
                    "else ~/.config/cib/bus.key)")
    args = ap.parse_args()
    try:
        key = cib_bus.load_key(args.key_file)
    except cib_bus.KeyError_ as e:
        print(f"acquire.py: {e}", file=sys.stderr)
        return 2

    gen_dir = args.gen_dir or tempfile.mkdtemp(prefix="cib-lcm-py-")
    try:
        generate_types(gen_dir)
        import lcm  # noqa: F401  (fails early with a clear message)
    except ImportError:
        print("acquire.py: the Python package `lcm` is missing: pip install -r tools/requirements.txt", file=sys.stderr)
        return 2
    except (OSError, subprocess.CalledProcessError) as e:
        print(f"acquire.py: lcm-gen failed: {e}", file=sys.stderr)
        return 2
    from cib import station_command as sc

    bus = Bus(args.url, key)
    r = bus.ask(sc.STATUS)
    if r is None:
        print(f"acquire.py: no answer from cibd on {args.url} (is cibd running?)", file=sys.stderr)
        return 2
    print("status:", r.message)

    if not args.no_home:
        r = bus.ask(sc.HOME)
        if r is None or r.status != 0:
            print("acquire.py: home refused:", r.message if r else "no answer", file=sys.stderr)
            return 1
        print("home:", r.message)
        end = time.monotonic() + 60
        while time.monotonic() < end and not (bus.status and bus.status.homed and bus.status.state == 0):
            bus.spin(0.2)
        if not (bus.status and bus.status.homed):
            print("acquire.py: the axis did not report homed within 60 s", file=sys.stderr)
            return 1
        print(f"homed at position {bus.status.position} microsteps")

    r = bus.ask(sc.RUN_BLOCK, n_stops=args.stops)
    if r is None or r.status != 0:
        print("acquire.py: run-block refused:", r.message if r else "no answer", file=sys.stderr)
        return 1
    print("run-block:", r.message)
    # While the session runs, cibd refuses motion: show it (the answer names the reason).
    r = bus.ask(sc.JOG, angle_deg=10.0)
    if r is not None:
        print("jog during the session:", r.message)

    end = time.monotonic() + args.session_timeout
    seen = 0
    ended = None
    while time.monotonic() < end and ended is None:
        bus.spin(0.2)
        for s in bus.sessions[seen:]:
            print(f"session [{s.state}] block {s.block} {s.stops_done}/{s.stops_total} stops, "
                  f"{s.frames} frames: {s.message}")
            if s.state == "ended":
                ended = s
        seen = len(bus.sessions)
    for sol in bus.solutions:
        print(f"solution {sol.blocks}: converged {sol.converged} sigma0 {sol.sigma0:.4f} "
              f"points {sol.n_points} rejected {sol.n_rejected} ({sol.result_path})")
    if ended is None:
        print("acquire.py: the session did not end in time", file=sys.stderr)
        return 1
    print("session directory:", ended.session)
    return 0 if ended.message.startswith("exit 0") else 1


if __name__ == "__main__":
    sys.exit(main())
