/* The station's configuration as the core uses it, and its validation.
 *
 * The configuration is the configure message itself: proto/configure.lcm is the one list of its
 * fields (their units and meaning are written there), and the core keeps the struct lcm-gen
 * generates from it, as decoded (host_time_us is the only field the core does not use). All motion
 * quantities are in microsteps of the motor; times in microseconds. */
#ifndef CIB_CONFIG_H
#define CIB_CONFIG_H

#include <stdint.h> /* int32_t */

#include "cib_configure.h" /* cib_configure: the fields */

#ifdef __cplusplus
extern "C" {
#endif

typedef cib_configure fw_config;

/* Limits that are not planner ranges (planner.h has those). */
#define CFG_MIN_PULSE_NS 100        /* shortest STEP high time (ns) */
#define CFG_MAX_PULSE_NS 100000
#define CFG_MAX_US 60000000         /* longest time setting (us) */
#define CFG_MIN_HEARTBEAT_US 10000
#define CFG_MAX_JERK 2000000000
#define CFG_MAX_RETRIES 10

/* Check every field; returns CIB_OK or the CIB_ERR_CONFIG_* code of the first bad group, with the
 * offending value in *detail. scurve_ok: the port can run jerk-limited profiles. */
int config_validate(const fw_config *c, int scurve_ok, int32_t *detail);
/* A configuration that passes validation (used at boot and by tests). */
void config_defaults(fw_config *c);
/* Microsteps per bar revolution. */
int32_t config_rev_steps(const fw_config *c);

#ifdef __cplusplus
}
#endif
#endif
