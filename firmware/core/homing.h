/* Homing against the home switch, and the lost-steps check at every later revolution.
 *
 * Sequence (grbl's limits.c has the same shape): fast seek in the homing direction until the
 * switch closes (at most 1.25 bar revolutions, else CIB_FAULT_HOME_NOT_FOUND); back off the
 * configured distance, during which the switch must open (else CIB_FAULT_HOME_NO_RELEASE); slow
 * seek until the switch closes and stays closed for the debounce time; the first edge of that
 * closing is latched (its position read in the edge interrupt, so it does not depend on the
 * main loop). The latched edge becomes home_offset in the bar frame and the bar moves to 0. A
 * switch that keeps toggling without ever being stable for the debounce time is
 * CIB_FAULT_HOME_CHATTER.
 *
 * Once homed, every debounced closing edge met while moving in the homing direction should lie at
 * home_offset modulo one bar revolution; a difference above lost_steps_threshold raises
 * CIB_FAULT_LOST_STEPS with the difference (microsteps) as detail. */
#ifndef CIB_HOMING_H
#define CIB_HOMING_H

#include <stdint.h> /* uint32_t, int32_t */

#include "config.h" /* fw_config */

#ifdef __cplusplus
extern "C" {
#endif

#define HOMING_CHATTER_EDGES 16  /* edges without a stable level that count as chatter */
#define HOMING_EDGE_RING 16      /* switch edges buffered between interrupt and main loop */
#define HOMING_SEEK_REV_NUM 5    /* fast seek range: 5/4 = 1.25 bar revolutions */
#define HOMING_SEEK_REV_DEN 4

/* Reset (boot): not homed. */
void homing_init(void);
/* Take speeds, distances, debounce and threshold from a configuration (clears homed). */
void homing_configure(const fw_config *c);
/* Start the homing sequence; returns CIB_OK or CIB_ERR_BUSY. verify_only (when homed): find the
 * edge and check it against the home without re-zeroing (a lost-steps check on demand). */
int homing_start(int verify_only);
/* End a running sequence without a result (shutdown path). */
void homing_abort(void);
/* 1 while the sequence runs. */
int homing_active(void);
/* 1 after a successful homing (cleared by homing_invalidate and by reconfiguration). */
int homing_homed(void);
/* Forget the home (the position can no longer be trusted). */
void homing_invalidate(void);
/* Debounced switch level (1 = closed). */
int homing_switch_level(void);
/* Edge interrupt: the switch line changed to level at time t (ticks). */
void homing_switch_edge(uint8_t level, uint32_t t);
/* Main loop: debounce, sequence steps, lost-steps check. */
void homing_poll(void);
/* Last lost-steps check difference (microsteps) and number of checks done (tests/benchmarks). */
int32_t homing_last_check_diff(void);
uint32_t homing_checks(void);

#ifdef __cplusplus
}
#endif
#endif
