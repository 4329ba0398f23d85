// The host's link against a fake firmware behind a real pseudo-terminal (fake_firmware.h): handshake
// and refusal of incompatible firmware, acks and naks, timeouts, events exactly once with gap
// recovery, resets (boot id), unplug and replug, a damaged line, the emergency stop past a full
// window, clock sync. Waits are bounded polls of an outcome; nothing asserts a duration.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "cib/codes.h"
#include "fake_firmware.h"
#include "link.h"
#include "open_port.h"

using namespace cib::link;
using cib::testing::FakeFirmware;
using namespace std::chrono_literals;

namespace {

bool WaitFor(const std::function<bool()>& pred, std::chrono::milliseconds limit = 10s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return pred();
}

cib::move Move(int32_t target) {
  cib::move m;
  m.host_time_us = HostNowUs();
  m.relative = 0;
  m.target = target;
  return m;
}

// What the link handed to the application.
struct Inbox {
  std::mutex mu;
  std::vector<Incoming> messages;
  std::vector<ResetInfo> resets;
  std::vector<int> trigger_stops() {
    std::lock_guard<std::mutex> l(mu);
    std::vector<int> v;
    for (const Incoming& in : messages) {
      cib::trigger_event e;
      if (in.Decode(&e)) v.push_back(e.stop);
    }
    return v;
  }
  std::vector<cib::fault_event> faults() {
    std::lock_guard<std::mutex> l(mu);
    std::vector<cib::fault_event> v;
    for (const Incoming& in : messages) {
      cib::fault_event e;
      if (in.Decode(&e)) v.push_back(e);
    }
    return v;
  }
};

struct Harness {
  explicit Harness(FakeFirmware::Options fo = {}, LinkOptions lo = {}) : fw(fo) {
    fw.Start();
    Link::Callbacks cb;
    cb.on_message = [this](const Incoming& in) {
      std::lock_guard<std::mutex> l(inbox.mu);
      inbox.messages.push_back(in);
    };
    cb.on_state = [](LinkState s, const std::string& why) { if (getenv("CIB_LINK_DEBUG")) fprintf(stderr, "link: %s (%s)\n", LinkStateName(s), why.c_str()); };
    cb.on_reset = [this](const ResetInfo& r) {
      std::lock_guard<std::mutex> l(inbox.mu);
      inbox.resets.push_back(r);
    };
    // The real selection path: the fake's pty goes through OpenStationPort like the emulator's.
    link = std::make_unique<Link>(
        [this] {
          PortSelector s;
          s.path = fw.path();
          return OpenStationPort(s);
        },
        lo, cb);
    link->Start();
  }
  ~Harness() {
    link->Stop();
    fw.Stop();
  }
  FakeFirmware fw;
  Inbox inbox;
  std::unique_ptr<Link> link;
};

TEST(Link, IdentifiesACompatibleFirmware) {
  Harness h;
  const IdentifyResult r = h.link->WaitIdentified(5s);
  ASSERT_EQ(r.status, CIB_OK) << r.message;
  EXPECT_TRUE(r.differing_types.empty());
  EXPECT_EQ(r.reply.boot_id, h.fw.boot_id());
  EXPECT_TRUE(WaitFor([&] { return h.link->state() == LinkState::kReady; }));
  EXPECT_TRUE(WaitFor([&] { return h.link->boot_id() == h.fw.boot_id(); }));
  EXPECT_NE(h.link->port_description().find("termios"), std::string::npos) << h.link->port_description();
}

TEST(Link, RefusesAnotherProtocolVersionAndSendsItNothing) {
  FakeFirmware::Options fo;
  fo.protocol_version = 99;
  Harness h(fo);
  const IdentifyResult r = h.link->WaitIdentified(5s);
  ASSERT_EQ(r.status, CIB_LINK_VERSION_MISMATCH);
  EXPECT_NE(r.message.find("99"), std::string::npos) << r.message;
  EXPECT_TRUE(WaitFor([&] { return h.link->state() == LinkState::kIncompatible; }));
  const CommandResult c = h.link->Send(Move(10)).get();
  EXPECT_EQ(c.status, CIB_LINK_VERSION_MISMATCH) << c.message;
  EXPECT_EQ(h.fw.executed().size(), 0u);
}

TEST(Link, RefusesDifferentTypesNamingThem) {
  FakeFirmware::Options fo;
  fo.wrong_fingerprint_index = 4;  // run_block in proto/link_types.txt
  Harness h(fo);
  const IdentifyResult r = h.link->WaitIdentified(5s);
  ASSERT_EQ(r.status, CIB_LINK_TYPES_MISMATCH);
  ASSERT_EQ(r.differing_types.size(), 1u);
  EXPECT_EQ(r.differing_types[0], "run_block");
  EXPECT_NE(r.message.find("run_block"), std::string::npos) << r.message;
  EXPECT_EQ(h.link->Send(Move(1)).get().status, CIB_LINK_TYPES_MISMATCH);
}

TEST(Link, CommandsAreAcknowledgedAndExecutedInOrder) {
  Harness h;
  ASSERT_EQ(h.link->WaitIdentified(5s).status, CIB_OK);
  std::vector<std::future<CommandResult>> f;
  for (int i = 0; i < 40; ++i) f.push_back(h.link->Send(Move(i * 10)));
  for (auto& x : f) {
    const CommandResult r = x.get();
    EXPECT_EQ(r.status, CIB_OK) << r.message;
    EXPECT_EQ(r.type, "move");
    EXPECT_EQ(r.boot_id, h.fw.boot_id());
  }
  const auto ex = h.fw.executed();
  ASSERT_EQ(ex.size(), 40u);
  for (int i = 0; i < 40; ++i) {
    cib::move m;
    ASSERT_GE(m.decode(ex[static_cast<size_t>(i)].payload.data(), 0, static_cast<int>(ex[static_cast<size_t>(i)].payload.size())), 0);
    EXPECT_EQ(m.target, i * 10);
  }
  const LinkStats s = h.link->stats();
  EXPECT_EQ(s.commands_acked, 40u);
  EXPECT_EQ(s.naks, 0u);
  EXPECT_GT(s.srtt_us, 0u);
}

TEST(Link, NakCarriesTheCodeAndItsMessage) {
  Harness h;
  ASSERT_EQ(h.link->WaitIdentified(5s).status, CIB_OK);
  h.fw.SetNak(cib::move::getHash(), CIB_ERR_NOT_HOMED, 0);
  const CommandResult r = h.link->Send(Move(5)).get();
  EXPECT_EQ(r.status, CIB_ERR_NOT_HOMED);
  EXPECT_NE(r.message.find("ERR_NOT_HOMED"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("not homed"), std::string::npos) << r.message;
  h.fw.SetNak(cib::configure::getHash(), CIB_ERR_CONFIG_SPEED, 123456);
  cib::configure c{};
  const CommandResult rc = h.link->Send(c).get();
  EXPECT_EQ(rc.status, CIB_ERR_CONFIG_SPEED);
  EXPECT_EQ(rc.detail, 123456);
  EXPECT_NE(rc.message.find("123456"), std::string::npos) << rc.message;
  EXPECT_EQ(h.link->stats().naks, 2u);
}

TEST(Link, UnansweredCommandTimesOutAndTheLinkRecovers) {
  LinkOptions lo;
  lo.initial_rto_us = 20000;
  lo.max_tries = 3;
  Harness h({}, lo);
  ASSERT_EQ(h.link->WaitIdentified(5s).status, CIB_OK);
  ASSERT_EQ(h.link->Send(Move(1)).get().status, CIB_OK);
  h.fw.SetMute(true);
  const CommandResult r = h.link->Send(Move(2)).get();
  EXPECT_EQ(r.status, CIB_LINK_TIMEOUT) << r.message;
  EXPECT_NE(r.message.find("LINK_TIMEOUT"), std::string::npos);
  EXPECT_GE(h.link->stats().retransmits, 2u);
  h.fw.SetMute(false);
  // The window was resynchronised: the next command starts a new sequence and gets through.
  EXPECT_EQ(h.link->Send(Move(3)).get().status, CIB_OK);
  EXPECT_EQ(h.fw.executed_count(cib::move::getHash()), 2);
}

TEST(Link, EventsArriveOnceAndGapsAreFilledByResend) {
  Harness h;
  ASSERT_EQ(h.link->WaitIdentified(5s).status, CIB_OK);
  for (int i = 0; i < 10; ++i) h.fw.EmitTrigger(0, static_cast<int16_t>(i));
  h.fw.SwallowEvents(3);  // stops 10, 11, 12 are numbered but never leave the first time
  // A few more, then wait for them: the fake's ring holds 16 events, like the firmware's.
  for (int i = 10; i < 16; ++i) h.fw.EmitTrigger(0, static_cast<int16_t>(i));
  ASSERT_TRUE(WaitFor([&] { return h.inbox.trigger_stops().size() >= 16; }));
  for (int i = 16; i < 30; ++i) h.fw.EmitTrigger(0, static_cast<int16_t>(i));
  ASSERT_TRUE(WaitFor([&] { return h.inbox.trigger_stops().size() >= 30; }));
  std::this_thread::sleep_for(100ms);  // let any duplicate show itself
  std::vector<int> stops = h.inbox.trigger_stops();
  ASSERT_EQ(stops.size(), 30u) << "every event exactly once";
  std::vector<int> sorted = stops;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 30; ++i) EXPECT_EQ(sorted[static_cast<size_t>(i)], i);
  // In order of arrival: the first ten came first, the three recovered ones after stop 13.
  for (int i = 0; i < 10; ++i) EXPECT_EQ(stops[static_cast<size_t>(i)], i);
  EXPECT_GE(h.fw.resend_requests(), 1);
  const LinkStats s = h.link->stats();
  EXPECT_GE(s.gaps, 1u);
  EXPECT_GE(s.resend_requests, 1u);
  EXPECT_EQ(s.events_delivered, 30u);
}

TEST(Link, ALostLastEventIsNoticedFromStatus) {
  Harness h;
  ASSERT_EQ(h.link->WaitIdentified(5s).status, CIB_OK);
  h.fw.EmitTrigger(1, 0);
  ASSERT_TRUE(WaitFor([&] { return h.inbox.trigger_stops().size() == 1; }));
  h.fw.SwallowEvents(1);
  h.fw.EmitTrigger(1, 1);  // nothing follows it: only status.events_sent reveals it
  ASSERT_TRUE(WaitFor([&] { return h.inbox.trigger_stops().size() == 2; }));
  EXPECT_EQ(h.inbox.trigger_stops()[1], 1);
}

TEST(Link, EventsGoneFromTheRingAreGivenUpAndCounted) {
  Harness h;
  ASSERT_EQ(h.link->WaitIdentified(5s).status, CIB_OK);
  h.fw.EmitTrigger(0, 0);
  ASSERT_TRUE(WaitFor([&] { return h.inbox.trigger_stops().size() == 1; }));
  h.fw.SwallowEvents(2);
  h.fw.EmitTrigger(0, 1);
  h.fw.EmitTrigger(0, 2);
  h.fw.ClearEventRing();  // the firmware no longer has them
  h.fw.EmitTrigger(0, 3);
  ASSERT_TRUE(WaitFor([&] { return !h.inbox.faults().empty(); }));
  const auto faults = h.inbox.faults();
  EXPECT_EQ(faults[0].code, CIB_FAULT_EVENTS_LOST);
  EXPECT_EQ(faults[0].detail, 2);
  EXPECT_TRUE(WaitFor([&] { return h.link->stats().events_lost == 2; }));
  // Given up: no more requests for them.
  const int requests = h.fw.resend_requests();
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(h.fw.resend_requests(), requests);
  h.fw.EmitTrigger(0, 4);
  ASSERT_TRUE(WaitFor([&] { return h.inbox.trigger_stops().size() == 3; }));
  EXPECT_EQ(h.inbox.trigger_stops(), (std::vector<int>{0, 3, 4}));
}

TEST(Link, FirmwareResetDropsCommandsInFlightAndIgnoresStaleAcks) {
  Harness h;
  ASSERT_EQ(h.link->WaitIdentified(5s).status, CIB_OK);
  for (int i = 0; i < 3; ++i) ASSERT_EQ(h.link->Send(Move(i)).get().status, CIB_OK);
  const int64_t old_boot = h.fw.boot_id();
  h.fw.SetMute(true);
  std::vector<std::future<CommandResult>> f;
  for (int i = 0; i < 3; ++i) f.push_back(h.link->Send(Move(100 + i)));
  ASSERT_TRUE(WaitFor([&] { return h.link->stats().commands_sent == 6; }));
  h.fw.Reset(0x0B0072);
  h.fw.SetMute(false);
  for (auto& x : f) {
    const CommandResult r = x.get();
    EXPECT_TRUE(r.dropped_by_reset) << r.message;
    EXPECT_EQ(r.status, CIB_LINK_CLOSED);
  }
  ASSERT_TRUE(WaitFor([&] {
    std::lock_guard<std::mutex> l(h.inbox.mu);
    return h.inbox.resets.size() == 1;
  }));
  {
    std::lock_guard<std::mutex> l(h.inbox.mu);
    EXPECT_EQ(h.inbox.resets[0].old_boot_id, old_boot);
    EXPECT_EQ(h.inbox.resets[0].new_boot_id, 0x0B0072);
    EXPECT_EQ(h.inbox.resets[0].dropped.size(), 3u);
    EXPECT_NE(h.inbox.resets[0].dropped[0].find("move"), std::string::npos);
  }
  EXPECT_EQ(h.link->WaitIdentified(5s).status, CIB_OK) << "identified again after the reset";
  EXPECT_TRUE(WaitFor([&] { return h.link->boot_id() == 0x0B0072; }));
  // An ack of the old boot for the command now in flight must not complete it.
  h.fw.SetMute(true);
  auto pending = h.link->Send(Move(200));
  ASSERT_TRUE(WaitFor([&] { return h.fw.last_seq_seen() >= 0 && h.link->stats().commands_sent == 7; }));
  h.fw.InjectAck(static_cast<uint16_t>(h.fw.last_seq_seen()), cib::move::getHash(), old_boot);
  ASSERT_TRUE(WaitFor([&] { return h.link->stats().stale_acks == 1; }));
  EXPECT_EQ(pending.wait_for(0ms), std::future_status::timeout);
  h.fw.SetMute(false);
  const CommandResult r = pending.get();
  EXPECT_EQ(r.status, CIB_OK) << r.message;
  EXPECT_EQ(r.boot_id, 0x0B0072);
  EXPECT_EQ(h.link->stats().resets, 1u);
  EXPECT_EQ(h.link->stats().dropped_by_reset, 3u);
}

TEST(Link, EventsOfTheNewBootStartAtZero) {
  Harness h;
  ASSERT_EQ(h.link->WaitIdentified(5s).status, CIB_OK);
  for (int i = 0; i < 5; ++i) h.fw.EmitTrigger(0, static_cast<int16_t>(i));
  ASSERT_TRUE(WaitFor([&] { return h.inbox.trigger_stops().size() == 5; }));
  h.fw.Reset(77);
  ASSERT_TRUE(WaitFor([&] { return h.link->boot_id() == 77; }));
  h.fw.SwallowEvents(1);  // event 0 of the new boot is lost; 1 reveals it
  h.fw.EmitTrigger(1, 0);
  h.fw.EmitTrigger(1, 1);
  ASSERT_TRUE(WaitFor([&] { return h.inbox.trigger_stops().size() == 7; }));
  std::vector<int> s = h.inbox.trigger_stops();
  std::sort(s.begin() + 5, s.end());
  EXPECT_EQ(s, (std::vector<int>{0, 1, 2, 3, 4, 0, 1}));
}

TEST(Link, EventsOfANewBootSeenBeforeItsBootIdAreNotDeliveredTwice) {
  // The reset is only seen with the new boot's first status, after four of its events: two of them
  // look like old ones (numbers 0, 1 were seen), two like new ones (2, 3) and are delivered at once.
  // After the reset is seen, 0..3 are asked for again under the new numbering: 0 and 1 are delivered
  // now, 2 and 3 are recognised by their bytes and not delivered a second time.
  Harness h;
  ASSERT_EQ(h.link->WaitIdentified(5s).status, CIB_OK);
  h.fw.EmitTrigger(0, 0);
  h.fw.EmitTrigger(0, 1);
  ASSERT_TRUE(WaitFor([&] { return h.inbox.trigger_stops().size() == 2; }));
  h.fw.PauseStatus(true);
  std::this_thread::sleep_for(100ms);  // a status of the old boot in flight has arrived
  h.fw.Reset(0x0B0099, /*announce=*/false);
  for (int i = 0; i < 4; ++i) h.fw.EmitTrigger(1, static_cast<int16_t>(i));
  ASSERT_TRUE(WaitFor([&] { return h.inbox.trigger_stops().size() == 4; }));
  h.fw.PauseStatus(false);
  ASSERT_TRUE(WaitFor([&] { return h.link->boot_id() == 0x0B0099 && h.inbox.trigger_stops().size() >= 6; }));
  std::this_thread::sleep_for(300ms);
  std::vector<int> stops = h.inbox.trigger_stops();
  std::sort(stops.begin() + 2, stops.end());
  EXPECT_EQ(stops, (std::vector<int>{0, 1, 0, 1, 2, 3})) << "each event of each boot exactly once";
  EXPECT_EQ(h.link->stats().reset_duplicates, 2u);
}

TEST(Link, UnplugFailsCommandsAndReplugReconnects) {
  LinkOptions lo;
  lo.reopen_period_ms = 50;
  Harness h({}, lo);
  ASSERT_EQ(h.link->WaitIdentified(5s).status, CIB_OK);
  ASSERT_EQ(h.link->Send(Move(1)).get().status, CIB_OK);
  h.fw.Unplug();
  ASSERT_TRUE(WaitFor([&] { return h.link->state() == LinkState::kClosed; }));
  const CommandResult r = h.link->Send(Move(2)).get();
  EXPECT_EQ(r.status, CIB_LINK_CLOSED) << r.message;
  h.fw.Replug();
  ASSERT_TRUE(WaitFor([&] { return h.link->state() == LinkState::kReady; }));
  EXPECT_EQ(h.link->Send(Move(3)).get().status, CIB_OK);
  EXPECT_EQ(h.link->stats().reopens, 1u);
  EXPECT_EQ(h.link->stats().resets, 0u) << "same boot id: a reconnect, not a reset";
}

TEST(Link, DamagedLineStillExecutesEachCommandOnceAndDeliversEachEventOnce) {
  FakeFirmware::Options fo;
  fo.error_rate_to_host = 2e-3;
  fo.error_rate_to_fw = 2e-3;
  fo.seed = 42;
  LinkOptions lo;
  lo.max_tries = 30;
  lo.initial_rto_us = 50000;
  Harness h(fo, lo);
  ASSERT_EQ(h.link->WaitIdentified(10s).status, CIB_OK);
  constexpr int kCommands = 150, kEvents = 60;
  std::atomic<int> ok{0};
  for (int i = 0; i < kCommands; ++i) {
    h.link->Send(Move(i), [&](const CommandResult& r) {
      if (r.ok()) ok++;
    });
    // Events paced as a station sends them (a few per stop): the firmware's ring keeps the last 16.
    if (i % 3 == 0 && i / 3 < kEvents) {
      h.fw.EmitTrigger(2, static_cast<int16_t>(i / 3));
      std::this_thread::sleep_for(10ms);
    }
  }
  for (int i = kCommands / 3; i < kEvents; ++i) {
    h.fw.EmitTrigger(2, static_cast<int16_t>(i));
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(WaitFor([&] { return ok == kCommands; }, 60s)) << ok << " of " << kCommands;
  ASSERT_TRUE(WaitFor([&] { return h.inbox.trigger_stops().size() >= static_cast<size_t>(kEvents); }, 30s));
  std::this_thread::sleep_for(200ms);
  std::vector<int> moves;
  for (const auto& e : h.fw.executed()) {
    cib::move m;
    if (m.decode(e.payload.data(), 0, static_cast<int>(e.payload.size())) >= 0) moves.push_back(m.target);
  }
  std::vector<int> want(kCommands);
  for (int i = 0; i < kCommands; ++i) want[static_cast<size_t>(i)] = i;
  EXPECT_EQ(moves, want) << "each command executed exactly once, in order";
  std::vector<int> stops = h.inbox.trigger_stops();
  std::sort(stops.begin(), stops.end());
  std::vector<int> want_stops(kEvents);
  for (int i = 0; i < kEvents; ++i) want_stops[static_cast<size_t>(i)] = i;
  EXPECT_EQ(stops, want_stops) << "each event exactly once";
  EXPECT_TRUE(h.inbox.faults().empty()) << "no event was lost for good";
  const LinkStats s = h.link->stats();
  EXPECT_GT(s.crc_errors + s.cobs_errors + s.too_short + s.too_long, 0u) << "the line did damage frames";
  EXPECT_GT(s.retransmits, 0u);
}

TEST(Link, EmergencyStopGoesOutPastAFullWindow) {
  Harness h;
  ASSERT_EQ(h.link->WaitIdentified(5s).status, CIB_OK);
  ASSERT_EQ(h.link->Send(Move(0)).get().status, CIB_OK);  // synced: the window is 4 now
  h.fw.SetHoldAcks(true);
  std::vector<std::future<CommandResult>> f;
  for (int i = 1; i <= 6; ++i) f.push_back(h.link->Send(Move(i)));
  ASSERT_TRUE(WaitFor([&] { return h.fw.executed_count(cib::move::getHash()) == 5; }));
  cib::emergency_stop e{};
  e.source = 1;
  auto fe = h.link->Send(e);
  // Executed while the window is still full of unacknowledged moves.
  EXPECT_TRUE(WaitFor([&] { return h.fw.executed_count(cib::emergency_stop::getHash()) >= 1; }, 2s));
  h.fw.SetHoldAcks(false);
  EXPECT_EQ(fe.get().status, CIB_OK);
  for (auto& x : f) EXPECT_EQ(x.get().status, CIB_OK);
  // The stop overtook the two moves still queued.
  const auto ex = h.fw.executed();
  size_t estop_at = 0, last_move_at = 0;
  for (size_t i = 0; i < ex.size(); ++i) {
    if (ex[i].fingerprint == cib::emergency_stop::getHash() && !estop_at) estop_at = i;
    if (ex[i].fingerprint == cib::move::getHash()) last_move_at = i;
  }
  EXPECT_LT(estop_at, last_move_at);
}

TEST(Link, HeartbeatsAndPingsGoOutOnlyWhenEnabled) {
  LinkOptions lo;
  lo.heartbeat_period_ms = 20;
  lo.ping_period_ms = 0;
  Harness h({}, lo);
  ASSERT_EQ(h.link->WaitIdentified(5s).status, CIB_OK);
  EXPECT_TRUE(WaitFor([&] { return h.fw.heartbeats() >= 5; }));
  EXPECT_EQ(h.fw.pings(), 0);
  EXPECT_EQ(h.fw.executed().size(), 0u) << "heartbeats are not commands";
}

TEST(Link, ClockSyncFollowsTheMcuClock) {
  FakeFirmware::Options fo;
  fo.mcu_start_us = 123456789;
  fo.mcu_drift = 1000e-6;  // a crystal 0.1 % fast: large enough to see in a second
  LinkOptions lo;
  lo.ping_period_ms = 10;
  Harness h(fo, lo);
  ASSERT_EQ(h.link->WaitIdentified(5s).status, CIB_OK);
  ASSERT_TRUE(WaitFor([&] { return h.link->stats().pongs >= 100; }));
  const ClockFit f = h.link->clock();
  ASSERT_TRUE(f.valid);
  // host = mcu + offset + drift (mcu - ref): with the MCU fast by d, drift = 1/(1+d) - 1 ~ -1000 ppm.
  EXPECT_NEAR(f.drift_ppm(), -1000, 250);
  EXPECT_LT(f.residual_us, 2000);
  // A trigger time maps to the host time it happened at.
  cib::trigger_event ev;
  h.fw.EmitTrigger(0, 0);
  ASSERT_TRUE(WaitFor([&] { return h.inbox.trigger_stops().size() == 1; }));
  int64_t recv_us = 0;
  {
    std::lock_guard<std::mutex> l(h.inbox.mu);
    for (const Incoming& in : h.inbox.messages)
      if (in.Decode(&ev)) recv_us = in.host_recv_us;
  }
  int64_t host_us = 0;
  ASSERT_TRUE(h.link->HostFromMcu(ev.mcu_time_us, &host_us));
  EXPECT_LE(host_us, recv_us + 1000) << "sent before it arrived";
  EXPECT_GT(host_us, recv_us - 20000) << "and not long before";
  // As Unix time: within a second of now (the trigger was a moment ago).
  const int64_t epoch_now = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  EXPECT_NEAR(static_cast<double>(EpochUsFromHostUs(host_us)), static_cast<double>(epoch_now), 1e6);
}

}  // namespace
