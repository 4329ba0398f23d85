// The host link against the real firmware core in the emulator cibfw-sim (firmware/ports/host),
// through the pty symlink it creates, as cibd would use it. Skipped, saying so, when the emulator is
// not built (CIB_WITH_FIRMWARE=OFF).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "cib/codes.h"
#include "link.h"
#include "open_port.h"

using namespace cib::link;
using namespace std::chrono_literals;

namespace {

#ifdef CIB_FW_SIM
constexpr const char* kSim = CIB_FW_SIM;
#else
constexpr const char* kSim = "";
#endif

bool WaitFor(const std::function<bool()>& pred, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return pred();
}

// cibfw-sim as a child process, with its pty behind a symlink of our own.
class Emulator {
 public:
  explicit Emulator(std::vector<std::string> args) {
    link_ = (std::filesystem::temp_directory_path() / ("cib_sim_test_" + std::to_string(getpid()) + "_" + std::to_string(n_++))).string();
    args.insert(args.begin(), {kSim, "--link", link_});
    int out[2];
    if (pipe(out) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], 1);
      close(out[0]);
      close(out[1]);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(kSim, argv.data());
      _exit(127);
    }
    close(out[1]);
    // "pty: PATH" once the pty exists.
    FILE* f = fdopen(out[0], "r");
    char line[512];
    if (f && fgets(line, sizeof line, f)) pty_ = std::string(line).substr(5);
    while (!pty_.empty() && (pty_.back() == '\n' || pty_.back() == ' ')) pty_.pop_back();
    out_ = f;
  }
  ~Emulator() {
    if (pid_ > 0) {
      // SIGTERM, and SIGKILL if it has not exited after 2 s: a hung emulator must not hang the test.
      kill(pid_, SIGTERM);
      int status;
      for (int i = 0; i < 200 && waitpid(pid_, &status, WNOHANG) == 0; ++i) std::this_thread::sleep_for(10ms);
      if (waitpid(pid_, &status, WNOHANG) == 0) {
        std::fprintf(stderr, "cibfw-sim (pid %d) ignored SIGTERM for 2 s: killed\n", static_cast<int>(pid_));
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
      }
    }
    if (out_) fclose(out_);
    std::filesystem::remove(link_);
  }
  bool running() const { return pid_ > 0 && !pty_.empty(); }
  const std::string& link_path() const { return link_; }

 private:
  static inline int n_ = 0;
  pid_t pid_ = -1;
  std::string link_, pty_;
  FILE* out_ = nullptr;
};

#define REQUIRE_SIM()                                                                                  \
  do {                                                                                                 \
    if (!*kSim || !std::filesystem::exists(kSim))                                                      \
      GTEST_SKIP() << "cibfw-sim is not built (configure with CIB_WITH_FIRMWARE=ON and build cibfw-sim)"; \
  } while (0)

struct Session {
  explicit Session(std::vector<std::string> args, LinkOptions lo = {}) : sim(std::move(args)) {
    Link::Callbacks cb;
    cb.on_message = [this](const Incoming& in) {
      std::lock_guard<std::mutex> l(mu);
      messages.push_back(in);
    };
    link = std::make_unique<Link>(
        [this] {
          PortSelector s;
          s.path = sim.link_path();  // a symlink to the emulator's /dev/pts/N: termios backend
          return OpenStationPort(s);
        },
        lo, cb);
    link->Start();
  }
  ~Session() { link->Stop(); }
  template <typename T>
  int Count() {
    std::lock_guard<std::mutex> l(mu);
    int n = 0;
    T t;
    for (const Incoming& in : messages) n += in.Decode(&t);
    return n;
  }
  Emulator sim;
  std::mutex mu;
  std::vector<Incoming> messages;
  std::unique_ptr<Link> link;
};

cib::configure TestConfigure() {
  cib::configure c{};
  c.microsteps_per_rev = 3200;
  c.gear_ratio = 10;
  c.max_speed = 20000;
  c.acceleration = 80000;
  c.step_pulse_ns = 2000;
  c.backlash_takeup = 200;
  c.approach_direction = 1;
  c.homing_direction = 1;
  c.homing_fast_speed = 16000;
  c.homing_slow_speed = 800;
  c.homing_backoff = 2400;
  c.home_debounce_us = 2000;
  c.lost_steps_threshold = 16;
  c.trigger_pulse_us = 50000;
  c.focus_lead_us = 100000;
  c.min_trigger_interval_us = 300000;
  c.settle_us = 100000;
  c.exposure_timeout_us = 300000;
  c.trigger_retries = 2;
  return c;
}

TEST(LinkSim, IdentifiesTheEmulatorAndAgreesOnEveryType) {
  REQUIRE_SIM();
  Session s({"--gear-ratio", "10"});
  ASSERT_TRUE(s.sim.running());
  const IdentifyResult r = s.link->WaitIdentified(10s);
  ASSERT_EQ(r.status, CIB_OK) << r.message;
  EXPECT_EQ(r.reply.port, cib::identify_reply::PORT_HOST);
  EXPECT_TRUE(WaitFor([&] { return s.Count<cib::status>() > 0; }, 5s)) << "status reports arrive";
  EXPECT_EQ(s.link->boot_id(), r.reply.boot_id);
}

TEST(LinkSim, CommandsAreNakedAndAckedByTheFirmware) {
  REQUIRE_SIM();
  Session s({"--gear-ratio", "10", "--start-position", "20000"});
  ASSERT_EQ(s.link->WaitIdentified(10s).status, CIB_OK);
  cib::home h{};
  const CommandResult before = s.link->Send(h).get();
  EXPECT_EQ(before.status, CIB_ERR_NOT_CONFIGURED) << before.message;
  cib::configure bad = TestConfigure();
  bad.max_speed = 0;
  const CommandResult rb = s.link->Send(bad).get();
  EXPECT_EQ(rb.status, CIB_ERR_CONFIG_SPEED) << rb.message;
  const CommandResult rc = s.link->Send(TestConfigure()).get();
  ASSERT_EQ(rc.status, CIB_OK) << rc.message;
  const CommandResult rh = s.link->Send(h).get();
  ASSERT_EQ(rh.status, CIB_OK) << rh.message;
  EXPECT_TRUE(WaitFor([&] { return s.Count<cib::homing_result>() == 1; }, 30s)) << "the homing result arrives as an event";
  const LinkStats st = s.link->stats();
  EXPECT_EQ(st.commands_acked, 4u);
  EXPECT_EQ(st.naks, 2u);
}

TEST(LinkSim, ClockSyncFitsTheEmulatorClock) {
  REQUIRE_SIM();
  LinkOptions lo;
  lo.ping_period_ms = 20;
  Session s({}, lo);
  ASSERT_EQ(s.link->WaitIdentified(10s).status, CIB_OK);
  ASSERT_TRUE(WaitFor([&] { return s.link->stats().pongs >= 40; }, 10s));
  const ClockFit f = s.link->clock();
  ASSERT_TRUE(f.valid);
  EXPECT_GT(f.min_rtt_us, 0);
  // The emulator paces its virtual clock on the wall clock: no real crystal error, only pacing.
  EXPECT_LT(std::fabs(f.drift_ppm()), 5000);
}

TEST(LinkSim, AResetOfTheEmulatedMcuIsDetectedByItsBootId) {
  REQUIRE_SIM();
  Session s({"--reset-at-us", "1500000"});
  const IdentifyResult first = s.link->WaitIdentified(10s);
  ASSERT_EQ(first.status, CIB_OK);
  ASSERT_TRUE(WaitFor([&] { return s.link->stats().resets == 1; }, 15s));
  EXPECT_TRUE(WaitFor([&] { return s.link->state() == LinkState::kReady && s.link->boot_id() != first.reply.boot_id; }, 10s));
  EXPECT_EQ(s.link->WaitIdentified(5s).status, CIB_OK) << "identified again";
}

}  // namespace

namespace {

TEST(LinkSim, DamagedLineToAndFromTheEmulatorLosesNoCommand) {
  REQUIRE_SIM();
  LinkOptions lo;
  lo.max_tries = 30;
  // Byte error rate 1e-3 each way, half flips, half drops, in the emulator's own line model.
  Session s({"--rx-corrupt", "5e-4", "--rx-drop", "5e-4", "--tx-corrupt", "5e-4", "--tx-drop", "5e-4", "--seed", "7"}, lo);
  ASSERT_EQ(s.link->WaitIdentified(20s).status, CIB_OK);
  ASSERT_EQ(s.link->Send(TestConfigure()).get().status, CIB_OK);
  int ok = 0;
  std::vector<std::future<CommandResult>> f;
  for (int i = 0; i < 200; ++i) {
    cib::clear_fault c{};
    c.mask = 0;
    f.push_back(s.link->Send(c));
  }
  for (auto& x : f) ok += x.get().status == CIB_OK;
  EXPECT_EQ(ok, 200);
  EXPECT_TRUE(WaitFor([&] { return s.Count<cib::status>() > 5; }, 5s));
  const LinkStats st = s.link->stats();
  EXPECT_EQ(st.commands_acked, 201u) << "each command acknowledged once";
  EXPECT_GT(st.crc_errors + st.cobs_errors + st.too_short + st.too_long + static_cast<uint32_t>(st.firmware_link_errors) + st.retransmits, 0u)
      << "the line did damage frames";
}

}  // namespace

namespace {

TEST(LinkSim, EveryTriggerOfABlockArrivesOnceOverADamagedLine) {
  REQUIRE_SIM();
  LinkOptions lo;
  lo.max_tries = 30;
  Session s({"--gear-ratio", "10", "--start-position", "20000", "--rx-corrupt", "1e-3", "--tx-corrupt", "4e-3",
             "--tx-drop", "4e-3", "--seed", "11"},
            lo);
  ASSERT_EQ(s.link->WaitIdentified(20s).status, CIB_OK);
  ASSERT_EQ(s.link->Send(TestConfigure()).get().status, CIB_OK);
  ASSERT_EQ(s.link->Send(cib::home{}).get().status, CIB_OK);
  // A bound on liveness only: under ThreadSanitizer on a loaded machine homing took over 30 s.
  ASSERT_TRUE(WaitFor([&] { return s.Count<cib::homing_result>() == 1; }, 120s))
      << "events delivered " << s.link->stats().events_delivered << ", gaps " << s.link->stats().gaps
      << ", resend requests " << s.link->stats().resend_requests << ", lost " << s.link->stats().events_lost
      << ", faults " << s.Count<cib::fault_event>() << ", statuses " << s.Count<cib::status>() << ", resets "
      << s.link->stats().resets << ", last status " << [&] {
           std::lock_guard<std::mutex> l(s.mu);
           cib::status st{};
           for (auto it = s.messages.rbegin(); it != s.messages.rend(); ++it)
             if (it->Decode(&st))
               return "state " + std::to_string(st.state) + " position " + std::to_string(st.position) + " velocity " +
                      std::to_string(st.velocity) + " homed " + std::to_string(st.homed) + " faults " +
                      std::to_string(st.faults) + " events_sent " + std::to_string(st.events_sent);
           return std::string("none");
         }();
  cib::run_block b{};
  b.block = 0;
  b.n_stops = 12;
  b.direction = 1;
  b.settle_us = -1;
  b.trigger = 1;
  const CommandResult r = s.link->Send(b).get();
  ASSERT_EQ(r.status, CIB_OK) << r.message;
  auto finished = [&] {
    std::lock_guard<std::mutex> l(s.mu);
    for (const Incoming& in : s.messages) {
      cib::block_event e;
      if (in.Decode(&e) && (e.kind == cib::block_event::FINISHED || e.kind == cib::block_event::ABORTED)) return true;
    }
    return false;
  };
  ASSERT_TRUE(WaitFor(finished, 60s));
  std::vector<int> count(12, 0);
  auto count_triggers = [&] {
    std::fill(count.begin(), count.end(), 0);
    std::lock_guard<std::mutex> l(s.mu);
    for (const Incoming& in : s.messages) {
      cib::trigger_event e;
      if (in.Decode(&e) && e.block == 0 && e.stop >= 0 && e.stop < 12 && e.attempt == 0) count[static_cast<size_t>(e.stop)]++;
    }
    return std::all_of(count.begin(), count.end(), [](int c) { return c >= 1; });
  };
  // A trigger recovered by resend may come after the finish (the next status reveals the gap).
  WaitFor(count_triggers, 20s);
  std::this_thread::sleep_for(300ms);  // and let any duplicate show itself
  count_triggers();
  for (int k = 0; k < 12; ++k) EXPECT_EQ(count[static_cast<size_t>(k)], 1) << "first trigger of stop " << k;
  std::printf("line damage: host CRC %u COBS %u short %u, firmware drops %d, retransmits %u, gaps %u, resend requests %u\n",
              s.link->stats().crc_errors, s.link->stats().cobs_errors, s.link->stats().too_short,
              s.link->stats().firmware_link_errors, s.link->stats().retransmits, s.link->stats().gaps,
              s.link->stats().resend_requests);
}

}  // namespace
