#include "support/bus_support.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "bus/bus_socket.h"
#include "bus/command_auth.h"

namespace cib::test {

const bus::BusKey& TestBusKey() {
  static const bus::BusKey key = [] {
    const std::string path =
        (std::filesystem::temp_directory_path() / ("cib-test-bus-" + std::to_string(::getpid()) + ".key")).string();
    ::setenv("CIB_BUS_KEY_FILE", path.c_str(), 1);
    return bus::LoadOrCreateBusKey(path);
  }();
  return key;
}

cib::station_command Signed(cib::station_command c, const bus::BusKey& key) {
  bus::SignCommand(&c, key);
  return c;
}

std::string UniqueBusUrl(int salt) {
  const int port = 40000 + static_cast<int>((static_cast<long>(::getpid()) * 131 + salt * 7919L) % 20000);
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
}

bool MulticastLoopsBack(const std::string& url) {
  std::unique_ptr<lcm::LCM> lcm;
  try {
    lcm = bus::OpenBus(url);
  } catch (const std::exception&) {
    return false;
  }
  bool got = false;
  struct H {
    bool* got;
    void On(const lcm::ReceiveBuffer*, const std::string&) { *got = true; }
  } h{&got};
  lcm->subscribe("CIB_LOOPBACK_PROBE", &H::On, &h);
  const char byte = 1;
  for (int i = 0; i < 5 && !got; ++i) {
    lcm->publish("CIB_LOOPBACK_PROBE", &byte, 1);
    lcm->handleTimeout(200);
  }
  return got;
}

}  // namespace cib::test
