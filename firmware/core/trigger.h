/* Camera trigger: focus (half-press) line with a lead time, shutter pulse, minimum interval
 * between pulses, exposure feedback from the flash-sync contact timestamped by input capture,
 * re-triggering of missed exposures.
 *
 * The edges run on the timer channel CIB_TIMER_TRIGGER, so the shutter edge is as precise as the
 * step edges: focus on at t0, shutter on at t0 + focus_lead, both off at + trigger_pulse. Every
 * attempt becomes one trigger event: CIB_OK when the flash-sync contact closed within
 * exposure_timeout of the shutter edge (or at once when no feedback is configured),
 * CIB_FAULT_EXPOSURE_MISSED when it did not and a retry follows, CIB_FAULT_EXPOSURE_FAILED when the
 * last retry missed too. */
#ifndef CIB_TRIGGER_H
#define CIB_TRIGGER_H

#include <stdint.h> /* int16_t, uint32_t */

#include "config.h" /* fw_config */

#ifdef __cplusplus
extern "C" {
#endif

#define TRIGGER_ARM_LEAD_US 20 /* first edge at least this long after trigger_start (us) */

/* Reset (boot): lines released. */
void trigger_init(void);
/* Take pulse, lead, interval, timeout and retries from a configuration. */
void trigger_configure(const fw_config *c);
/* Start triggering stop (block, stop) now; returns CIB_OK or CIB_ERR_BUSY. */
int trigger_start(int16_t block, int16_t stop);
/* Same, with the first line edge (focus, or the shutter without focus) at timer time t0 (ticks):
 * the block program passes the end of settling, so the shutter edge does not wait for the main
 * loop. A t0 already past (or too close) means as soon as possible. */
int trigger_start_at(int16_t block, int16_t stop, uint32_t t0);
/* 1 while a stop's triggering (including retries) is in progress. */
int trigger_busy(void);
/* Result of the last finished stop: CIB_OK or CIB_FAULT_EXPOSURE_FAILED. */
int trigger_last_result(void);
/* Release focus and shutter at once and forget the stop (shutdown path). */
void trigger_abort(void);
/* Flash-sync edge interrupt: level at time t (ticks, input capture). */
void trigger_flash_edge(uint8_t level, uint32_t t);
/* Timer channel handler. */
int trigger_event(uint32_t *next);
/* Main loop: feedback timeouts, retries, events. */
void trigger_poll(void);
/* Time of the last shutter edge (ticks) and the first-edge time requested for it (ticks): for
 * latency measurements. */
uint32_t trigger_last_shutter_time(void);
uint32_t trigger_last_start_time(void);

#ifdef __cplusplus
}
#endif
#endif
