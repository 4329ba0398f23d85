// Motion and the step interrupt on the simulated plant: counts, timing, backlash approach, stops.
#include <cmath>

#include "sim_fixture.h"

extern "C" {
#include "planner.h"
}

namespace cibtest {
namespace {

class MotionTest : public SimTest {};

TEST_F(MotionTest, MoveOutputsExactSteps) {
  Boot();
  Configure(TestConfigure());
  const int64_t m0 = plant_get()->motor;
  ASSERT_EQ(motion_move_to(9600, 0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([&] { return !motion_busy(); }, 5000000));
  EXPECT_EQ(motion_position(), 9600);
  EXPECT_EQ(plant_get()->motor - m0, 9600);
  EXPECT_TRUE(plant_get()->enabled);
  // The STEP pulse is never shorter than configured (2 us = 144 ticks).
  EXPECT_GE(plant_get()->min_pulse_ticks, 144u);
}

// Step edges measured at the plant match the planner's trapezoid to the tick: the interrupt adds
// precomputed intervals and nothing else.
TEST_F(MotionTest, StepTimesFollowPlan) {
  Boot();
  Configure(TestConfigure());
  static uint64_t rec[20000];
  uint32_t n = 0;
  plant_record_steps(rec, 20000, &n);
  ASSERT_EQ(motion_move_to(9600, 0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([&] { return !motion_busy(); }, 5000000));
  plant_record_steps(nullptr, 0, nullptr);
  ASSERT_EQ(n, 9600u);
  plan_trap p;
  plan_trapezoid(&p, 9600, 20000, 80000);
  // The first step defines the time base.
  const uint64_t t1 = (plan_trap_time(&p, 1) + 128) >> PLAN_FRAC;
  for (uint32_t i = 1; i <= n; i++) {
    const uint64_t planned = ((plan_trap_time(&p, i) + 128) >> PLAN_FRAC) - t1;
    ASSERT_EQ(rec[i - 1] - rec[0], planned) << "step " << i;
  }
}

TEST_F(MotionTest, StopsApproachedFromOneDirection) {
  Boot();
  Configure(TestConfigure());  // approach +1, take-up 200
  ASSERT_EQ(motion_move_to(5000, 0, 1), CIB_OK);
  ASSERT_TRUE(RunUntil([&] { return !motion_busy(); }, 5000000));
  const double bar_fwd = plant_get()->bar;
  // Going back to 2000 overshoots to 1800 and approaches forward: the bar then sits on the same
  // flank as after a forward move (bar - motor the same).
  ASSERT_EQ(motion_move_to(2000, 0, 1), CIB_OK);
  int32_t min_pos = 1 << 30;
  ASSERT_TRUE(RunUntil([&] { min_pos = std::min(min_pos, motion_position()); return !motion_busy(); }, 5000000));
  EXPECT_EQ(min_pos, 1800);
  EXPECT_EQ(motion_position(), 2000);
  const double lag_fwd = bar_fwd - 5000;
  const double lag_back = plant_get()->bar - 2000;
  // The plant's periodic gear error differs between the two stops; the backlash side does not.
  EXPECT_NEAR(lag_back, lag_fwd, 2 * 3.0 + 0.5);
}

TEST_F(MotionTest, ControlledStopDeceleratesAlongRamp) {
  Boot();
  Configure(TestConfigure());
  ASSERT_EQ(motion_move_to(30000, 0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return motion_position() >= 10000; }, 5000000));  // cruising
  const int32_t at = motion_position();
  motion_stop();
  ASSERT_TRUE(RunUntil([&] { return !motion_busy(); }, 5000000));
  const int32_t ramp = 20000 * 20000 / (2 * 80000);  // v^2 / 2a = 2500
  EXPECT_GE(motion_position() - at, ramp - 10);
  EXPECT_LE(motion_position() - at, ramp + STEPPER_RING + 10);
}

TEST_F(MotionTest, StopWhileAcceleratingMirrorsRamp) {
  Boot();
  Configure(TestConfigure());
  ASSERT_EQ(motion_move_to(30000, 0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return motion_position() >= 300; }, 5000000));
  motion_stop();
  ASSERT_TRUE(RunUntil([&] { return !motion_busy(); }, 5000000));
  EXPECT_LT(motion_position(), 1000);
}

TEST_F(MotionTest, HaltStopsAtOnce) {
  Boot();
  Configure(TestConfigure());
  ASSERT_EQ(motion_move_to(30000, 0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return motion_position() >= 10000; }, 5000000));
  motion_halt();
  const int64_t steps = plant_get()->steps;
  RunFor(100000);
  EXPECT_EQ(plant_get()->steps, steps);
  EXPECT_FALSE(motion_busy());
}

#ifdef CIB_HAVE_SCURVE
TEST_F(MotionTest, ScurveMoveAndStop) {
  Boot();
  cib_configure c = TestConfigure();
  c.jerk = 800000;
  Configure(c);
  ASSERT_EQ(motion_move_to(9600, 0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([&] { return !motion_busy(); }, 5000000));
  EXPECT_EQ(motion_position(), 9600);
  ASSERT_EQ(motion_move_to(40000, 0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return motion_position() >= 20000; }, 5000000));
  motion_stop();
  ASSERT_TRUE(RunUntil([&] { return !motion_busy(); }, 5000000));
  EXPECT_LT(motion_position(), 20000 + 3000);
}
#endif

}  // namespace
}  // namespace cibtest
