// Homing and the lost-steps check on the simulated plant: success and every fault with its code.
#include <cmath>

#include "sim_fixture.h"

namespace cibtest {
namespace {

class HomingTest : public SimTest {};

TEST_F(HomingTest, FindsEdgeAndGoesToZero) {
  Boot();
  Configure(TestConfigure());
  Home();
  EXPECT_EQ(motion_position(), 0);
  ASSERT_EQ(rx_.homings.size(), 1u);
  EXPECT_EQ(rx_.homings[0].status, CIB_OK);
  EXPECT_EQ(rx_.homings[0].position, 0);
  // The bar sits at the switch edge (edge 0 of the plant) within noise, backlash flank and gear error.
  double bar = std::fmod(plant_get()->bar, 32000.0);
  if (bar > 16000) bar -= 32000;
  EXPECT_NEAR(bar, 0, 30);
}

TEST_F(HomingTest, StartingOnTheSwitchSkipsFastSeek) {
  sim_settings s = TestSimSettings();
  s.plant.start_position = 32000 + 3000;  // inside the closed region
  Boot(s);
  Configure(TestConfigure());
  Home();
  EXPECT_EQ(rx_.homings.back().status, CIB_OK);
}

void ExpectHomingFault(SimTest* t, Received& rx, int code) {
  ASSERT_FALSE(homing_homed());
  ASSERT_FALSE(rx.homings.empty());
  EXPECT_EQ(rx.homings.back().status, code);
  ASSERT_FALSE(rx.faults.empty());
  EXPECT_EQ(rx.faults.back().code, code);
  EXPECT_TRUE(safety_faults() & (1u << (code - CIB_FAULT_BASE)));
  (void)t;
}

TEST_F(HomingTest, NotFoundWithin1p25Revolutions) {
  sim_settings s = TestSimSettings();
  s.plant.switch_stuck = 1;  // stuck open
  Boot(s);
  Configure(TestConfigure());
  const int64_t m0 = plant_get()->motor;
  ASSERT_EQ(homing_start(0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return !homing_active(); }, 20000000));
  RunFor(10000);
  ExpectHomingFault(this, rx_, CIB_FAULT_HOME_NOT_FOUND);
  EXPECT_EQ(plant_get()->motor - m0, 40000);  // 1.25 x 32000
}

TEST_F(HomingTest, NoRelease) {
  sim_settings s = TestSimSettings();
  s.plant.switch_stuck = 2;  // stuck closed
  Boot(s);
  Configure(TestConfigure());
  ASSERT_EQ(homing_start(0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return !homing_active(); }, 20000000));
  RunFor(10000);
  ExpectHomingFault(this, rx_, CIB_FAULT_HOME_NO_RELEASE);
}

TEST_F(HomingTest, Chatter) {
  sim_settings s = TestSimSettings();
  s.plant.switch_stuck = 3;  // toggles while in the closed region
  Boot(s);
  Configure(TestConfigure());
  ASSERT_EQ(homing_start(0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return !homing_active(); }, 20000000));
  RunFor(10000);
  ExpectHomingFault(this, rx_, CIB_FAULT_HOME_CHATTER);
}

TEST_F(HomingTest, BouncesAreDebounced) {
  sim_settings s = TestSimSettings();
  s.plant.switch_bounces = 5;
  s.plant.switch_bounce_us = 1500;  // below the 2 ms debounce
  Boot(s);
  Configure(TestConfigure());
  Home();
  EXPECT_EQ(rx_.homings.back().status, CIB_OK);
}

// Lost steps: the motor stalls for 100 pulses after homing; the next pass over the switch in the
// homing direction finds the edge 100 microsteps late and reports exactly that.
TEST_F(HomingTest, LostStepsDetectedAtNextRevolution) {
  Boot();
  Configure(TestConfigure());
  Home();
  const int64_t pulses = plant_get()->steps;
  plant_test_lose(pulses + 1000, 100);
  ASSERT_EQ(motion_move_to(32000 + 4000, 0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return !motion_busy(); }, 10000000));
  RunFor(10000);
  ASSERT_FALSE(rx_.faults.empty());
  EXPECT_EQ(rx_.faults.back().code, CIB_FAULT_LOST_STEPS);
  EXPECT_NEAR(rx_.faults.back().detail, 100, 3);
  EXPECT_FALSE(homing_homed());
}

TEST_F(HomingTest, NoLostStepsNoFault) {
  Boot();
  Configure(TestConfigure());
  Home();
  ASSERT_EQ(motion_move_to(2 * 32000 + 4000, 0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return !motion_busy(); }, 10000000));
  RunFor(10000);
  EXPECT_TRUE(rx_.faults.empty());
  EXPECT_EQ(homing_checks(), 2u);
  EXPECT_LE(std::abs(homing_last_check_diff()), 4);
  EXPECT_TRUE(homing_homed());
}

TEST_F(HomingTest, VerifyOnlyKeepsFrame) {
  Boot();
  Configure(TestConfigure());
  Home();
  ASSERT_EQ(motion_move_to(10000, 0, 1), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return !motion_busy(); }, 10000000));
  ASSERT_EQ(homing_start(1), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return !homing_active(); }, 20000000));
  EXPECT_TRUE(homing_homed());
  EXPECT_EQ(rx_.homings.back().status, CIB_OK);
  EXPECT_NEAR(std::remainder(rx_.homings.back().switch_position, 32000.0), 0, 4);
}

}  // namespace
}  // namespace cibtest
