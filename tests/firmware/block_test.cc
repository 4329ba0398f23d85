// Block program on the simulated station: stop positions, a 30-stop block, pause/resume, abort.
#include <cmath>

#include "sim_fixture.h"

namespace cibtest {
namespace {

class BlockTest : public SimTest {
 protected:
  block_request Equal(int16_t n) {
    block_request r{};
    r.block = 1;
    r.n_stops = n;
    r.direction = 1;
    r.settle_us = -1;
    r.trigger = 1;
    return r;
  }
};

TEST(BlockPositions, EqualDivisionDoesNotAccumulate) {
  block_request r{};
  r.n_stops = 7;
  r.direction = 1;
  EXPECT_EQ(block_stop_position(&r, 32000, 0), 0);
  EXPECT_EQ(block_stop_position(&r, 32000, 1), 4571);  // round(32000/7)
  EXPECT_EQ(block_stop_position(&r, 32000, 6), 27429);
  r.direction = -1;
  r.first_position = 100;
  EXPECT_EQ(block_stop_position(&r, 32000, 2), 100 - 9143);
  r.n_positions = 2;
  r.positions[1] = 555;
  EXPECT_EQ(block_stop_position(&r, 32000, 1), 555);
}

TEST_F(BlockTest, ThirtyStopBlock) {
  Boot();
  Configure(TestConfigure());
  Home();
  block_request r = Equal(30);
  int32_t detail;
  ASSERT_EQ(block_start(&r, &detail), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return !block_active(nullptr); }, 120000000));
  RunFor(1000);
  ASSERT_EQ(rx_.triggers.size(), 30u);
  for (int k = 0; k < 30; k++) {
    EXPECT_EQ(rx_.triggers[k].stop, k);
    EXPECT_EQ(rx_.triggers[k].result, CIB_OK);
    EXPECT_EQ(rx_.triggers[k].position, block_stop_position(&r, 32000, static_cast<int16_t>(k)));
  }
  ASSERT_GE(rx_.blocks.size(), 32u);
  EXPECT_EQ(rx_.blocks.front().kind, CIB_BLOCK_EVENT_STARTED);
  EXPECT_EQ(rx_.blocks.back().kind, CIB_BLOCK_EVENT_FINISHED);
  EXPECT_EQ(plant_get()->exposures, 30);
}

TEST_F(BlockTest, PauseHoldsAndResumeContinues) {
  Boot();
  Configure(TestConfigure());
  Home();
  block_request r = Equal(6);
  int32_t detail;
  ASSERT_EQ(block_start(&r, &detail), CIB_OK);
  ASSERT_TRUE(RunUntil([&] { return rx_.triggers.size() >= 1; }, 20000000));
  ASSERT_EQ(block_control(CIB_PROGRAM_CONTROL_PAUSE), CIB_OK);
  int paused = 0;
  ASSERT_TRUE(RunUntil([&] { block_active(&paused); return paused != 0; }, 20000000));
  const size_t shots = rx_.triggers.size();
  RunFor(3000000);
  EXPECT_EQ(rx_.triggers.size(), shots);
  ASSERT_EQ(block_control(CIB_PROGRAM_CONTROL_RESUME), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return !block_active(nullptr); }, 60000000));
  RunFor(1000);
  EXPECT_EQ(rx_.triggers.size(), 6u);
}

TEST_F(BlockTest, AbortStopsInControlledWay) {
  Boot();
  Configure(TestConfigure());
  Home();
  block_request r = Equal(4);
  r.first_position = 6000;  // the first stop needs a move: abort during it
  int32_t detail;
  ASSERT_EQ(block_start(&r, &detail), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return motion_position() > 2000; }, 20000000));
  ASSERT_EQ(block_control(CIB_PROGRAM_CONTROL_ABORT), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return !block_active(nullptr); }, 20000000));
  RunFor(1000);
  EXPECT_EQ(rx_.blocks.back().kind, CIB_BLOCK_EVENT_ABORTED);
  EXPECT_TRUE(rx_.triggers.empty());
  EXPECT_EQ(block_control(CIB_PROGRAM_CONTROL_RESUME), CIB_ERR_NOT_RUNNING);
}

TEST_F(BlockTest, PlanRefusedWithCode) {
  Boot();
  Configure(TestConfigure());
  block_request r = Equal(0);
  int32_t detail;
  EXPECT_EQ(block_start(&r, &detail), CIB_ERR_BLOCK_PLAN);
  r = Equal(5);
  r.first_stop = 5;
  EXPECT_EQ(block_start(&r, &detail), CIB_ERR_BLOCK_PLAN);
  EXPECT_EQ(detail, 5);
}

TEST_F(BlockTest, ShootReportsHostIndex) {
  Boot();
  Configure(TestConfigure());
  Home();
  ASSERT_EQ(block_shoot(2, 17, 1, 5000, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return !block_active(nullptr); }, 20000000));
  RunFor(1000);
  ASSERT_EQ(rx_.triggers.size(), 1u);
  EXPECT_EQ(rx_.triggers[0].block, 2);
  EXPECT_EQ(rx_.triggers[0].stop, 17);
  EXPECT_EQ(rx_.triggers[0].position, 5000);
  EXPECT_TRUE(rx_.blocks.empty());
  EXPECT_EQ(block_shoot(2, 17, 1, 5000, 3), CIB_ERR_BAD_ARGUMENT);  // no such trigger
}

// Stop-and-wait (TRIGGER_HOST): each settled stop is reported and held, lines untouched, until the
// host's exposure_done for that very stop; then the program moves on.
TEST_F(BlockTest, AHostTriggeredBlockWaitsAtEachStopForTheHost) {
  Boot();
  Configure(TestConfigure());
  Home();
  block_request r = Equal(3);
  r.trigger = CIB_RUN_BLOCK_TRIGGER_HOST;
  int32_t detail = 0;
  EXPECT_EQ(block_exposure_done(1, 0, &detail), CIB_ERR_NOT_RUNNING);
  ASSERT_EQ(block_start(&r, &detail), CIB_OK);
  for (int16_t k = 0; k < 3; k++) {
    auto reached = [&] {
      for (const auto& b : rx_.blocks)
        if (b.kind == CIB_BLOCK_EVENT_STOP_REACHED && b.stop == k) return true;
      return false;
    };
    ASSERT_TRUE(RunUntil(reached, 20000000)) << "stop " << k;
    const int32_t at = motion_position();
    EXPECT_EQ(at, block_stop_position(&r, 32000, k));
    RunFor(3000000);  // the program holds as long as the host has not answered
    EXPECT_EQ(motion_position(), at);
    EXPECT_TRUE(block_active(nullptr));
    EXPECT_EQ(block_exposure_done(1, static_cast<int16_t>(k + 1), &detail), CIB_ERR_BAD_ARGUMENT);
    EXPECT_EQ(detail, k);  // the stop that waits
    EXPECT_EQ(block_exposure_done(0, k, &detail), CIB_ERR_BAD_ARGUMENT);
    ASSERT_EQ(block_exposure_done(1, k, &detail), CIB_OK);
    EXPECT_EQ(block_exposure_done(1, k, &detail), CIB_ERR_NOT_RUNNING);  // once
  }
  ASSERT_TRUE(RunUntil([] { return !block_active(nullptr); }, 20000000));
  RunFor(1000);
  EXPECT_EQ(rx_.blocks.back().kind, CIB_BLOCK_EVENT_FINISHED);
  EXPECT_TRUE(rx_.triggers.empty());       // no trigger events: the host triggered the camera
  EXPECT_EQ(plant_get()->exposures, 0);    // and the shutter line never moved
  r.trigger = 3;
  EXPECT_EQ(block_start(&r, &detail), CIB_ERR_BLOCK_PLAN);
  EXPECT_EQ(detail, 3);
}

TEST_F(BlockTest, AHostTriggeredShootReportsItsStopAndWaits) {
  Boot();
  Configure(TestConfigure());
  Home();
  ASSERT_EQ(block_shoot(1, 9, 1, 4000, CIB_RUN_BLOCK_TRIGGER_HOST), CIB_OK);
  ASSERT_TRUE(RunUntil([&] { return !rx_.blocks.empty(); }, 20000000));
  EXPECT_EQ(rx_.blocks[0].kind, CIB_BLOCK_EVENT_STOP_REACHED);
  EXPECT_EQ(rx_.blocks[0].stop, 9);
  EXPECT_EQ(motion_position(), 4000);
  RunFor(2000000);
  EXPECT_TRUE(block_active(nullptr));
  int32_t detail = 0;
  ASSERT_EQ(block_exposure_done(1, 9, &detail), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return !block_active(nullptr); }, 1000000));
  RunFor(1000);
  EXPECT_EQ(rx_.blocks.size(), 1u);  // a single stop: no program events besides the one it waited at
  EXPECT_TRUE(rx_.triggers.empty());
  EXPECT_EQ(plant_get()->exposures, 0);
}

}  // namespace
}  // namespace cibtest
