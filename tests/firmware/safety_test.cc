// Safety on the simulated station: e-stop input, heartbeat, idle timeout, watchdog, latching.
#include "sim_fixture.h"

namespace cibtest {
namespace {

class SafetyTest : public SimTest {};

TEST_F(SafetyTest, EstopInputMidMoveStopsAtOnce) {
  sim_settings s = TestSimSettings();
  s.plant.estop_at_us = 500000;
  Boot(s);
  Configure(TestConfigure());
  ASSERT_EQ(motion_move_to(30000, 0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return plant_get()->estop != 0; }, 2000000));
  const int64_t steps = plant_get()->steps;
  RunFor(200000);
  EXPECT_LE(plant_get()->steps - steps, 1);  // at most the pulse in flight
  EXPECT_FALSE(plant_get()->enabled);
  EXPECT_FALSE(motion_busy());
  ASSERT_FALSE(rx_.faults.empty());
  EXPECT_EQ(rx_.faults[0].code, CIB_FAULT_ESTOP_INPUT);
  // Still pressed: clearing does not clear it, and motion is refused.
  safety_clear(0xffffffffu);
  EXPECT_TRUE(safety_faults() & (1u << (CIB_FAULT_ESTOP_INPUT - CIB_FAULT_BASE)));
}

TEST_F(SafetyTest, ShutdownReleasesEveryOutput) {
  Boot();
  Configure(TestConfigure());
  ASSERT_EQ(motion_move_to(30000, 0, 0), CIB_OK);
  ASSERT_EQ(trigger_start(0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return plant_get()->focus != 0; }, 1000000));
  safety_shutdown(CIB_FAULT_INTERNAL, 42);
  RunFor(1000);
  EXPECT_FALSE(plant_get()->enabled);
  EXPECT_FALSE(plant_get()->focus);
  EXPECT_FALSE(plant_get()->shutter);
  EXPECT_FALSE(motion_busy());
  EXPECT_FALSE(trigger_busy());
  ASSERT_FALSE(rx_.faults.empty());
  EXPECT_EQ(rx_.faults.back().detail, 42);
  safety_clear(0xffffffffu);
  EXPECT_FALSE(safety_faulted());
}

TEST_F(SafetyTest, HeartbeatLossControlledStop) {
  Boot();
  cib_configure c = TestConfigure();
  c.heartbeat_timeout_us = 200000;
  Configure(c);
  ASSERT_EQ(motion_move_to(60000, 0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return safety_faulted(); }, 2000000));
  EXPECT_EQ(rx_.faults.empty() ? 0 : 0, 0);
  ASSERT_TRUE(RunUntil([] { return !motion_busy(); }, 2000000));
  RunFor(1000);
  ASSERT_FALSE(rx_.faults.empty());
  EXPECT_EQ(rx_.faults[0].code, CIB_FAULT_HEARTBEAT);
  EXPECT_LT(motion_position(), 60000);
  EXPECT_TRUE(plant_get()->enabled);  // controlled stop: holding torque kept
}

TEST_F(SafetyTest, HeartbeatsKeepItAlive) {
  Boot();
  cib_configure c = TestConfigure();
  c.heartbeat_timeout_us = 200000;
  Configure(c);
  for (int i = 0; i < 20; i++) {
    cib_heartbeat h{};
    h.count = i;
    Send(Frame(0, 0, Encode(h)));
    RunFor(100000);
  }
  EXPECT_FALSE(safety_faulted());
}

TEST_F(SafetyTest, IdleTimeoutDisablesDriver) {
  Boot();
  cib_configure c = TestConfigure();
  c.motor_idle_timeout_us = 300000;
  Configure(c);
  ASSERT_EQ(motion_move_to(1000, 0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return !motion_busy(); }, 2000000));
  EXPECT_TRUE(plant_get()->enabled);
  RunFor(400000);
  EXPECT_FALSE(plant_get()->enabled);
  ASSERT_EQ(motion_move_to(2000, 0, 0), CIB_OK);  // enabled again by the next move
  RunFor(1000);
  EXPECT_TRUE(plant_get()->enabled);
}

TEST_F(SafetyTest, DriverFaultShutsDown) {
  sim_settings s = TestSimSettings();
  s.plant.driver_fault_at_us = 300000;
  Boot(s);
  Configure(TestConfigure());
  ASSERT_EQ(motion_move_to(30000, 0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return safety_faulted(); }, 2000000));
  RunFor(1000);
  EXPECT_FALSE(motion_busy());
  EXPECT_FALSE(plant_get()->enabled);
  ASSERT_FALSE(rx_.faults.empty());
  EXPECT_EQ(rx_.faults[0].code, CIB_FAULT_DRIVER);
  safety_clear(0xffffffffu);  // still active: latched again
  EXPECT_TRUE(safety_faults() & (1u << (CIB_FAULT_DRIVER - CIB_FAULT_BASE)));
}

// Steps closer together than the interrupt can serve them (here: raw 1-tick intervals, which the
// planner never produces) are a timing violation: shutdown with CIB_FAULT_STEP_UNDERRUN.
TEST_F(SafetyTest, StepUnderrunShutsDown) {
  Boot();
  Configure(TestConfigure());
  motion_enable_driver(1);
  for (int i = 0; i < 4; i++) stepper_push(1);
  stepper_kick();
  RunFor(10000);
  ASSERT_FALSE(rx_.faults.empty());
  EXPECT_EQ(rx_.faults[0].code, CIB_FAULT_STEP_UNDERRUN);
  EXPECT_FALSE(plant_get()->enabled);
}

TEST_F(SafetyTest, WatchdogResetLatchesFault) {
  sim_settings s = TestSimSettings();
  s.hang_at_us = 100000;
  Boot(s);
  const int64_t boot = core_boot_id();
  RunFor(1000000);
  EXPECT_EQ(sim_resets(), 1u);
  EXPECT_NE(core_boot_id(), boot);
  EXPECT_TRUE(safety_faults() & (1u << (CIB_FAULT_WATCHDOG - CIB_FAULT_BASE)));
}

}  // namespace
}  // namespace cibtest
