// The configure message from a station configuration: every field of proto/configure.lcm in the
// firmware's units (microsteps, us, ns) from the operator's (degrees, ms, s). That the list names
// every field is checked at compile time (configure_message.cc); this checks the values.
#include <gtest/gtest.h>

#include "station/configure_message.h"

namespace cib::station {
namespace {

TEST(ConfigureMessage, EveryFieldInTheFirmwaresUnits) {
  StationConfig c;
  c.drive.microsteps_per_rev = 3200;
  c.drive.gear_ratio = 10;  // 32000 microsteps per bar revolution: 1 deg = 88.888... microsteps
  c.max_speed_deg_s = 90.0;
  c.acceleration_deg_s2 = 180.0;
  c.jerk_deg_s3 = 900.0;
  c.step_pulse_us = 2.5;
  c.backlash_takeup_deg = 0.45;
  c.approach_direction = -1;
  c.homing_direction = 1;
  c.homing_fast_deg_s = 9.0;
  c.homing_slow_deg_s = 0.001;  // below a microstep per second: at least 1
  c.homing_backoff_deg = 1.8;
  c.home_offset_deg = -0.9;
  c.home_debounce_ms = 4.5;
  c.lost_steps_threshold_deg = 0.09;
  c.trigger_pulse_ms = 80.0;
  c.focus_lead_ms = 150.0;
  c.min_trigger_interval_ms = 400.0;
  c.settle_ms = 250.0;
  c.exposure_timeout_ms = 900.0;
  c.trigger_retries = 3;
  c.heartbeat_timeout_ms = 1500.0;
  c.motor_idle_timeout_s = 5000.0;  // beyond int32 microseconds: capped at 2e9
  const cib::configure m = ConfigureMessage(c);
  EXPECT_GT(m.host_time_us, 0);
  EXPECT_EQ(m.microsteps_per_rev, 3200);
  EXPECT_EQ(m.gear_ratio, 10);
  EXPECT_EQ(m.max_speed, 8000);
  EXPECT_EQ(m.acceleration, 16000);
  EXPECT_EQ(m.jerk, 80000);
  EXPECT_EQ(m.step_pulse_ns, 2500);
  EXPECT_EQ(m.backlash_takeup, 40);
  EXPECT_EQ(m.approach_direction, -1);
  EXPECT_EQ(m.homing_direction, 1);
  EXPECT_EQ(m.homing_fast_speed, 800);
  EXPECT_EQ(m.homing_slow_speed, 1);
  EXPECT_EQ(m.homing_backoff, 160);
  EXPECT_EQ(m.home_offset, -80);
  EXPECT_EQ(m.home_debounce_us, 4500);
  EXPECT_EQ(m.lost_steps_threshold, 8);
  EXPECT_EQ(m.trigger_pulse_us, 80000);
  EXPECT_EQ(m.focus_lead_us, 150000);
  EXPECT_EQ(m.min_trigger_interval_us, 400000);
  EXPECT_EQ(m.settle_us, 250000);
  EXPECT_EQ(m.exposure_timeout_us, 900000);
  EXPECT_EQ(m.trigger_retries, 3);
  EXPECT_EQ(m.heartbeat_timeout_us, 1500000);
  EXPECT_EQ(m.motor_idle_timeout_us, 2000000000);
}

}  // namespace
}  // namespace cib::station
