"""The LCM bus of CIB Station from Python, as the C++ side has it (host/bus/bus_socket.h,
bus_key.h, command_auth.h): one module for the repository's scripts and tests.

* open_bus(url): an lcm.LCM whose sockets stay on loopback when the URL has ttl=0 (LCM's default):
  its receiving socket leaves the group on the default interface, joins it on 127.0.0.1, takes
  only datagrams that came in on `lo` (IP_MULTICAST_ALL off and a socket filter), and its sending
  socket sends through 127.0.0.1. cibd does the same, so they hear each other and no other host.
* load_key(path): the station's bus key (64 hex digits, a file readable by its owner only);
  path None: $CIB_BUS_KEY_FILE, else $XDG_CONFIG_HOME/cib/bus.key, else ~/.config/cib/bus.key.
* sign(command, key): sets utime, nonce and mac (HMAC-SHA256 over the command's LCM encoding with
  mac zeroed), the proof cibd asks of every command but ESTOP.
"""
import ctypes
import hashlib
import hmac
import os
import secrets
import socket
import stat
import struct
import time
from urllib.parse import urlparse, parse_qs

IP_MULTICAST_ALL = 49
SO_ATTACH_FILTER = 26
SKF_AD_IFINDEX = 0xFFFFF000 + 8  # SKF_AD_OFF + SKF_AD_IFINDEX, as an unsigned 32-bit k


class _SockFilter(ctypes.Structure):
    _fields_ = [("code", ctypes.c_uint16), ("jt", ctypes.c_uint8), ("jf", ctypes.c_uint8), ("k", ctypes.c_uint32)]


class _SockFprog(ctypes.Structure):
    _fields_ = [("len", ctypes.c_ushort), ("filter", ctypes.POINTER(_SockFilter))]


def parse_url(url):
    """(group, port, ttl) of a udpm URL, or None for another provider."""
    u = urlparse(url)
    if u.scheme != "udpm":
        return None
    host, _, port = u.netloc.partition(":")
    ttl = int(parse_qs(u.query).get("ttl", ["0"])[0])
    return host or "239.255.76.67", int(port or 7667), ttl


def _udp_sockets():
    for name in os.listdir("/proc/self/fd"):
        fd = int(name)
        try:
            if not stat.S_ISSOCK(os.fstat(fd).st_mode):
                continue
            s = socket.fromfd(fd, socket.AF_INET, socket.SOCK_DGRAM)
        except OSError:
            continue
        if s.getsockopt(socket.SOL_SOCKET, socket.SO_DOMAIN) == socket.AF_INET and \
                s.getsockopt(socket.SOL_SOCKET, socket.SO_TYPE) == socket.SOCK_DGRAM:
            yield s
        else:
            s.close()


def _only_from_loopback(s):
    lo = socket.if_nametoindex("lo")
    code = (_SockFilter * 4)(_SockFilter(0x20, 0, 0, SKF_AD_IFINDEX),  # A = ifindex
                             _SockFilter(0x15, 0, 1, lo),              # lo ?
                             _SockFilter(0x06, 0, 0, 0xFFFFFFFF),      # take it
                             _SockFilter(0x06, 0, 0, 0))               # drop
    prog = _SockFprog(4, code)
    s.setsockopt(socket.SOL_SOCKET, SO_ATTACH_FILTER, bytes(prog))


def _pin_to_loopback(group, port):
    any_req = struct.pack("4s4s", socket.inet_aton(group), socket.inet_aton("0.0.0.0"))
    lo_req = struct.pack("4s4s", socket.inet_aton(group), socket.inet_aton("127.0.0.1"))
    for s in _udp_sockets():
        with s:
            addr, bound_port = s.getsockname()
            if bound_port == port and addr in (group, "0.0.0.0"):
                try:
                    s.setsockopt(socket.IPPROTO_IP, socket.IP_DROP_MEMBERSHIP, any_req)
                except OSError:
                    pass  # pinned before
                try:
                    s.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, lo_req)
                except OSError as e:
                    if e.errno != 98:  # EADDRINUSE: joined there already
                        raise
                s.setsockopt(socket.IPPROTO_IP, IP_MULTICAST_ALL, 0)
                _only_from_loopback(s)
            elif s.getsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL) == 0:
                try:
                    s.setsockopt(socket.IPPROTO_IP, socket.IP_DROP_MEMBERSHIP, any_req)
                except OSError:
                    pass
                s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, socket.inet_aton("127.0.0.1"))


def open_bus(url):
    """An lcm.LCM for url, its sockets on loopback for a udpm URL with ttl=0."""
    import lcm

    lc = lcm.LCM(url)
    parsed = parse_url(url)
    if parsed and parsed[2] == 0:
        lc.fileno()  # sets up the receiving socket
        _pin_to_loopback(parsed[0], parsed[1])
    return lc


def default_key_path():
    if os.environ.get("CIB_BUS_KEY_FILE"):
        return os.environ["CIB_BUS_KEY_FILE"]
    base = os.environ.get("XDG_CONFIG_HOME") or os.path.join(os.path.expanduser("~"), ".config")
    return os.path.join(base, "cib", "bus.key")


class KeyError_(Exception):
    pass


def load_key(path=None):
    """The 32 bytes of the station's key; raises KeyError_ naming the file and the fix."""
    path = os.path.expanduser(path or default_key_path())
    try:
        st = os.stat(path)
    except OSError as e:
        raise KeyError_(f"bus key {path}: {e.strerror} (cibd makes it at its first start)")
    if st.st_mode & 0o077:
        raise KeyError_(f"bus key {path}: readable or writable by others than its owner: chmod 600 {path}")
    with open(path) as f:
        text = f.readline().strip()
    try:
        key = bytes.fromhex(text)
    except ValueError:
        key = b""
    if len(key) != 32:
        raise KeyError_(f"bus key {path}: must be one line of 64 hex digits")
    return key


def sign(command, key):
    """Sets command.utime (now), nonce (random) and mac (HMAC-SHA256, docs/daemon.md)."""
    command.utime = int(time.time() * 1e6)
    command.nonce = secrets.randbits(62)
    command.mac = bytes(32)
    command.mac = hmac.new(key, command.encode(), hashlib.sha256).digest()
    return command
