// Scenario tests: cibfw-sim behind a pty, driven through the link like the station host does.
// Virtual time runs 20x faster than the wall clock (--speed 20).
#include <gtest/gtest.h>

#include <cmath>

#include "link_client.h"

namespace cibtest {
namespace {

// The plant of TestConfigure(): 32000 microsteps per bar revolution, switch edge at 0.
const std::vector<std::string> kPlant = {"--microsteps-per-rev=3200", "--gear-ratio=10", "--start-position=12000",
                                         "--switch-width=8000"};

class SimScenario : public ::testing::Test {
 protected:
  void Start(std::vector<std::string> extra, double speed = 20) {
    std::vector<std::string> argv = {SimBinary(), "--speed=" + std::to_string(speed)};
    argv.insert(argv.end(), kPlant.begin(), kPlant.end());
    argv.insert(argv.end(), extra.begin(), extra.end());
    ASSERT_TRUE(sim_.Start(argv));
    std::string path;
    ASSERT_TRUE(sim_.WaitLine("pty: ", &path, 5000));
    ASSERT_TRUE(::testing::Test::HasFatalFailure() == false);
    ASSERT_TRUE(link_.OpenTty(path));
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
  Child sim_;
  LinkClient link_;
};

TEST_F(SimScenario, IdentifyAndHome) {
  Start({});
  const cib_identify_reply& id = link_.rx.identities[0];
  EXPECT_EQ(id.protocol_version, 1);
  EXPECT_EQ(id.port, CIB_IDENTIFY_REPLY_PORT_HOST);
  EXPECT_EQ(id.n_types, 21);
  Home();
  EXPECT_EQ(link_.rx.homings.back().position, 0);
  ASSERT_TRUE(link_.WaitFor([&] { return !link_.rx.statuses.empty() && link_.rx.statuses.back().homed; }, 3000));
}

struct HomingFaultCase { const char* flag; int code; };
class SimHomingFault : public SimScenario, public ::testing::WithParamInterface<HomingFaultCase> {};

TEST_P(SimHomingFault, ReportsItsCode) {
  Start({GetParam().flag});
  ASSERT_EQ(link_.Call(Encode(cib_home{})), CIB_OK);
  ASSERT_TRUE(link_.WaitFor([&] { return !link_.rx.homings.empty(); }, 15000));
  EXPECT_EQ(link_.rx.homings.back().status, GetParam().code);
  ASSERT_TRUE(link_.WaitFor([&] { return HasFault(GetParam().code); }, 3000));
  // Latched: motion refused until cleared.
  cib_move m{};
  m.target = 100;
  EXPECT_EQ(link_.Call(Encode(m)), CIB_ERR_FAULT_LATCHED);
  cib_clear_fault c{};
  c.mask = -1;
  EXPECT_EQ(link_.Call(Encode(c)), CIB_OK);
  EXPECT_EQ(link_.Call(Encode(m)), CIB_OK);
}

INSTANTIATE_TEST_SUITE_P(Faults, SimHomingFault,
                         ::testing::Values(HomingFaultCase{"--switch-stuck=1", CIB_FAULT_HOME_NOT_FOUND},
                                           HomingFaultCase{"--switch-stuck=2", CIB_FAULT_HOME_NO_RELEASE},
                                           HomingFaultCase{"--switch-stuck=3", CIB_FAULT_HOME_CHATTER}));

TEST_F(SimScenario, ThirtyStopBlock) {
  Start({});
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

TEST_F(SimScenario, MissedExposureRetried) {
  Start({"--miss-first=1"});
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

TEST_F(SimScenario, EmergencyStopCommandMidMove) {
  Start({});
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

TEST_F(SimScenario, EmergencyStopInput) {
  Start({"--estop-at-us=3000000"});
  cib_move m{};
  m.target = 200000;
  ASSERT_EQ(link_.Call(Encode(m)), CIB_OK);
  ASSERT_TRUE(link_.WaitFor([&] { return HasFault(CIB_FAULT_ESTOP_INPUT); }, 10000));
  ASSERT_TRUE(link_.WaitFor([&] {
    const auto& s = link_.rx.statuses.back();
    return (s.inputs & CIB_STATUS_INPUT_ESTOP) && !s.motor_enabled;
  }, 3000));
}

TEST_F(SimScenario, LostStepsDetected) {
  Start({"--lose-steps-at=60000", "--lose-steps=100"});  // after homing (~40000 pulses)
  Home();
  cib_move m{};
  m.target = 2 * 32000 + 4000;
  ASSERT_EQ(link_.Call(Encode(m)), CIB_OK);
  ASSERT_TRUE(link_.WaitFor([&] { return HasFault(CIB_FAULT_LOST_STEPS); }, 20000));
  EXPECT_NEAR(Fault(CIB_FAULT_LOST_STEPS)->detail, 100, 3);
}

TEST_F(SimScenario, HeartbeatLoss) {
  Start({}, 10);
  cib_configure c = TestConfigure();
  c.heartbeat_timeout_us = 2000000;
  link_.SetHeartbeat(20);  // every 200 ms of virtual time
  Configure(c);
  Home();
  ASSERT_EQ(link_.Call(Encode(Block(30))), CIB_OK);
  link_.Pump(300);
  EXPECT_FALSE(HasFault(CIB_FAULT_HEARTBEAT));
  link_.SetHeartbeat(0);  // the host dies
  ASSERT_TRUE(link_.WaitFor([&] { return HasFault(CIB_FAULT_HEARTBEAT); }, 5000));
  ASSERT_TRUE(link_.WaitFor([&] { return Finished(); }, 5000));
  EXPECT_EQ(link_.rx.blocks.back().kind, CIB_BLOCK_EVENT_ABORTED);
  EXPECT_EQ(link_.rx.blocks.back().status, CIB_FAULT_HEARTBEAT);
  EXPECT_LT(link_.rx.triggers.size(), 30u);
}

TEST_F(SimScenario, LinkCorruptionBlockStillComplete) {
  Start({"--rx-corrupt=0.003", "--tx-corrupt=0.003", "--rx-drop=0.002", "--tx-drop=0.002", "--seed=7"});
  Home();
  ASSERT_EQ(link_.Call(Encode(Block(10)), 10000), CIB_OK);
  ASSERT_TRUE(link_.WaitFor([&] { return Finished() && link_.rx.triggers.size() >= 10; }, 30000));
  // Exactly once and complete, whatever the line did.
  ASSERT_EQ(link_.rx.triggers.size(), 10u);
  for (int k = 0; k < 10; k++) EXPECT_EQ(link_.rx.triggers[k].stop, k);
  link_.Pump(500);
  EXPECT_GT(link_.rx.statuses.back().link_errors, 0);
}

TEST_F(SimScenario, ResetMidBlockChangesBootId) {
  Start({"--reset-at-us=8000000"});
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

}  // namespace
}  // namespace cibtest
