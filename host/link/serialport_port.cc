#include "serialport_port.h"

#include <libserialport.h>  // sp_*

#include "cib/codes.h"  // CIB_LINK_CLOSED

namespace cib::link {

namespace {

std::string LastError() {
  char* m = sp_last_error_message();
  std::string s = m ? m : "unknown error";
  sp_free_error_message(m);
  return s;
}

}  // namespace

std::unique_ptr<SerialportPort> SerialportPort::Open(const std::string& path, int baud) {
  sp_port* p = nullptr;
  if (sp_get_port_by_name(path.c_str(), &p) != SP_OK)
    throw PortError(CIB_LINK_CLOSED, "libserialport does not know port " + path + ": " + LastError());
  // Second guard after open_port.h: never open a port that is not USB (e.g. /dev/ttyS0, the console).
  if (sp_get_port_transport(p) != SP_TRANSPORT_USB) {
    sp_free_port(p);
    throw PortError(CIB_LINK_CLOSED, "port " + path + " is not a USB serial port; refusing to open it (not the station)");
  }
  if (sp_open(p, SP_MODE_READ_WRITE) != SP_OK) {
    const std::string e = LastError();
    sp_free_port(p);
    throw PortError(CIB_LINK_CLOSED, "cannot open " + path + ": " + e);
  }
  if (sp_set_baudrate(p, baud) != SP_OK || sp_set_bits(p, 8) != SP_OK || sp_set_parity(p, SP_PARITY_NONE) != SP_OK ||
      sp_set_stopbits(p, 1) != SP_OK || sp_set_flowcontrol(p, SP_FLOWCONTROL_NONE) != SP_OK) {
    const std::string e = LastError();
    sp_close(p);
    sp_free_port(p);
    throw PortError(CIB_LINK_CLOSED, "cannot configure " + path + " (8N1, " + std::to_string(baud) + " baud): " + e);
  }
  int fd = -1;
  sp_get_port_handle(p, &fd);
  sp_flush(p, SP_BUF_BOTH);
  return std::unique_ptr<SerialportPort>(new SerialportPort(p, fd, path));
}

SerialportPort::~SerialportPort() {
  sp_close(port_);
  sp_free_port(port_);
}

size_t SerialportPort::ReadSome(uint8_t* buf, size_t cap) {
  const int n = sp_nonblocking_read(port_, buf, cap);
  if (n < 0) throw PortError(CIB_LINK_CLOSED, "port " + path_ + " closed: " + LastError());
  return static_cast<size_t>(n);
}

void SerialportPort::WriteAll(const uint8_t* data, size_t n, int timeout_ms) {
  const int k = sp_blocking_write(port_, data, n, static_cast<unsigned>(timeout_ms));
  if (k < 0) throw PortError(CIB_LINK_CLOSED, "port " + path_ + ": write failed: " + LastError());
  if (static_cast<size_t>(k) < n) throw PortError(CIB_LINK_CLOSED, "port " + path_ + ": write timed out");
}

}  // namespace cib::link
