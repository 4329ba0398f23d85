// A byte pipe to the firmware: the one interface the link (link.h) sees, whatever is behind it.
//
// Two backends implement it:
//  * TermiosPort (termios_port.h): pseudo-terminals (the emulator cibfw-sim, QEMU's serial chardev),
//    which libserialport cannot open;
//  * SerialportPort (serialport_port.h): real USB serial adapters through libserialport.
// open_port.h picks one for a path and refuses everything that is not the station.
//
// Both expose a file descriptor, so that the link's I/O thread can wait on the port and on its own
// wake-up descriptor with one poll(2).
#ifndef CIB_LINK_SERIAL_PORT_H
#define CIB_LINK_SERIAL_PORT_H

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace cib::link {

// A port failed: it could not be opened, was refused, or closed under us (unplugged, emulator gone).
// code is one of proto/codes.def (CIB_LINK_CLOSED for a port that went away).
class PortError : public std::runtime_error {
 public:
  PortError(int code, const std::string& message) : std::runtime_error(message), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

class SerialPort {
 public:
  virtual ~SerialPort() = default;
  // Path the port was opened from (as given, before resolving symlinks).
  virtual const std::string& path() const = 0;
  // Backend name ("termios", "libserialport") for logs and status.
  virtual const char* backend() const = 0;
  // Descriptor to poll(2) for POLLIN; stays valid until the port is destroyed.
  virtual int fd() const = 0;
  // Reads what is available now, up to cap bytes, without blocking. Returns the byte count (0 if
  // nothing is waiting). Throws PortError(CIB_LINK_CLOSED) when the port has gone away.
  virtual size_t ReadSome(uint8_t* buf, size_t cap) = 0;
  // Writes all n bytes (waits for the driver's buffer if needed, at most timeout_ms in total).
  // Throws PortError(CIB_LINK_CLOSED) when the port has gone away or the write timed out.
  virtual void WriteAll(const uint8_t* data, size_t n, int timeout_ms = 1000) = 0;
};

}  // namespace cib::link

#endif
