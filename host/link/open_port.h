// Choosing and opening the station's port, and refusing every other one.
//
//   path given, resolving (symlinks followed) to a pseudo-terminal  -> TermiosPort
//       (the emulator prints its /dev/pts/N, often through a symlink; QEMU's -serial pty)
//   path given, resolving to a USB serial device                    -> SerialportPort
//   path given, anything else (/dev/ttyS*, on-board UARTs, files)   -> refused, naming the port
//   no path ("auto"): the USB serial ports matching vid/pid/serial  -> exactly one, or an error
//       listing the candidates
//
// /dev/ttyS* is refused before anything looks at it: on these machines /dev/ttyS0 is the console.
#ifndef CIB_LINK_OPEN_PORT_H
#define CIB_LINK_OPEN_PORT_H

#include <memory>
#include <string>
#include <vector>

#include "port_list.h"
#include "serial_port.h"

namespace cib::link {

// Which port is the station. Empty path and -1 ids mean "any".
struct PortSelector {
  std::string path;       // explicit device path or symlink; "" or "auto" = pick by USB ids
  int usb_vid = -1;       // USB vendor id to match (-1: any)
  int usb_pid = -1;       // USB product id to match (-1: any)
  std::string serial;     // USB serial number to match ("": any)
  int baud = 115200;      // line speed (bits/s), CIB_LINK_BAUD
  // Where the port facts come from (tests point these at a fake tree).
  std::string sys_class_tty = "/sys/class/tty";
  std::string dev_dir = "/dev";
};

enum class PortKind { kPty, kUsb, kRefused };

struct PortCheck {
  PortKind kind = PortKind::kRefused;
  std::string resolved;  // path after following symlinks
  std::string reason;    // why it was refused ("" otherwise)
  PortInfo info;         // USB facts for kUsb
};

// Classifies a path without opening it.
PortCheck CheckPort(const std::string& path, const PortSelector& sel = {});

// True if the selector's vid/pid/serial accept this port.
bool Matches(const PortInfo& p, const PortSelector& sel);

// The device path to open for sel: the explicit path, or the one USB port that matches. Throws
// PortError naming the port and the reason when it is refused, none matches or several do.
std::string ChooseStationPort(const PortSelector& sel);

// ChooseStationPort, then open it with the backend its kind needs. Throws PortError.
std::unique_ptr<SerialPort> OpenStationPort(const PortSelector& sel);

}  // namespace cib::link

#endif
