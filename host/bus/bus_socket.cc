#include "bus_socket.h"

#include <arpa/inet.h>
#include <dirent.h>
#include <linux/filter.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace cib::bus {

namespace {

// The UDP/IPv4 sockets of this process.
std::vector<int> UdpSockets() {
  std::vector<int> fds;
  DIR* d = ::opendir("/proc/self/fd");
  if (!d) return fds;
  const int dir_fd = ::dirfd(d);
  while (const dirent* e = ::readdir(d)) {
    const int fd = std::atoi(e->d_name);
    if (e->d_name[0] == '.' || fd == dir_fd) continue;
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISSOCK(st.st_mode)) continue;
    int domain = 0, type = 0;
    socklen_t n = sizeof domain;
    if (::getsockopt(fd, SOL_SOCKET, SO_DOMAIN, &domain, &n) != 0 || domain != AF_INET) continue;
    n = sizeof type;
    if (::getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &n) != 0 || type != SOCK_DGRAM) continue;
    fds.push_back(fd);
  }
  ::closedir(d);
  return fds;
}

// LCM's receiving socket: bound to the group's port (Debian's LCM 1.3.1 binds 0.0.0.0, newer ones
// the group's address).
bool BoundTo(int fd, in_addr group, int port) {
  sockaddr_in a{};
  socklen_t n = sizeof a;
  return ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) == 0 && ntohs(a.sin_port) == port &&
         (a.sin_addr.s_addr == group.s_addr || a.sin_addr.s_addr == htonl(INADDR_ANY));
}

// A socket filter (classic BPF) that takes only datagrams that came in on the loopback interface:
// a socket bound to 0.0.0.0:port also takes unicast datagrams to that port from the network.
bool OnlyFromLoopback(int fd) {
  const unsigned lo = ::if_nametoindex("lo");
  if (lo == 0) return false;
  sock_filter code[] = {
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, static_cast<uint32_t>(SKF_AD_OFF + SKF_AD_IFINDEX)),  // A = ifindex
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, lo, 0, 1),                                           // lo ?
      BPF_STMT(BPF_RET | BPF_K, 0xffffffffu),                                                  // take it whole
      BPF_STMT(BPF_RET | BPF_K, 0),                                                            // drop
  };
  sock_fprog prog{static_cast<unsigned short>(sizeof code / sizeof code[0]), code};
  return ::setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &prog, sizeof prog) == 0;
}

void Fail(const std::string& url, const char* what) {
  throw std::runtime_error("LCM bus " + url + ": cannot keep its sockets on loopback (" + what + ": " +
                           std::strerror(errno) + ")");
}

// Moves this process's sockets of the group to the loopback interface (see bus_socket.h).
void PinToLoopback(const std::string& url, in_addr group, int port) {
  in_addr lo{};
  lo.s_addr = htonl(INADDR_LOOPBACK);
  for (int fd : UdpSockets()) {
    ip_mreq any{};
    any.imr_multiaddr = group;
    any.imr_interface.s_addr = htonl(INADDR_ANY);
    if (BoundTo(fd, group, port)) {
      ::setsockopt(fd, IPPROTO_IP, IP_DROP_MEMBERSHIP, &any, sizeof any);  // absent when pinned before
      ip_mreq on_lo = any;
      on_lo.imr_interface = lo;
      if (::setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &on_lo, sizeof on_lo) != 0 && errno != EADDRINUSE)
        Fail(url, "join on 127.0.0.1");
      const int all = 0;
      if (::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_ALL, &all, sizeof all) != 0) Fail(url, "IP_MULTICAST_ALL");
      if (!OnlyFromLoopback(fd)) Fail(url, "socket filter");
      continue;
    }
    // A sending socket: LCM gives it ttl 0 and joins it to the group too.
    unsigned char ttl = 255;
    socklen_t n = sizeof ttl;
    if (::getsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, &n) != 0 || ttl != 0) continue;
    ::setsockopt(fd, IPPROTO_IP, IP_DROP_MEMBERSHIP, &any, sizeof any);
    if (::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &lo, sizeof lo) != 0) Fail(url, "IP_MULTICAST_IF");
  }
}

std::mutex& OpenMutex() {
  static std::mutex mu;
  return mu;
}

}  // namespace

BusUrl ParseBusUrl(const std::string& url) {
  BusUrl u;
  const std::string scheme = "udpm://";
  if (url.rfind(scheme, 0) != 0) return u;
  u.udpm = true;
  std::string rest = url.substr(scheme.size());
  const size_t q = rest.find('?');
  const std::string query = q == std::string::npos ? "" : rest.substr(q + 1);
  rest = rest.substr(0, q);
  const size_t colon = rest.find(':');
  u.group = rest.substr(0, colon);
  if (u.group.empty()) u.group = "239.255.76.67";
  if (colon != std::string::npos) u.port = std::atoi(rest.c_str() + colon + 1);
  size_t at = 0;
  while (at < query.size()) {
    size_t amp = query.find('&', at);
    if (amp == std::string::npos) amp = query.size();
    const std::string kv = query.substr(at, amp - at);
    if (kv.rfind("ttl=", 0) == 0) u.ttl = std::atoi(kv.c_str() + 4);
    at = amp + 1;
  }
  return u;
}

std::unique_ptr<lcm::LCM> OpenBus(const std::string& url) {
  std::lock_guard<std::mutex> l(OpenMutex());
  auto lcm = std::make_unique<lcm::LCM>(url);
  if (!lcm->good())
    throw std::runtime_error("cannot open the LCM bus at " + url +
                             " (for UDP multicast on this host only: sudo ip route add 224.0.0.0/4 dev lo)");
  const BusUrl u = ParseBusUrl(url);
  if (!u.udpm || u.ttl != 0) return lcm;
  // The receiving socket exists once LCM set up its receive side (getFileno does that).
  if (lcm->getFileno() < 0) throw std::runtime_error("LCM bus " + url + ": cannot set up receiving");
  in_addr group{};
  if (::inet_aton(u.group.c_str(), &group) == 0) throw std::runtime_error("LCM bus " + url + ": bad group address");
  PinToLoopback(url, group, u.port);
  return lcm;
}

}  // namespace cib::bus
