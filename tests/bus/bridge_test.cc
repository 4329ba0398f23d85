// The LCM bridge over UDP multicast on this host (ttl=0): firmware bytes republished unchanged on
// their channels, host messages published, commands answered, malformed messages reported and
// dropped, commands without the station's key refused (each way of lacking it) and counted, the
// e-stop taken without one, and the sockets on loopback only (a sender on another interface is not
// heard). Each test uses its own port so that parallel test runs never hear each other.
// Multicast needs a route; without one the tests are skipped with the command that adds it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include "bridge.h"
#include "bus_socket.h"
#include "cib/codes.h"
#include "support/bus_support.h"
#include "cib/frame_meta.hpp"
#include "cib/status.hpp"

using namespace cib::bus;
using namespace std::chrono_literals;

namespace {

std::string TestUrl() {
  static std::atomic<int> n{0};
  const int port = 20000 + (static_cast<int>(getpid()) * 7 + n++ * 13) % 30000;
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
}

// A listener on the bus: raw messages by channel.
class Listener {
 public:
  explicit Listener(const std::string& url) : lcm_(OpenBus(url)) {
    lcm_->subscribe(".*", &Listener::On, this);
    thread_ = std::thread([this] {
      while (!stop_) lcm_->handleTimeout(20);
    });
  }
  ~Listener() {
    stop_ = true;
    thread_.join();
  }
  lcm::LCM& lcm() { return *lcm_; }
  // Waits until a message arrives on channel; returns its bytes (empty if none came).
  std::vector<uint8_t> Wait(const std::string& channel, std::chrono::milliseconds limit = 3s) {
    std::unique_lock<std::mutex> l(mu_);
    cv_.wait_for(l, limit, [&] { return Find(channel) >= 0; });
    const int i = Find(channel);
    if (i < 0) return {};
    auto bytes = got_[static_cast<size_t>(i)].second;
    got_.erase(got_.begin() + i);
    return bytes;
  }

 private:
  int Find(const std::string& ch) {
    for (size_t i = 0; i < got_.size(); ++i)
      if (got_[i].first == ch) return static_cast<int>(i);
    return -1;
  }
  void On(const lcm::ReceiveBuffer* rb, const std::string& channel) {
    std::lock_guard<std::mutex> l(mu_);
    const auto* p = static_cast<const uint8_t*>(rb->data);
    got_.push_back({channel, std::vector<uint8_t>(p, p + rb->data_size)});
    cv_.notify_all();
  }
  std::unique_ptr<lcm::LCM> lcm_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<std::pair<std::string, std::vector<uint8_t>>> got_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

#define REQUIRE_MULTICAST() CIB_REQUIRE_MULTICAST(TestUrl())

TEST(Bridge, RepublishesFirmwareBytesUnchangedOnTheirChannel) {
  REQUIRE_MULTICAST();
  const std::string url = TestUrl();
  Bridge bridge(url, nullptr);
  bridge.Start();
  Listener l(url);
  cib::status s{};
  s.mcu_time_us = 123456789;
  s.position = -4242;
  s.boot_id = 77;
  s.block = -1;
  s.stop = -1;
  std::vector<uint8_t> bytes(static_cast<size_t>(s.getEncodedSize()));
  s.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  // The first datagram may go out before the listener's socket has joined: publish until heard.
  std::vector<uint8_t> got;
  for (int i = 0; i < 10 && got.empty(); ++i) {
    cib::link::Incoming in;  // as the link hands it over
    in.type = "status";
    in.fingerprint = cib::status::getHash();
    in.payload = bytes;
    ASSERT_TRUE(bridge.RepublishFirmware(in));
    got = l.Wait("CIB_STATUS", 300ms);
  }
  EXPECT_EQ(got, bytes) << "the same bytes that crossed the serial link";
  cib::status back;
  ASSERT_GE(back.decode(got.data(), 0, static_cast<int>(got.size())), 0);
  EXPECT_EQ(back.position, -4242);
  EXPECT_FALSE(bridge.RepublishFirmware("move", bytes.data(), bytes.size())) << "host -> firmware types have no channel";
  EXPECT_EQ(std::string(ChannelForLinkType("trigger_event")), "CIB_TRIGGER");
  EXPECT_EQ(std::string(ChannelForLinkType("fault_event")), "CIB_FAULT");
  EXPECT_EQ(std::string(ChannelForLinkType("homing_result")), "CIB_HOMING");
  EXPECT_EQ(std::string(ChannelForLinkType("block_event")), "CIB_BLOCK");
  EXPECT_EQ(std::string(ChannelForLinkType("ack")), "CIB_ACK");
}

TEST(Bridge, PublishesHostMessages) {
  REQUIRE_MULTICAST();
  const std::string url = TestUrl();
  Bridge bridge(url, nullptr);
  Listener l(url);
  cib::frame_meta m;
  m.session = "s1";
  m.image_id = "I-07";
  m.block = 0;
  m.stop = 7;
  std::vector<uint8_t> got;
  for (int i = 0; i < 10 && got.empty(); ++i) {
    bridge.Publish(kFrameChannel, m);
    got = l.Wait(kFrameChannel, 300ms);
  }
  cib::frame_meta back;
  ASSERT_GE(back.decode(got.data(), 0, static_cast<int>(got.size())), 0);
  EXPECT_EQ(back.image_id, "I-07");
  EXPECT_EQ(back.stop, 7);
}

BridgeOptions WithKey(const cib::bus::BusKey& key) {
  BridgeOptions o;
  o.key = key;
  return o;
}

struct CommandBus {
  explicit CommandBus(BridgeOptions options = WithKey(cib::test::TestBusKey()))
      : url(TestUrl()),
        bridge(url,
               [this](const cib::station_command& c, Bridge::Reply reply) {
                 handled++;
                 reply(CIB_OK, "", "jog to " + std::to_string(c.angle_deg) + " deg accepted");
               },
               [this](const std::string& e) {
                 std::lock_guard<std::mutex> lk(mu);
                 errors.push_back(e);
               },
               options),
        listener(url) {
    bridge.Start();
  }
  // Publishes a command, signed with the test key, until its result comes back; returns the result.
  bool Roundtrip(const cib::station_command& c, cib::command_result* r) {
    return Send([&] { return cib::test::Signed(c); }, r);
  }
  // Publishes what make() gives (again for every try) until a result comes back.
  template <typename Make>
  bool Send(Make make, cib::command_result* r) {
    for (int i = 0; i < 10; ++i) {
      const cib::station_command c = make();
      listener.lcm().publish(kCommandChannel, &c);
      auto got = listener.Wait(kCommandResultChannel, 300ms);
      if (!got.empty()) return r->decode(got.data(), 0, static_cast<int>(got.size())) >= 0;
    }
    return false;
  }
  std::string url;
  std::atomic<int> handled{0};
  std::mutex mu;
  std::vector<std::string> errors;
  Bridge bridge;
  Listener listener;
};

TEST(Bridge, ValidCommandGoesToTheHandlerAndIsAnswered) {
  REQUIRE_MULTICAST();
  CommandBus bus;
  cib::station_command c{};
  c.request_id = 991;
  c.client = "test";
  c.action = cib::station_command::JOG;
  c.angle_deg = 12.5;
  cib::command_result r;
  ASSERT_TRUE(bus.Roundtrip(c, &r));
  EXPECT_EQ(r.request_id, 991);
  EXPECT_EQ(r.status, CIB_OK);
  EXPECT_EQ(r.client, "test");
  EXPECT_NE(r.message.find("12.5"), std::string::npos) << r.message;
  EXPECT_GE(bus.handled, 1);
}

TEST(Bridge, OutOfRangeCommandIsRefusedNamingTheField) {
  REQUIRE_MULTICAST();
  CommandBus bus;
  cib::station_command c{};
  c.request_id = 5;
  c.action = cib::station_command::RUN_BLOCK;
  c.block = 0;
  c.n_stops = 0;
  cib::command_result r;
  ASSERT_TRUE(bus.Roundtrip(c, &r));
  EXPECT_EQ(r.request_id, 5);
  EXPECT_EQ(r.status, CIB_ERR_BAD_ARGUMENT);
  EXPECT_EQ(r.field, "n_stops");
  EXPECT_NE(r.message.find("run_block"), std::string::npos) << r.message;
  EXPECT_EQ(bus.handled, 0) << "refused before the handler";
}

TEST(Bridge, MalformedMessageIsReportedWithItsChannelAndDropped) {
  REQUIRE_MULTICAST();
  CommandBus bus;
  const uint8_t junk[] = {0xde, 0xad, 0xbe, 0xef, 1, 2, 3};
  for (int i = 0; i < 10; ++i) {
    bus.listener.lcm().publish(kCommandChannel, junk, sizeof junk);
    std::this_thread::sleep_for(100ms);
    std::lock_guard<std::mutex> l(bus.mu);
    if (!bus.errors.empty()) break;
  }
  {
    std::lock_guard<std::mutex> l(bus.mu);
    ASSERT_FALSE(bus.errors.empty());
    EXPECT_NE(bus.errors[0].find("CIB_COMMAND"), std::string::npos) << bus.errors[0];
    EXPECT_NE(bus.errors[0].find("malformed"), std::string::npos) << bus.errors[0];
  }
  EXPECT_TRUE(bus.listener.Wait(kCommandResultChannel, 200ms).empty()) << "no result for a message that is not a command";
  EXPECT_GE(bus.bridge.stats().malformed, 1u);
  EXPECT_EQ(bus.handled, 0);
  // A valid command after it still works.
  cib::station_command c{};
  c.request_id = 6;
  c.action = cib::station_command::HOME;
  cib::command_result r;
  ASSERT_TRUE(bus.Roundtrip(c, &r));
  EXPECT_EQ(r.status, CIB_OK);
}

// Each way of lacking the station's key is refused ERR_NOT_AUTHORIZED with its reason, before the
// handler and the range checks, counted, and logged through on_error.
TEST(Bridge, CommandsWithoutTheStationsKeyAreRefusedCountedAndLogged) {
  REQUIRE_MULTICAST();
  CommandBus bus;
  cib::station_command home{};
  home.request_id = 11;
  home.client = "intruder";
  home.action = cib::station_command::HOME;
  cib::bus::BusKey other;
  other.bytes.fill(7);
  struct Case {
    const char* what;
    std::function<cib::station_command()> make;
    const char* reason;
  };
  const std::vector<Case> cases = {
      {"unsigned", [&] { cib::station_command c = home; c.utime = EpochNowUs(); return c; }, "no proof"},
      {"another key", [&] { return cib::test::Signed(home, other); }, "mac does not match"},
      {"changed after signing", [&] { cib::station_command c = cib::test::Signed(home); c.action = cib::station_command::JOG; return c; },
       "mac does not match"},
      {"an hour old", [&] {
         cib::station_command c = cib::test::Signed(home);
         c.utime -= 3600LL * 1000000;
         const auto mac = CommandMac(c, cib::test::TestBusKey());
         for (size_t i = 0; i < mac.size(); ++i) c.mac[i] = static_cast<int8_t>(mac[i]);
         return c;
       }, "from the station's clock"},
  };
  for (const Case& k : cases) {
    cib::command_result r;
    ASSERT_TRUE(bus.Send(k.make, &r)) << k.what;
    EXPECT_EQ(r.status, CIB_ERR_NOT_AUTHORIZED) << k.what;
    EXPECT_EQ(r.field, "mac") << k.what;
    EXPECT_NE(r.message.find(k.reason), std::string::npos) << k.what << ": " << r.message;
  }
  EXPECT_EQ(bus.handled, 0) << "nothing reached the handler";
  EXPECT_GE(bus.bridge.stats().unauthorized, cases.size());
  std::lock_guard<std::mutex> l(bus.mu);
  ASSERT_FALSE(bus.errors.empty());
  EXPECT_NE(bus.errors[0].find("refused home from \"intruder\""), std::string::npos) << bus.errors[0];
}

// A command heard twice (recorded and played again) is taken once.
TEST(Bridge, AReplayedCommandIsRefused) {
  REQUIRE_MULTICAST();
  CommandBus bus;
  cib::station_command c{};
  c.request_id = 12;
  c.action = cib::station_command::HOME;
  const cib::station_command signed_once = cib::test::Signed(c);
  cib::command_result first, second;
  ASSERT_TRUE(bus.Send([&] { return signed_once; }, &first));
  EXPECT_EQ(first.status, CIB_OK) << first.message;
  // Results of extra tries of the first send may still come: wait for the replay's refusal.
  bool refused = false;
  for (int i = 0; i < 10 && !refused; ++i) {
    ASSERT_TRUE(bus.Send([&] { return signed_once; }, &second));
    refused = second.status == CIB_ERR_NOT_AUTHORIZED;
  }
  EXPECT_TRUE(refused);
  EXPECT_NE(second.message.find("replayed"), std::string::npos) << second.message;
  EXPECT_EQ(bus.handled, 1);
}

// The e-stop is the one command any local process may send: unsigned it reaches the handler, also
// when the bridge has no key at all (which then refuses everything else).
TEST(Bridge, TheEstopNeedsNoKey) {
  REQUIRE_MULTICAST();
  CommandBus bus(BridgeOptions{});
  cib::station_command estop{};
  estop.request_id = 13;
  estop.action = cib::station_command::ESTOP;
  cib::command_result r;
  ASSERT_TRUE(bus.Send([&] { return estop; }, &r));
  EXPECT_EQ(r.status, CIB_OK) << r.message;
  EXPECT_EQ(bus.handled, 1);
  cib::station_command home = estop;
  home.action = cib::station_command::HOME;
  ASSERT_TRUE(bus.Roundtrip(home, &r));
  EXPECT_EQ(r.status, CIB_ERR_NOT_AUTHORIZED);
  EXPECT_NE(r.message.find("no bus key"), std::string::npos) << r.message;
  EXPECT_EQ(bus.handled, 1);
}

// An address of this host that is not loopback (the LAN's), or "" if it has none.
std::string NonLoopbackAddress() {
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return "";
  std::string found;
  for (ifaddrs* i = list; i && found.empty(); i = i->ifa_next) {
    if (!i->ifa_addr || i->ifa_addr->sa_family != AF_INET) continue;
    const auto* a = reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
    if ((ntohl(a->sin_addr.s_addr) >> 24) == 127) continue;
    char buf[INET_ADDRSTRLEN];
    found = ::inet_ntop(AF_INET, &a->sin_addr, buf, sizeof buf);
  }
  ::freeifaddrs(list);
  return found;
}

// A datagram of the LCM bus sent out of interface `from` (multicast TTL 0, looped back by this host
// as if it had come in there): the short LCM header, the channel, the payload.
// With `to` set, the datagram goes to that address (unicast) and the bus's port instead.
void SendFromInterface(const std::string& url, const std::string& from, const std::string& channel,
                       const std::vector<uint8_t>& payload, const std::string& to_address = "") {
  const BusUrl u = ParseBusUrl(url);
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  unsigned char ttl = 0;
  ::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
  in_addr iface{};
  ::inet_aton(from.c_str(), &iface);
  ASSERT_EQ(::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &iface, sizeof iface), 0);
  std::vector<uint8_t> packet = {'L', 'C', '0', '2', 0, 0, 0, 1};
  packet.insert(packet.end(), channel.begin(), channel.end());
  packet.push_back(0);
  packet.insert(packet.end(), payload.begin(), payload.end());
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(u.port));
  ::inet_aton((to_address.empty() ? u.group : to_address).c_str(), &to.sin_addr);
  ::sendto(fd, packet.data(), packet.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
  ::close(fd);
}

// With ttl=0 the bridge hears the bus on loopback only: an e-stop (the one command that needs no
// key) sent through the LAN interface, to the group or straight to the bus's port on the LAN
// address, does not reach it; the same through loopback does.
TEST(Bridge, WithTtl0ItHearsLoopbackOnly) {
  REQUIRE_MULTICAST();
  const std::string lan = NonLoopbackAddress();
  if (lan.empty()) GTEST_SKIP() << "this host has no interface but loopback";
  CommandBus bus;
  cib::station_command estop{};
  estop.request_id = 14;
  estop.action = cib::station_command::ESTOP;
  std::vector<uint8_t> bytes(static_cast<size_t>(estop.getEncodedSize()));
  estop.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  for (int i = 0; i < 5; ++i) {
    SendFromInterface(bus.url, lan, kCommandChannel, bytes);
    SendFromInterface(bus.url, lan, kCommandChannel, bytes, lan);
  }
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(bus.bridge.stats().commands, 0u) << "a datagram from " << lan << " was heard";
  for (int i = 0; i < 10 && bus.handled == 0; ++i) {
    SendFromInterface(bus.url, "127.0.0.1", kCommandChannel, bytes);
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_GE(bus.handled, 1) << "the same through loopback is heard";
}

}  // namespace
