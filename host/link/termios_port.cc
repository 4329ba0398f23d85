#include "termios_port.h"

#include <fcntl.h>    // open, O_*
#include <poll.h>     // poll: waiting for room when writing
#include <termios.h>  // tcgetattr, cfmakeraw, B115200
#include <unistd.h>   // read, write, close

#include <cerrno>
#include <cstring>  // strerror

#include "cib/codes.h"  // CIB_LINK_CLOSED

namespace cib::link {

namespace {

speed_t SpeedConstant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default: return 0;
  }
}

}  // namespace

bool MakeRaw(int fd, int baud) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) return false;
  cfmakeraw(&t);                  // no echo, no canonical mode, no signals, 8 bits, no parity
  t.c_cflag |= CLOCAL | CREAD;    // ignore modem control lines, enable the receiver
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS);  // one stop bit, no hardware flow control
  t.c_cc[VMIN] = 0;               // read returns what is there (we poll first)
  t.c_cc[VTIME] = 0;
  const speed_t s = SpeedConstant(baud);
  if (s == 0) {
    errno = EINVAL;
    return false;
  }
  cfsetispeed(&t, s);
  cfsetospeed(&t, s);
  return tcsetattr(fd, TCSANOW, &t) == 0;
}

std::unique_ptr<TermiosPort> TermiosPort::Open(const std::string& path, int baud) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw PortError(CIB_LINK_CLOSED, "cannot open " + path + ": " + std::strerror(errno));
  if (!MakeRaw(fd, baud)) {
    const int e = errno;
    ::close(fd);
    throw PortError(CIB_LINK_CLOSED, "cannot set " + path + " to raw mode at " + std::to_string(baud) + " baud: " + std::strerror(e));
  }
  tcflush(fd, TCIOFLUSH);  // drop what an earlier user left in the buffers
  return std::make_unique<TermiosPort>(fd, path);
}

TermiosPort::TermiosPort(int fd, std::string path) : fd_(fd), path_(std::move(path)) {
  const int flags = fcntl(fd_, F_GETFL);
  if (flags >= 0) fcntl(fd_, F_SETFL, flags | O_NONBLOCK);
}

TermiosPort::~TermiosPort() {
  if (fd_ >= 0) ::close(fd_);
}

size_t TermiosPort::ReadSome(uint8_t* buf, size_t cap) {
  for (;;) {
    const ssize_t n = ::read(fd_, buf, cap);
    if (n > 0) return static_cast<size_t>(n);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) break;  // EIO: a pty whose master was closed
    // With VMIN = VTIME = 0 a tty read returns 0 both when nothing is waiting and after a hang-up:
    // poll tells them apart.
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 0) > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)))
      throw PortError(CIB_LINK_CLOSED, "port " + path_ + " hung up");
    return 0;
  }
  throw PortError(CIB_LINK_CLOSED, "port " + path_ + " closed: " + std::strerror(errno));
}

void TermiosPort::WriteAll(const uint8_t* data, size_t n, int timeout_ms) {
  size_t done = 0;
  int waited_ms = 0;
  while (done < n) {
    const ssize_t k = ::write(fd_, data + done, n - done);
    if (k > 0) {
      done += static_cast<size_t>(k);
      continue;
    }
    if (k < 0 && errno == EINTR) continue;
    if (k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      if (waited_ms >= timeout_ms) throw PortError(CIB_LINK_CLOSED, "port " + path_ + ": write timed out (nobody reading?)");
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, 10);
      waited_ms += 10;
      continue;
    }
    throw PortError(CIB_LINK_CLOSED, "port " + path_ + ": write failed: " + std::strerror(errno));
  }
}

}  // namespace cib::link
