/* The station's configuration as the core uses it (from the configure command), and its validation.
 * All motion quantities in microsteps of the motor; times in microseconds. */
#ifndef CIB_CONFIG_H
#define CIB_CONFIG_H

#include <stdint.h> /* int32_t */

#ifdef __cplusplus
extern "C" {
#endif

struct fw_config {
  int32_t microsteps_per_rev;      /* motor microsteps per motor revolution */
  int32_t gear_ratio;              /* motor revolutions per bar revolution */
  int32_t max_speed;               /* cruise speed (microsteps/s) */
  int32_t acceleration;            /* (microsteps/s^2) */
  int32_t jerk;                    /* (microsteps/s^3); 0 = trapezoid */
  int32_t step_pulse_ns;           /* STEP high time (ns) */
  int32_t backlash_takeup;         /* overshoot before a stop approached against approach_direction (microsteps) */
  int8_t approach_direction;       /* +1 / -1 */
  int8_t homing_direction;         /* +1 / -1 */
  int32_t homing_fast_speed;       /* (microsteps/s) */
  int32_t homing_slow_speed;       /* (microsteps/s) */
  int32_t homing_backoff;          /* (microsteps) */
  int32_t home_offset;             /* switch edge position in the bar frame (microsteps) */
  int32_t home_debounce_us;        /* (us) */
  int32_t lost_steps_threshold;    /* (microsteps) */
  int32_t trigger_pulse_us;        /* (us) */
  int32_t focus_lead_us;           /* (us), 0 = no focus line */
  int32_t min_trigger_interval_us; /* (us) */
  int32_t settle_us;               /* (us) */
  int32_t exposure_timeout_us;     /* (us), 0 = no feedback expected */
  int8_t trigger_retries;          /* re-triggers of a missed exposure */
  int32_t heartbeat_timeout_us;    /* (us), 0 = off */
  int32_t motor_idle_timeout_us;   /* (us), 0 = never */
};

/* Limits that are not planner ranges (planner.h has those). */
#define CFG_MIN_PULSE_NS 100        /* shortest STEP high time (ns) */
#define CFG_MAX_PULSE_NS 100000
#define CFG_MAX_US 60000000         /* longest time setting (us) */
#define CFG_MIN_HEARTBEAT_US 10000
#define CFG_MAX_JERK 2000000000
#define CFG_MAX_RETRIES 10

/* Check every field; returns CIB_OK or the CIB_ERR_CONFIG_* code of the first bad group, with the
 * offending value in *detail. scurve_ok: the port can run jerk-limited profiles. */
int config_validate(const struct fw_config *c, int scurve_ok, int32_t *detail);
/* A configuration that passes validation (used at boot and by tests). */
void config_defaults(struct fw_config *c);
/* Microsteps per bar revolution. */
int32_t config_rev_steps(const struct fw_config *c);

#ifdef __cplusplus
}
#endif
#endif
