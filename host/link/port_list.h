// Which serial ports this machine has, read from sysfs without opening any of them.
//
// libserialport's sp_list_ports() opens every serial8250 device (/dev/ttyS*) to ask the driver
// whether a UART is really there; on these machines /dev/ttyS0 is the console, and the station must
// never touch it. So the list is read from /sys/class/tty: a tty whose device sits below a USB device
// gets that device's idVendor, idProduct, serial, manufacturer and product. Nothing is opened.
#ifndef CIB_LINK_PORT_LIST_H
#define CIB_LINK_PORT_LIST_H

#include <string>
#include <vector>

namespace cib::link {

struct PortInfo {
  std::string path;          // device node, e.g. /dev/ttyACM0
  bool usb = false;          // the tty sits below a USB device
  int usb_vid = -1;          // USB vendor id (-1 if not USB)
  int usb_pid = -1;          // USB product id (-1 if not USB)
  std::string serial;        // USB serial number ("" if none)
  std::string manufacturer;  // USB manufacturer string
  std::string description;   // USB product string, or the tty name
};

// Serial ports with a hardware device behind them (virtual consoles and ptys have none), sorted by
// path. sys_class_tty and dev_dir are parameters so that tests can point them at a fake tree.
std::vector<PortInfo> ListPorts(const std::string& sys_class_tty = "/sys/class/tty", const std::string& dev_dir = "/dev");

// The entry of ListPorts for one tty name (e.g. "ttyUSB0"); usb = false if it has no USB parent.
PortInfo DescribeTty(const std::string& name, const std::string& sys_class_tty = "/sys/class/tty",
                     const std::string& dev_dir = "/dev");

// "0483:5740 serial=ABC 'STM32 Virtual ComPort'" for messages and `cib ports`.
std::string Describe(const PortInfo& p);

}  // namespace cib::link

#endif
