#include "port_list.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace cib::link {

namespace fs = std::filesystem;

namespace {

// First line of a sysfs attribute file, "" if absent.
std::string ReadAttr(const fs::path& p) {
  std::ifstream in(p);
  std::string s;
  if (in) std::getline(in, s);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

int ParseHex(const std::string& s) {
  if (s.empty()) return -1;
  try {
    return static_cast<int>(std::stoul(s, nullptr, 16));
  } catch (...) {
    return -1;
  }
}

}  // namespace

PortInfo DescribeTty(const std::string& name, const std::string& sys_class_tty, const std::string& dev_dir) {
  PortInfo info;
  info.path = (fs::path(dev_dir) / name).string();
  info.description = name;
  std::error_code ec;
  const fs::path dev_link = fs::path(sys_class_tty) / name / "device";
  if (!fs::exists(dev_link, ec)) return info;
  // Walk up from the tty's device (a USB interface for ttyUSB/ttyACM) to the USB device, the first
  // ancestor that has idVendor and idProduct.
  fs::path dir = fs::canonical(dev_link, ec);
  if (ec) return info;
  for (int depth = 0; depth < 8 && !dir.empty() && dir != dir.root_path(); ++depth, dir = dir.parent_path()) {
    if (fs::exists(dir / "idVendor", ec) && fs::exists(dir / "idProduct", ec)) {
      info.usb = true;
      info.usb_vid = ParseHex(ReadAttr(dir / "idVendor"));
      info.usb_pid = ParseHex(ReadAttr(dir / "idProduct"));
      info.serial = ReadAttr(dir / "serial");
      info.manufacturer = ReadAttr(dir / "manufacturer");
      const std::string product = ReadAttr(dir / "product");
      if (!product.empty()) info.description = product;
      break;
    }
  }
  return info;
}

std::vector<PortInfo> ListPorts(const std::string& sys_class_tty, const std::string& dev_dir) {
  std::vector<PortInfo> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(sys_class_tty, ec)) {
    const std::string name = e.path().filename().string();
    if (!fs::exists(e.path() / "device", ec)) continue;  // virtual tty (console, ptmx, ttyN)
    out.push_back(DescribeTty(name, sys_class_tty, dev_dir));
  }
  std::sort(out.begin(), out.end(), [](const PortInfo& a, const PortInfo& b) { return a.path < b.path; });
  return out;
}

std::string Describe(const PortInfo& p) {
  if (!p.usb) return p.path + " (not USB)";
  char ids[16];
  std::snprintf(ids, sizeof ids, "%04x:%04x", p.usb_vid & 0xFFFF, p.usb_pid & 0xFFFF);
  std::string s = p.path + " " + ids;
  if (!p.serial.empty()) s += " serial=" + p.serial;
  if (!p.manufacturer.empty() || !p.description.empty()) s += " '" + (p.manufacturer.empty() ? "" : p.manufacturer + " ") + p.description + "'";
  return s;
}

}  // namespace cib::link
