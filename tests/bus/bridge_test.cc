// The LCM bridge over UDP multicast on this host (ttl=0): firmware bytes republished unchanged on
// their channels, host messages published, commands answered, malformed messages reported and
// dropped. Each test uses its own port so that parallel test runs never hear each other.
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

#include "bridge.h"
#include "cib/codes.h"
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
  explicit Listener(const std::string& url) : lcm_(url) {
    if (lcm_.good()) lcm_.subscribe(".*", &Listener::On, this);
    thread_ = std::thread([this] {
      while (!stop_ && lcm_.good()) lcm_.handleTimeout(20);
    });
  }
  ~Listener() {
    stop_ = true;
    thread_.join();
  }
  bool good() { return lcm_.good(); }
  lcm::LCM& lcm() { return lcm_; }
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
  lcm::LCM lcm_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<std::pair<std::string, std::vector<uint8_t>>> got_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Multicast loopback works here (a route exists and the kernel loops our own datagrams back).
bool MulticastWorks(std::string* why) {
  const std::string url = TestUrl();
  lcm::LCM probe(url);
  if (!probe.good()) {
    *why = "LCM could not open " + url;
    return false;
  }
  Listener l(url);
  const uint8_t b[1] = {1};
  for (int i = 0; i < 5; ++i) {
    probe.publish("CIB_PROBE", b, 1);
    if (!l.Wait("CIB_PROBE", 200ms).empty()) return true;
  }
  *why = "no multicast datagram came back on " + url;
  return false;
}

#define REQUIRE_MULTICAST()                                                                                \
  do {                                                                                                     \
    std::string why;                                                                                       \
    if (!MulticastWorks(&why)) {                                                                           \
      std::fprintf(stderr, "UDP multicast does not work on this host (%s). Fix: sudo ip route add 224.0.0.0/4 dev lo\n", why.c_str()); \
      GTEST_SKIP() << why << "; fix: sudo ip route add 224.0.0.0/4 dev lo";                               \
    }                                                                                                      \
  } while (0)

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

struct CommandBus {
  CommandBus()
      : url(TestUrl()),
        bridge(url,
               [this](const cib::station_command& c, Bridge::Reply reply) {
                 handled++;
                 reply(CIB_OK, "", "jog to " + std::to_string(c.angle_deg) + " deg accepted");
               },
               [this](const std::string& e) {
                 std::lock_guard<std::mutex> lk(mu);
                 errors.push_back(e);
               }),
        listener(url) {
    bridge.Start();
  }
  // Publishes a command until its result comes back; returns the result.
  bool Roundtrip(const cib::station_command& c, cib::command_result* r) {
    for (int i = 0; i < 10; ++i) {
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

}  // namespace
