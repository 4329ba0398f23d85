// Bus fixtures for tests: a bus key of the test process, signed commands, bus URLs of their own, and
// whether multicast loops back here (the bus tests skip, saying how to fix it, when it does not).
#ifndef CIB_TESTS_SUPPORT_BUS_SUPPORT_H
#define CIB_TESTS_SUPPORT_BUS_SUPPORT_H

#include <string>

#include "bus/bus_key.h"
#include "cib/station_command.hpp"

namespace cib::test {

// The bus key of this test process: a key file in the temporary folder, made once, and
// CIB_BUS_KEY_FILE set to it so that every cibd, cib and script the test starts uses it too.
const bus::BusKey& TestBusKey();
// c signed with key (utime now, a fresh nonce).
cib::station_command Signed(cib::station_command c, const bus::BusKey& key = TestBusKey());
// A udpm URL (ttl=0) on a port of its own for this process and salt: parallel tests never share one.
std::string UniqueBusUrl(int salt);
// True if a message published through bus::OpenBus(url) comes back to this process.
bool MulticastLoopsBack(const std::string& url);

}  // namespace cib::test

#define CIB_REQUIRE_MULTICAST(url)                                                                          \
  do {                                                                                                      \
    if (!cib::test::MulticastLoopsBack(url))                                                                \
      GTEST_SKIP() << "LCM multicast does not loop back on this machine: run `ip route add 224.0.0.0/4 dev lo`"; \
  } while (0)

#endif
