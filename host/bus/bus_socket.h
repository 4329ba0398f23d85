// The LCM instances of CIB Station, opened so that with ttl=0 their sockets stay on loopback.
//
// LCM 1.3.1's udpm provider joins its multicast group on the interface of the default route (the
// LAN), whatever the ttl: ttl=0 keeps our packets on the host, but a host on the same network could
// still send to us. OpenBus() opens the LCM instance, makes it set up its receiving socket, and
// then, for a URL with ttl=0 (LCM's default), moves its sockets to the loopback interface:
//   * the receiving socket leaves the group on the default interface, joins it on 127.0.0.1 and
//     takes only datagrams that arrive there (IP_MULTICAST_ALL off, and a socket filter that drops
//     whatever did not come in on `lo`: LCM binds it to 0.0.0.0:port, where unicast datagrams from
//     the network would also land);
//   * the sending socket leaves the group and sends through 127.0.0.1 (IP_MULTICAST_IF).
// Every LCM user of the repository opens its bus this way (cibd, `cib` clients, `cib replay`, the
// session's recorder, tools/scripts/acquire.py the same in Python), so they hear each other. Stock
// LCM tools (lcm-logplayer, lcm-spy) use the default interface: give them the loopback route
// (`ip route add 224.0.0.0/4 dev lo`) or a URL with ttl >= 1, which is left as LCM makes it.
#ifndef CIB_BUS_BUS_SOCKET_H
#define CIB_BUS_BUS_SOCKET_H

#include <lcm/lcm-cpp.hpp>

#include <memory>
#include <string>

namespace cib::bus {

struct BusUrl {
  bool udpm = false;
  std::string group;  // "239.255.76.67"
  int port = 7667;
  int ttl = 0;
};
// Parses an LCM URL ("udpm://239.255.76.67:7667?ttl=0"); other providers give udpm = false.
BusUrl ParseBusUrl(const std::string& url);

// An LCM instance for url, its sockets on loopback when the URL is udpm with ttl=0. Throws
// std::runtime_error naming the URL when LCM cannot open it or the sockets cannot be moved.
std::unique_ptr<lcm::LCM> OpenBus(const std::string& url);

}  // namespace cib::bus

#endif
