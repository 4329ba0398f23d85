/* Validation of the configuration: every limit that the planner, the stepper or the timers rely
 * on is checked here, once, so the rest of the core can assume it. */
#include "config.h"

#include "cib/codes.h"   /* CIB_ERR_CONFIG_* */
#include "board/timer.h" /* CIB_TIMER_HZ */
#include "planner.h"     /* PLAN_* limits */

#define FAIL(code, value) do { *detail = (int32_t)(value); return (code); } while (0)

static int in_range(int32_t v, int32_t lo, int32_t hi) { return v >= lo && v <= hi; }
static int is_dir(int8_t d) { return d == 1 || d == -1; }

int32_t config_rev_steps(const fw_config *c) { return c->microsteps_per_rev * c->gear_ratio; }

int config_validate(const fw_config *c, int scurve_ok, int32_t *detail) {
  *detail = 0;
  if (!in_range(c->microsteps_per_rev, 1, 1000000) || !in_range(c->gear_ratio, 1, 10000) ||
      (int64_t)c->microsteps_per_rev * c->gear_ratio > 100000000)
    FAIL(CIB_ERR_CONFIG_GEOMETRY, c->microsteps_per_rev);
  if (!in_range(c->step_pulse_ns, CFG_MIN_PULSE_NS, CFG_MAX_PULSE_NS))
    FAIL(CIB_ERR_CONFIG_PULSE, c->step_pulse_ns);
  if (!in_range(c->max_speed, 1, (int32_t)PLAN_MAX_SPEED)) FAIL(CIB_ERR_CONFIG_SPEED, c->max_speed);
  /* The step period must hold the pulse, the low time and the interrupt: 2 pulses at least. */
  if ((int64_t)c->max_speed * 2 * c->step_pulse_ns > 1000000000LL) FAIL(CIB_ERR_CONFIG_PULSE, c->step_pulse_ns);
  if (!in_range(c->acceleration, (int32_t)PLAN_MIN_ACCEL, (int32_t)PLAN_MAX_ACCEL))
    FAIL(CIB_ERR_CONFIG_ACCEL, c->acceleration);
  if (c->max_speed > (int64_t)c->acceleration * PLAN_MAX_RAMP_S) FAIL(CIB_ERR_CONFIG_ACCEL, c->acceleration);
  if (c->jerk < 0 || c->jerk > CFG_MAX_JERK || (c->jerk > 0 && !scurve_ok) ||
      (c->jerk > 0 && (int64_t)c->jerk * PLAN_MAX_RAMP_S < c->acceleration))
    FAIL(CIB_ERR_CONFIG_JERK, c->jerk);
  if (!in_range(c->backlash_takeup, 0, config_rev_steps(c) / 4) || !is_dir(c->approach_direction))
    FAIL(CIB_ERR_CONFIG_GEOMETRY, c->backlash_takeup);
  if (!is_dir(c->homing_direction)) FAIL(CIB_ERR_CONFIG_HOMING, c->homing_direction);
  if (!in_range(c->homing_fast_speed, 1, c->max_speed)) FAIL(CIB_ERR_CONFIG_HOMING, c->homing_fast_speed);
  if (!in_range(c->homing_slow_speed, 1, c->homing_fast_speed)) FAIL(CIB_ERR_CONFIG_HOMING, c->homing_slow_speed);
  if (!in_range(c->homing_backoff, 1, config_rev_steps(c) / 4)) FAIL(CIB_ERR_CONFIG_HOMING, c->homing_backoff);
  if (!in_range(c->home_offset, -config_rev_steps(c), config_rev_steps(c))) FAIL(CIB_ERR_CONFIG_HOMING, c->home_offset);
  if (!in_range(c->home_debounce_us, 0, 1000000)) FAIL(CIB_ERR_CONFIG_HOMING, c->home_debounce_us);
  if (!in_range(c->lost_steps_threshold, 1, config_rev_steps(c) / 4)) FAIL(CIB_ERR_CONFIG_HOMING, c->lost_steps_threshold);
  if (!in_range(c->trigger_pulse_us, 1, 10000000)) FAIL(CIB_ERR_CONFIG_TRIGGER, c->trigger_pulse_us);
  if (!in_range(c->focus_lead_us, 0, 10000000)) FAIL(CIB_ERR_CONFIG_TRIGGER, c->focus_lead_us);
  if (!in_range(c->min_trigger_interval_us, 0, CFG_MAX_US)) FAIL(CIB_ERR_CONFIG_TRIGGER, c->min_trigger_interval_us);
  if (!in_range(c->settle_us, 0, CFG_MAX_US)) FAIL(CIB_ERR_CONFIG_TRIGGER, c->settle_us);
  if (!in_range(c->exposure_timeout_us, 0, CFG_MAX_US)) FAIL(CIB_ERR_CONFIG_TRIGGER, c->exposure_timeout_us);
  if (!in_range(c->trigger_retries, 0, CFG_MAX_RETRIES)) FAIL(CIB_ERR_CONFIG_TRIGGER, c->trigger_retries);
  if (c->heartbeat_timeout_us != 0 && !in_range(c->heartbeat_timeout_us, CFG_MIN_HEARTBEAT_US, CFG_MAX_US))
    FAIL(CIB_ERR_CONFIG_TIMEOUTS, c->heartbeat_timeout_us);
  if (!in_range(c->motor_idle_timeout_us, 0, CFG_MAX_US)) FAIL(CIB_ERR_CONFIG_TIMEOUTS, c->motor_idle_timeout_us);
  return CIB_OK;
}

void config_defaults(fw_config *c) {
  /* A 1.8 deg motor at 16 microsteps behind a 1:90 worm: 288000 microsteps per bar revolution. */
  c->host_time_us = 0;
  c->microsteps_per_rev = 3200;
  c->gear_ratio = 90;
  c->max_speed = 20000;
  c->acceleration = 40000;
  c->jerk = 0;
  c->step_pulse_ns = 2000;
  c->backlash_takeup = 400;
  c->approach_direction = 1;
  c->homing_direction = 1;
  c->homing_fast_speed = 16000;
  c->homing_slow_speed = 800;
  c->homing_backoff = 2000;
  c->home_offset = 0;
  c->home_debounce_us = 2000;
  c->lost_steps_threshold = 32;
  c->trigger_pulse_us = 100000;
  c->focus_lead_us = 200000;
  c->min_trigger_interval_us = 500000;
  c->settle_us = 300000;
  c->exposure_timeout_us = 500000;
  c->trigger_retries = 2;
  c->heartbeat_timeout_us = 0;
  c->motor_idle_timeout_us = 0;
}
