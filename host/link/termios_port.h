// termios backend: raw 8N1 at the link speed on a tty the kernel gives us directly (pseudo-terminals
// of the emulator and of QEMU). Non-blocking reads; the link waits with poll(2) on fd().
#ifndef CIB_LINK_TERMIOS_PORT_H
#define CIB_LINK_TERMIOS_PORT_H

#include <memory>
#include <string>

#include "serial_port.h"

namespace cib::link {

class TermiosPort : public SerialPort {
 public:
  // Opens path (O_NOCTTY | O_NONBLOCK) and puts it in raw mode at baud (bits/s). Throws PortError
  // naming the path on failure. Does not check whether the path is the station: open_port.h does.
  static std::unique_ptr<TermiosPort> Open(const std::string& path, int baud);
  // Wraps a descriptor already open (e.g. one end of an openpty pair in tests); takes ownership.
  TermiosPort(int fd, std::string path);
  ~TermiosPort() override;
  TermiosPort(const TermiosPort&) = delete;
  TermiosPort& operator=(const TermiosPort&) = delete;

  const std::string& path() const override { return path_; }
  const char* backend() const override { return "termios"; }
  int fd() const override { return fd_; }
  size_t ReadSome(uint8_t* buf, size_t cap) override;
  void WriteAll(const uint8_t* data, size_t n, int timeout_ms) override;

 private:
  int fd_;
  std::string path_;
};

// Puts an open tty descriptor in raw mode (no echo, no line editing, no CR/LF translation, 8N1,
// receiver on, modem lines ignored) at baud. Returns false (errno set) if tcsetattr fails.
bool MakeRaw(int fd, int baud);

}  // namespace cib::link

#endif
