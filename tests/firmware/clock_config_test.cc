// Clock extension and configuration validation.
#include <gtest/gtest.h>

extern "C" {
#include "cib/codes.h"
#include "clock.h"
#include "config.h"
}

namespace {

TEST(Clock, ExtendAcrossWrap) {
  const uint64_t ref = (5ull << 32) + 10;  // just after a wrap
  EXPECT_EQ(clock_extend_from(ref, 0xfffffff0u), (4ull << 32) + 0xfffffff0u);  // just before it
  EXPECT_EQ(clock_extend_from(ref, 100), (5ull << 32) + 100);                    // just after now
  EXPECT_EQ(clock_extend_from(ref, 10), ref);
}

TEST(Clock, TicksToUs) { EXPECT_EQ(clock_ticks_to_us(72000000ull * 3), 3000000ull); }

struct Bad {
  const char* what;
  void (*mutate)(fw_config*);
  int code;
};

TEST(Config, DefaultsAreValid) {
  fw_config c;
  config_defaults(&c);
  int32_t d;
  EXPECT_EQ(config_validate(&c, 1, &d), CIB_OK);
  EXPECT_EQ(config_rev_steps(&c), 288000);
}

TEST(Config, EachLimitHasItsCode) {
  const Bad cases[] = {
      {"speed 0", [](fw_config* c) { c->max_speed = 0; }, CIB_ERR_CONFIG_SPEED},
      {"speed too high", [](fw_config* c) { c->max_speed = 2000000; }, CIB_ERR_CONFIG_SPEED},
      {"accel 0", [](fw_config* c) { c->acceleration = 0; }, CIB_ERR_CONFIG_ACCEL},
      {"ramp too long", [](fw_config* c) { c->acceleration = 100; c->max_speed = 20000; c->homing_fast_speed = 100; c->homing_slow_speed = 10; }, CIB_ERR_CONFIG_ACCEL},
      {"jerk negative", [](fw_config* c) { c->jerk = -1; }, CIB_ERR_CONFIG_JERK},
      {"pulse short", [](fw_config* c) { c->step_pulse_ns = 10; }, CIB_ERR_CONFIG_PULSE},
      {"pulse vs speed", [](fw_config* c) { c->step_pulse_ns = 40000; }, CIB_ERR_CONFIG_PULSE},
      {"geometry", [](fw_config* c) { c->gear_ratio = 0; }, CIB_ERR_CONFIG_GEOMETRY},
      {"approach", [](fw_config* c) { c->approach_direction = 0; }, CIB_ERR_CONFIG_GEOMETRY},
      {"homing dir", [](fw_config* c) { c->homing_direction = 2; }, CIB_ERR_CONFIG_HOMING},
      {"homing slow > fast", [](fw_config* c) { c->homing_slow_speed = c->homing_fast_speed + 1; }, CIB_ERR_CONFIG_HOMING},
      {"debounce", [](fw_config* c) { c->home_debounce_us = -1; }, CIB_ERR_CONFIG_HOMING},
      {"trigger pulse", [](fw_config* c) { c->trigger_pulse_us = 0; }, CIB_ERR_CONFIG_TRIGGER},
      {"retries", [](fw_config* c) { c->trigger_retries = 100; }, CIB_ERR_CONFIG_TRIGGER},
      {"heartbeat", [](fw_config* c) { c->heartbeat_timeout_us = 5; }, CIB_ERR_CONFIG_TIMEOUTS},
      {"idle", [](fw_config* c) { c->motor_idle_timeout_us = -5; }, CIB_ERR_CONFIG_TIMEOUTS},
  };
  for (const Bad& b : cases) {
    fw_config c;
    config_defaults(&c);
    b.mutate(&c);
    int32_t d;
    EXPECT_EQ(config_validate(&c, 1, &d), b.code) << b.what;
  }
}

TEST(Config, ScurveRefusedWhereUnsupported) {
  fw_config c;
  config_defaults(&c);
  c.jerk = 1000000;
  int32_t d;
  EXPECT_EQ(config_validate(&c, 1, &d), CIB_OK);
  EXPECT_EQ(config_validate(&c, 0, &d), CIB_ERR_CONFIG_JERK);
  EXPECT_EQ(d, 1000000);
}

}  // namespace
