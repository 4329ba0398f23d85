// libserialport backend: real serial ports (USB serial adapters, the board's USB CDC ACM port).
// libserialport cannot open pseudo-terminals; those go through TermiosPort (open_port.h decides).
#ifndef CIB_LINK_SERIALPORT_PORT_H
#define CIB_LINK_SERIALPORT_PORT_H

#include <memory>
#include <string>

#include "serial_port.h"

struct sp_port;  // libserialport's handle

namespace cib::link {

class SerialportPort : public SerialPort {
 public:
  // Opens path 8N1 without flow control at baud. Refuses (PortError) a port that libserialport does
  // not see as USB: the station is always behind USB, and a native UART here is the console.
  static std::unique_ptr<SerialportPort> Open(const std::string& path, int baud);
  ~SerialportPort() override;
  SerialportPort(const SerialportPort&) = delete;
  SerialportPort& operator=(const SerialportPort&) = delete;

  const std::string& path() const override { return path_; }
  const char* backend() const override { return "libserialport"; }
  int fd() const override { return fd_; }
  size_t ReadSome(uint8_t* buf, size_t cap) override;
  void WriteAll(const uint8_t* data, size_t n, int timeout_ms) override;

 private:
  SerialportPort(sp_port* port, int fd, std::string path) : port_(port), fd_(fd), path_(std::move(path)) {}
  sp_port* port_;
  int fd_;
  std::string path_;
};

}  // namespace cib::link

#endif
