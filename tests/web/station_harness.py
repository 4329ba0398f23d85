"""A cibd with the firmware emulator for the page's tests (browser_test.py, sse_load_test.py): its
own folder, station.toml, bus URL, key and HTTP port; started, waited for, stopped by its pid.
Everything stays on 127.0.0.1."""
import json
import os
import random
import signal
import socket
import subprocess
import tempfile
import time
import urllib.request

SKIP = 77  # ctest's SKIP_RETURN_CODE for these tests


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Station:
    def __init__(self, cibd, emulator, stops=24, blocks=2, speed=4):
        self.dir = tempfile.mkdtemp(prefix="cib-web-")
        self.port = free_port()
        self.sessions = os.path.join(self.dir, "sessions")
        bus_port = 41000 + random.randrange(20000)
        with open(os.path.join(self.dir, "station.toml"), "w") as f:
            f.write(f'[blocks]\nstops = {stops}\ncount = {blocks}\n\n[output]\nfolder = "{self.sessions}"\n\n'
                    f'[bus]\nurl = "udpm://239.255.76.67:{bus_port}?ttl=0"\nkey_file = "{self.dir}/bus.key"\n\n'
                    f'[http]\nlisten = "127.0.0.1:{self.port}"\nmax_viewers = 64\n')
        self.log = open(os.path.join(self.dir, "cibd.log"), "w+")
        self.proc = subprocess.Popen([cibd, "--emulator", "--emulator-program", emulator, "--config",
                                      os.path.join(self.dir, "station.toml"), f"--emulator-arg=--speed={speed}"],
                                     stdout=self.log, stderr=subprocess.STDOUT)
        self.base = f"http://127.0.0.1:{self.port}"
        end = time.monotonic() + 30
        while time.monotonic() < end:
            try:
                st = self.status()
                if st["station"].get("link") == "ready":
                    break
            except OSError:
                pass
            time.sleep(0.2)
        else:
            raise RuntimeError("cibd did not come up: " + self.output())
        with open(os.path.join(self.sessions, "web.token")) as f:
            self.token = f.read().strip()

    def output(self):
        self.log.flush()
        self.log.seek(0)
        return self.log.read()

    def status(self):
        with urllib.request.urlopen(self.base + "/api/status", timeout=5) as r:
            return json.load(r)

    def post(self, command, body=None):
        req = urllib.request.Request(self.base + "/api/" + command, data=json.dumps(body or {}).encode(),
                                     headers={"X-CIB-Token": self.token, "Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=15) as r:
                return r.status, json.load(r)
        except urllib.error.HTTPError as e:
            return e.code, json.load(e)

    def wait_phase(self, phases, seconds, what=""):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            s = self.status().get("session") or {}
            if s.get("phase") in phases:
                return s
            time.sleep(0.2)
        raise AssertionError(f"no phase in {phases} within {seconds} s {what}: {self.status().get('session')}")

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()


def multicast_loops_back():
    """The bus needs multicast on loopback (ip route add 224.0.0.0/4 dev lo where it does not)."""
    group, port = "239.255.76.67", 40000 + random.randrange(20000)
    r = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    r.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    r.bind(("", port))
    r.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, socket.inet_aton(group) + socket.inet_aton("127.0.0.1"))
    r.settimeout(0.5)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
    s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, socket.inet_aton("127.0.0.1"))
    try:
        s.sendto(b"x", (group, port))
        r.recv(8)
        return True
    except OSError:
        return False
    finally:
        r.close()
        s.close()
