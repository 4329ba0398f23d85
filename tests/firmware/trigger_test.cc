// Camera trigger on the simulated camera: lines, timestamps, missed exposures and retries.
#include "sim_fixture.h"

namespace cibtest {
namespace {

class TriggerTest : public SimTest {
 protected:
  void Shoot(int16_t stop) {
    ASSERT_EQ(trigger_start(0, stop), CIB_OK);
    ASSERT_TRUE(RunUntil([] { return !trigger_busy(); }, 10000000));
    RunFor(1000);
  }
};

TEST_F(TriggerTest, ExposureConfirmedWithTimes) {
  sim_settings s = TestSimSettings();
  s.plant.shutter_jitter_us = 0;
  s.plant.shutter_lag_us = 60000;
  s.plant.exposure_us = 20000;
  Boot(s);
  Configure(TestConfigure());
  Shoot(7);
  ASSERT_EQ(rx_.triggers.size(), 1u);
  const cib_trigger_event& e = rx_.triggers[0];
  EXPECT_EQ(e.result, CIB_OK);
  EXPECT_EQ(e.stop, 7);
  EXPECT_EQ(e.attempt, 0);
  // Input capture: the exposure start is the shutter lag after the shutter edge, to the microsecond.
  EXPECT_EQ(e.t_exposure_start_us - e.t_trigger_us, 60000);
  EXPECT_EQ(e.t_exposure_end_us - e.t_exposure_start_us, 20000);
  EXPECT_EQ(plant_get()->presses, 1);
  EXPECT_FALSE(plant_get()->shutter);
  EXPECT_FALSE(plant_get()->focus);
}

TEST_F(TriggerTest, FocusLeadsShutter) {
  Boot();
  Configure(TestConfigure());  // focus lead 100 ms
  ASSERT_EQ(trigger_start(0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return plant_get()->focus != 0; }, 1000000));
  const uint64_t t_focus = sim_now_us();
  EXPECT_FALSE(plant_get()->shutter);
  ASSERT_TRUE(RunUntil([] { return plant_get()->shutter != 0; }, 1000000));
  EXPECT_NEAR(double(sim_now_us() - t_focus), 100000, 5);
  ASSERT_TRUE(RunUntil([] { return !trigger_busy(); }, 10000000));
}

TEST_F(TriggerTest, MissedExposureRetried) {
  sim_settings s = TestSimSettings();
  s.plant.miss_first = 1;
  Boot(s);
  Configure(TestConfigure());
  Shoot(3);
  ASSERT_EQ(rx_.triggers.size(), 2u);
  EXPECT_EQ(rx_.triggers[0].result, CIB_FAULT_EXPOSURE_MISSED);
  EXPECT_EQ(rx_.triggers[0].attempt, 0);
  EXPECT_EQ(rx_.triggers[0].t_exposure_start_us, 0);
  EXPECT_EQ(rx_.triggers[1].result, CIB_OK);
  EXPECT_EQ(rx_.triggers[1].attempt, 1);
  // The retry respects the minimum interval (300 ms).
  EXPECT_GE(rx_.triggers[1].t_trigger_us - rx_.triggers[0].t_trigger_us, 300000);
  EXPECT_EQ(trigger_last_result(), CIB_OK);
}

TEST_F(TriggerTest, AllRetriesMissedIsFailed) {
  sim_settings s = TestSimSettings();
  s.plant.miss_first = 100;
  Boot(s);
  Configure(TestConfigure());  // 2 retries
  Shoot(4);
  ASSERT_EQ(rx_.triggers.size(), 3u);
  EXPECT_EQ(rx_.triggers[2].result, CIB_FAULT_EXPOSURE_FAILED);
  EXPECT_EQ(rx_.triggers[2].attempt, 2);
  EXPECT_EQ(trigger_last_result(), CIB_FAULT_EXPOSURE_FAILED);
}

TEST_F(TriggerTest, NoFeedbackConfigured) {
  sim_settings s = TestSimSettings();
  s.plant.miss_first = 100;  // would miss, but nobody checks
  Boot(s);
  cib_configure c = TestConfigure();
  c.exposure_timeout_us = 0;
  Configure(c);
  Shoot(0);
  ASSERT_EQ(rx_.triggers.size(), 1u);
  EXPECT_EQ(rx_.triggers[0].result, CIB_OK);
}

TEST_F(TriggerTest, MinimumIntervalBetweenStops) {
  Boot();
  cib_configure c = TestConfigure();
  c.exposure_timeout_us = 0;
  c.focus_lead_us = 0;
  c.min_trigger_interval_us = 500000;
  Configure(c);
  Shoot(0);
  Shoot(1);
  ASSERT_EQ(rx_.triggers.size(), 2u);
  EXPECT_GE(rx_.triggers[1].t_trigger_us - rx_.triggers[0].t_trigger_us, 500000);
}

}  // namespace
}  // namespace cibtest
