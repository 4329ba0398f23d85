#include "open_port.h"

#include <sys/stat.h>       // stat
#include <sys/sysmacros.h>  // major

#include <filesystem>
#include <system_error>

#include "cib/codes.h"  // CIB_LINK_CLOSED
#include "serialport_port.h"
#include "termios_port.h"

namespace cib::link {

namespace fs = std::filesystem;

namespace {

bool StartsWith(const std::string& s, const std::string& p) { return s.compare(0, p.size(), p) == 0; }

// UNIX98 pty slaves have majors 136..143 (Documentation/admin-guide/devices.txt).
bool IsPtyDevice(const std::string& resolved) {
  if (StartsWith(resolved, "/dev/pts/")) return true;
  struct stat st {};
  if (::stat(resolved.c_str(), &st) != 0 || !S_ISCHR(st.st_mode)) return false;
  const unsigned m = major(st.st_rdev);
  return m >= 136 && m <= 143;
}

// 8250/16550 UARTs: /dev/ttyS*, major 4 with minor >= 64.
bool IsPlatformUart(const std::string& resolved) {
  if (StartsWith(fs::path(resolved).filename().string(), "ttyS")) return true;
  struct stat st {};
  if (::stat(resolved.c_str(), &st) != 0 || !S_ISCHR(st.st_mode)) return false;
  return major(st.st_rdev) == 4 && minor(st.st_rdev) >= 64;
}

}  // namespace

bool Matches(const PortInfo& p, const PortSelector& sel) {
  if (!p.usb) return false;
  if (sel.usb_vid >= 0 && p.usb_vid != sel.usb_vid) return false;
  if (sel.usb_pid >= 0 && p.usb_pid != sel.usb_pid) return false;
  if (!sel.serial.empty() && p.serial != sel.serial) return false;
  return true;
}

PortCheck CheckPort(const std::string& path, const PortSelector& sel) {
  PortCheck c;
  std::error_code ec;
  c.resolved = fs::weakly_canonical(path, ec).string();
  if (ec || c.resolved.empty()) c.resolved = path;
  // Refuse the machine's own UARTs by name first: nothing below may look at /dev/ttyS*.
  if (StartsWith(fs::path(path).filename().string(), "ttyS") || StartsWith(fs::path(c.resolved).filename().string(), "ttyS")) {
    c.reason = "port " + path + (c.resolved != path ? " (" + c.resolved + ")" : "") +
               " is a built-in UART (/dev/ttyS*, the console on these machines), not the station: refusing to open it";
    return c;
  }
  if (!fs::exists(c.resolved, ec)) {
    c.reason = "port " + path + " does not exist";
    return c;
  }
  if (IsPtyDevice(c.resolved)) {
    c.kind = PortKind::kPty;
    return c;
  }
  if (IsPlatformUart(c.resolved)) {
    c.reason = "port " + path + " (" + c.resolved + ") is a built-in UART, not the station: refusing to open it";
    return c;
  }
  c.info = DescribeTty(fs::path(c.resolved).filename().string(), sel.sys_class_tty, sel.dev_dir);
  if (!c.info.usb) {
    c.reason = "port " + path + (c.resolved != path ? " (" + c.resolved + ")" : "") +
               " is not the station: it has no USB vendor/product id and is not a pseudo-terminal; refusing to open it";
    return c;
  }
  c.kind = PortKind::kUsb;
  return c;
}

std::string ChooseStationPort(const PortSelector& sel) {
  if (!sel.path.empty() && sel.path != "auto") {
    const PortCheck c = CheckPort(sel.path, sel);
    if (c.kind == PortKind::kRefused) throw PortError(CIB_LINK_CLOSED, c.reason);
    if (c.kind == PortKind::kUsb && !Matches(c.info, sel))
      throw PortError(CIB_LINK_CLOSED, "port " + sel.path + " (" + Describe(c.info) + ") does not match the station's USB ids");
    return sel.path;
  }
  std::vector<PortInfo> hits;
  std::string others;
  for (const PortInfo& p : ListPorts(sel.sys_class_tty, sel.dev_dir)) {
    if (Matches(p, sel)) {
      hits.push_back(p);
    } else if (p.usb) {
      others += (others.empty() ? "" : "; ") + Describe(p);
    }
  }
  if (hits.size() == 1) return hits[0].path;
  if (hits.empty())
    throw PortError(CIB_LINK_CLOSED, "no USB serial port matches the station" + (others.empty() ? std::string(" (no USB serial ports at all)") : " (USB serial ports: " + others + ")"));
  std::string list;
  for (const PortInfo& p : hits) list += (list.empty() ? "" : "; ") + Describe(p);
  throw PortError(CIB_LINK_CLOSED, "several USB serial ports match the station, give its path, vid/pid or serial: " + list);
}

std::unique_ptr<SerialPort> OpenStationPort(const PortSelector& sel) {
  const std::string path = ChooseStationPort(sel);
  const PortCheck c = CheckPort(path, sel);
  if (c.kind == PortKind::kPty) return TermiosPort::Open(path, sel.baud);
  if (c.kind == PortKind::kUsb) return SerialportPort::Open(c.resolved, sel.baud);
  throw PortError(CIB_LINK_CLOSED, c.reason);
}

}  // namespace cib::link
