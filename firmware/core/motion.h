/* Motion: the queue of planned moves and the step generator that feeds the step interrupt.
 *
 * A target position becomes one or two rest-to-rest moves: every stop is approached moving in
 * the configured approach direction, so the worm's backlash is always taken up on the same flank.
 * A target reached by moving the other way is overshot by backlash_takeup microsteps and then
 * approached forward. motion_poll() (main loop) turns the current move into step intervals with
 * the pure functions of planner.h until the stepper's ring is full. */
#ifndef CIB_MOTION_H
#define CIB_MOTION_H

#include <stdint.h> /* int32_t */

#include "config.h" /* fw_config */

#ifdef __cplusplus
extern "C" {
#endif

#define MOTION_QUEUE 4 /* moves planned ahead */

/* Reset (boot): queue empty, driver disabled. */
void motion_init(void);
/* Take speed, acceleration, jerk, pulse width and backlash from a validated configuration. */
void motion_configure(const fw_config *c);
/* Move to target (microsteps) at up to speed (microsteps/s; 0 = configured max); approach = 1 ends
 * the move with the backlash take-up approach. Returns CIB_OK or CIB_ERR_QUEUE_FULL. */
int motion_move_to(int32_t target, uint32_t speed, int approach);
/* Controlled stop: drop queued moves and decelerate the current one along the ramp. */
void motion_stop(void);
/* Immediate stop (shutdown): steps stop at once, queue dropped; the position is kept. */
void motion_halt(void);
/* 1 while moves are queued or steps are still being output. */
int motion_busy(void);
/* Position reached by the step output so far (microsteps). */
int32_t motion_position(void);
/* Redefine the current position (idle only: re-zeroing after homing). */
void motion_set_position(int32_t pos);
/* Current step rate, signed (microsteps/s); 0 at rest. */
int32_t motion_velocity(void);
/* Direction of the move being output (+1/-1), 0 at rest. */
int motion_direction(void);
/* Drive the driver's enable line. */
void motion_enable_driver(int on);
/* 1 while the driver is enabled. */
int motion_driver_enabled(void);
/* Main loop: generate step intervals; returns CIB_OK or CIB_FAULT_STEP_UNDERRUN. */
int motion_poll(void);

#ifdef __cplusplus
}
#endif
#endif
