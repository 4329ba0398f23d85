// Scenario tests, the same on both targets, driven through the link like the station host does:
//  - sim:  cibfw-sim behind a pty, virtual time 20x faster than the wall clock (--speed 20);
//  - qemu: the mps2-an385 image under qemu-system-arm (-icount shift=0,sleep=off: deterministic
//          time that skips idle periods), serial on a unix socket, settings by semihosting.
// The settings (--switch-stuck=1 ...) have the same names on both: the image embeds the emulator's
// plant and settings table.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "link_client.h"

extern "C" {
#include "cib_link_types.h" /* CIB_N_LINK_TYPES */
}

namespace cibtest {
namespace {

// The plant of TestConfigure(): 32000 microsteps per bar revolution, switch edge at 0.
const std::vector<std::string> kPlant = {"--microsteps-per-rev=3200", "--gear-ratio=10", "--start-position=12000",
                                         "--switch-width=8000"};

#ifndef CIBFW_MPS2_ELF
#define CIBFW_MPS2_ELF ""
#endif

enum class Target { kSim, kQemu };
struct HomingFaultCase { const char* flag; int code; };

std::string TargetName(const ::testing::TestParamInfo<Target>& i) { return i.param == Target::kSim ? "sim" : "qemu"; }

class Scenario : public ::testing::TestWithParam<Target> {
 protected:
  bool qemu() const { return GetParam() == Target::kQemu; }
  void Launch(const std::vector<std::string>& extra, double speed) {
    std::vector<std::string> settings = kPlant;
    settings.insert(settings.end(), extra.begin(), extra.end());
    if (!qemu()) {
      std::vector<std::string> argv = {SimBinary(), "--speed=" + std::to_string(speed)};
      argv.insert(argv.end(), settings.begin(), settings.end());
      ASSERT_TRUE(sim_.Start(argv));
      std::string path;
      ASSERT_TRUE(sim_.WaitLine("pty: ", &path, 5000));
      ASSERT_TRUE(link_.OpenTty(path));
      return;
    }
    const std::string elf = CIBFW_MPS2_ELF;
    if (elf.empty() || !std::ifstream(elf).good()) GTEST_SKIP() << "mps2-an385 image not built: " << elf;
    sock_ = "/tmp/cibfw-qemu-" + std::to_string(getpid()) + "-" + std::to_string(counter_++) + ".sock";
    unlink(sock_.c_str());
    std::string semi = "enable=on,target=native,arg=cibfw";
    for (const auto& a : settings) semi += ",arg=" + a;
    ASSERT_TRUE(sim_.Start({"/usr/bin/qemu-system-arm", "-M", "mps2-an385", "-display", "none", "-monitor", "none",
                            "-serial", "unix:" + sock_ + ",server=on,wait=on", "-semihosting-config", semi,
                            "-icount", "shift=0,sleep=off", "-kernel", elf}));
    ASSERT_TRUE(link_.OpenUnix(sock_, 10000)) << "cannot connect to QEMU's serial socket";
  }
  void TearDown() override {
    sim_.Kill();
    if (!sock_.empty()) unlink(sock_.c_str());
  }
  void Start(std::vector<std::string> extra, double speed = 20) {
    Launch(extra, speed);
    if (IsSkipped() || HasFatalFailure()) return;
    cib_identify_request q{};
    q.protocol_version = 1;
    // Plain frames are not retransmitted by the link: ask again until a reply gets through.
    for (int i = 0; i < 25 && link_.rx.identities.empty(); i++) {
      link_.SendPlain(Encode(q));
      link_.WaitFor([&] { return !link_.rx.identities.empty(); }, 200);
    }
    ASSERT_FALSE(link_.rx.identities.empty());
    ASSERT_EQ(link_.Call(Encode(TestConfigure())), CIB_OK);
  }
  void Configure(const cib_configure& c) { ASSERT_EQ(link_.Call(Encode(c)), CIB_OK); }
  void Home() {
    ASSERT_EQ(link_.Call(Encode(cib_home{})), CIB_OK);
    ASSERT_TRUE(link_.WaitFor([&] { return !link_.rx.homings.empty(); }, 10000));
    ASSERT_EQ(link_.rx.homings.back().status, CIB_OK);
  }
  cib_run_block Block(int16_t n) {
    cib_run_block b{};
    b.block = 0;
    b.n_stops = n;
    b.direction = 1;
    b.settle_us = -1;
    b.trigger = 1;
    return b;
  }
  bool Finished() {
    for (const auto& e : link_.rx.blocks)
      if (e.kind == CIB_BLOCK_EVENT_FINISHED || e.kind == CIB_BLOCK_EVENT_ABORTED) return true;
    return false;
  }
  bool HasFault(int code) {
    for (const auto& f : link_.rx.faults)
      if (f.code == code) return true;
    return false;
  }
  const cib_fault_event* Fault(int code) {
    for (const auto& f : link_.rx.faults)
      if (f.code == code) return &f;
    return nullptr;
  }
  void HomingFault(const HomingFaultCase& c);
  Child sim_;
  LinkClient link_;
  std::string sock_;
  static int counter_;
};
int Scenario::counter_ = 0;

#define START(...)                         \
  do {                                     \
    Start(__VA_ARGS__);                    \
    if (IsSkipped() || HasFatalFailure()) return; \
  } while (0)

TEST_P(Scenario, IdentifyAndHome) {
  START({});
  const cib_identify_reply& id = link_.rx.identities[0];
  EXPECT_EQ(id.protocol_version, 1);
  EXPECT_EQ(id.port, qemu() ? CIB_IDENTIFY_REPLY_PORT_MPS2_AN385 : CIB_IDENTIFY_REPLY_PORT_HOST);
  EXPECT_EQ(id.n_types, CIB_N_LINK_TYPES);
  Home();
  EXPECT_EQ(link_.rx.homings.back().position, 0);
  ASSERT_TRUE(link_.WaitFor([&] { return !link_.rx.statuses.empty() && link_.rx.statuses.back().homed; }, 3000));
}

const HomingFaultCase kHomingFaults[] = {{"--switch-stuck=1", CIB_FAULT_HOME_NOT_FOUND},
                                         {"--switch-stuck=2", CIB_FAULT_HOME_NO_RELEASE},
                                         {"--switch-stuck=3", CIB_FAULT_HOME_CHATTER}};

TEST_P(Scenario, HomingFaultNotFound) { HomingFault(kHomingFaults[0]); }
TEST_P(Scenario, HomingFaultNoRelease) { HomingFault(kHomingFaults[1]); }
TEST_P(Scenario, HomingFaultChatter) { HomingFault(kHomingFaults[2]); }

void Scenario::HomingFault(const HomingFaultCase& hf) {
  START({hf.flag});
  ASSERT_EQ(link_.Call(Encode(cib_home{})), CIB_OK);
  ASSERT_TRUE(link_.WaitFor([&] { return !link_.rx.homings.empty(); }, 15000));
  EXPECT_EQ(link_.rx.homings.back().status, hf.code);
  ASSERT_TRUE(link_.WaitFor([&] { return HasFault(hf.code); }, 3000));
  // The controlled stop ends before the fault can be cleared.
  ASSERT_TRUE(link_.WaitFor([&] { return link_.rx.statuses.back().state == CIB_STATUS_STATE_FAULT; }, 5000));
  // Latched: motion refused until cleared.
  cib_move m{};
  m.target = 100;
  EXPECT_EQ(link_.Call(Encode(m)), CIB_ERR_FAULT_LATCHED);
  cib_clear_fault c{};
  c.mask = -1;
  EXPECT_EQ(link_.Call(Encode(c)), CIB_OK);
  EXPECT_EQ(link_.Call(Encode(m)), CIB_OK);
}


TEST_P(Scenario, ThirtyStopBlock) {
  START({});
  Home();
  ASSERT_EQ(link_.Call(Encode(Block(30))), CIB_OK);
  ASSERT_TRUE(link_.WaitFor([&] { return Finished(); }, 30000));
  ASSERT_EQ(link_.rx.triggers.size(), 30u);
  for (int k = 0; k < 30; k++) {
    EXPECT_EQ(link_.rx.triggers[k].stop, k);
    EXPECT_EQ(link_.rx.triggers[k].result, CIB_OK);
    EXPECT_EQ(link_.rx.triggers[k].position, static_cast<int32_t>(std::lround(k * 32000.0 / 30)));
    EXPECT_GT(link_.rx.triggers[k].t_exposure_start_us, link_.rx.triggers[k].t_trigger_us);
  }
  EXPECT_EQ(link_.rx.blocks.back().kind, CIB_BLOCK_EVENT_FINISHED);
}

TEST_P(Scenario, MissedExposureRetried) {
  START({"--miss-first=1"});
  Home();
  ASSERT_EQ(link_.Call(Encode(Block(2))), CIB_OK);
  ASSERT_TRUE(link_.WaitFor([&] { return Finished(); }, 20000));
  ASSERT_EQ(link_.rx.triggers.size(), 3u);
  EXPECT_EQ(link_.rx.triggers[0].result, CIB_FAULT_EXPOSURE_MISSED);
  EXPECT_EQ(link_.rx.triggers[1].result, CIB_OK);
  EXPECT_EQ(link_.rx.triggers[1].attempt, 1);
  EXPECT_EQ(link_.rx.triggers[1].stop, 0);
  EXPECT_EQ(link_.rx.triggers[2].stop, 1);
}

// Host-paced move-and-shoot: the host re-shoots one stop of a block.
TEST_P(Scenario, ShootReshootsOneStop) {
  START({});
  Home();
  cib_shoot m{};
  m.block = 3;
  m.stop = 7;
  m.move = 1;
  m.position = 5000;
  ASSERT_EQ(link_.Call(Encode(m)), CIB_OK);
  ASSERT_TRUE(link_.WaitFor([&] { return !link_.rx.triggers.empty(); }, 10000));
  const cib_trigger_event& t = link_.rx.triggers[0];
  EXPECT_EQ(t.block, 3);
  EXPECT_EQ(t.stop, 7);
  EXPECT_EQ(t.position, 5000);
  EXPECT_EQ(t.result, CIB_OK);
}

TEST_P(Scenario, EmergencyStopCommandMidMove) {
  START({});
  cib_move m{};
  m.target = 30000;
  ASSERT_EQ(link_.Call(Encode(m)), CIB_OK);
  ASSERT_TRUE(link_.WaitFor([&] { return !link_.rx.statuses.empty() && link_.rx.statuses.back().velocity > 10000; }, 5000));
  ASSERT_EQ(link_.Call(Encode(cib_emergency_stop{})), CIB_OK);
  ASSERT_TRUE(link_.WaitFor([&] { return HasFault(CIB_FAULT_ESTOP_COMMAND); }, 3000));
  ASSERT_TRUE(link_.WaitFor([&] {
    const auto& s = link_.rx.statuses.back();
    return s.state == CIB_STATUS_STATE_FAULT && !s.motor_enabled && s.velocity == 0;
  }, 3000));
  EXPECT_LT(link_.rx.statuses.back().position, 30000);
}

TEST_P(Scenario, EmergencyStopInput) {
  START({"--estop-at-us=3000000"});
  cib_move m{};
  m.target = 200000;
  ASSERT_EQ(link_.Call(Encode(m)), CIB_OK);
  ASSERT_TRUE(link_.WaitFor([&] { return HasFault(CIB_FAULT_ESTOP_INPUT); }, 10000));
  ASSERT_TRUE(link_.WaitFor([&] {
    const auto& s = link_.rx.statuses.back();
    return (s.inputs & CIB_STATUS_INPUT_ESTOP) && !s.motor_enabled;
  }, 3000));
}

TEST_P(Scenario, LostStepsDetected) {
  START({"--lose-steps-at=60000", "--lose-steps=100"});  // after homing (~40000 pulses)
  Home();
  cib_move m{};
  m.target = 2 * 32000 + 4000;
  ASSERT_EQ(link_.Call(Encode(m)), CIB_OK);
  ASSERT_TRUE(link_.WaitFor([&] { return HasFault(CIB_FAULT_LOST_STEPS); }, 20000));
  EXPECT_NEAR(Fault(CIB_FAULT_LOST_STEPS)->detail, 100, 3);
}

TEST_P(Scenario, HeartbeatLoss) {
  START({}, 5);
  cib_configure c = TestConfigure();
  c.heartbeat_timeout_us = 8000000;  // 1.6 s of wall time at --speed 5: room for a loaded CI machine
  link_.SetHeartbeat(20);             // every 100 ms of virtual time
  Configure(c);
  Home();
  ASSERT_EQ(link_.Call(Encode(Block(30))), CIB_OK);
  link_.Pump(300);
  // Under QEMU idle time is skipped (sleep=off), so host heartbeats cannot keep pace with it: the
  // keep-alive half is checked on the paced emulator only.
  if (!qemu()) {
    EXPECT_FALSE(HasFault(CIB_FAULT_HEARTBEAT));
  }
  link_.SetHeartbeat(0);  // the host dies
  ASSERT_TRUE(link_.WaitFor([&] { return HasFault(CIB_FAULT_HEARTBEAT); }, 12000));
  ASSERT_TRUE(link_.WaitFor([&] { return Finished(); }, 5000));
  EXPECT_EQ(link_.rx.blocks.back().kind, CIB_BLOCK_EVENT_ABORTED);
  EXPECT_EQ(link_.rx.blocks.back().status, CIB_FAULT_HEARTBEAT);
  EXPECT_LT(link_.rx.triggers.size(), 30u);
}

TEST_P(Scenario, LinkCorruptionBlockStillComplete) {
  // Per byte: 0.1 % flipped and 0.05 % lost towards the firmware (a 300-byte run_block frame
  // then arrives intact about two times in three), 0.2 % / 0.1 % back.
  START({"--rx-corrupt=0.001", "--tx-corrupt=0.002", "--rx-drop=0.0005", "--tx-drop=0.001", "--seed=7"});
  Home();
  ASSERT_EQ(link_.Call(Encode(Block(10)), 40000), CIB_OK);
  ASSERT_TRUE(link_.WaitFor([&] { return Finished() && link_.rx.triggers.size() >= 10; }, 30000));
  // Exactly once and complete, whatever the line did (resent events arrive late: compare as a set).
  ASSERT_EQ(link_.rx.triggers.size(), 10u);
  std::vector<int> stops;
  for (const auto& t : link_.rx.triggers) stops.push_back(t.stop);
  std::sort(stops.begin(), stops.end());
  for (int k = 0; k < 10; k++) EXPECT_EQ(stops[k], k);
  // The damage was counted on both sides. A short block under QEMU sends few bytes towards the
  // firmware, so keep the line busy with pings (about 20 bytes each at 0.15 % damage per byte) until
  // the firmware reports a link error: 400 pings leave a chance of about 1e-5 that none was hit.
  cib_ping ping{};
  for (int i = 0; i < 400 && link_.rx.statuses.back().link_errors == 0; i++) {
    link_.SendPlain(Encode(ping));
    link_.Pump(i % 20 == 19 ? 300 : 5);  // statuses come periodically: give one time to arrive
  }
  link_.Pump(500);
  EXPECT_GT(link_.rx.statuses.back().link_errors, 0);
  const cib_frame_stats& host = link_.frame_stats();
  EXPECT_GT(host.crc_errors + host.cobs_errors + host.too_long + host.too_short, 0u);
}

TEST_P(Scenario, ResetMidBlockChangesBootId) {
  START({"--reset-at-us=8000000"});
  Home();
  ASSERT_EQ(link_.Call(Encode(Block(30))), CIB_OK);
  ASSERT_TRUE(link_.WaitFor([&] { return link_.boot_ids.size() >= 2; }, 20000));
  EXPECT_NE(link_.boot_ids[0], link_.boot_ids[1]);
  ASSERT_TRUE(link_.WaitFor([&] { return link_.rx.statuses.back().boot_id == link_.boot_ids[1]; }, 3000));
  EXPECT_EQ(link_.rx.statuses.back().homed, 0);
  EXPECT_EQ(link_.rx.statuses.back().block, -1);
  EXPECT_LT(link_.rx.triggers.size(), 30u);
  // The host can carry on: configure again (after resync) and home.
  ASSERT_EQ(link_.Call(Encode(TestConfigure())), CIB_OK);
  link_.rx.homings.clear();
  Home();
}

INSTANTIATE_TEST_SUITE_P(Target, Scenario, ::testing::Values(Target::kSim, Target::kQemu), TargetName);

}  // namespace
}  // namespace cibtest
