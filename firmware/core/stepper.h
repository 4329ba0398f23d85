/* The step interrupt: consumes precomputed intervals, does no planning.
 *
 * The main loop (motion.c) pushes one 32-bit entry per step into a ring: the interval from the
 * previous step (ticks) and the direction bit. The timer channel CIB_TIMER_STEP fires twice per
 * step: the step edge (STEP high, position +-1, start the pulse) and, step_pulse later, the unstep
 * edge (STEP low, set DIR for the next entry, arm the next step at last + interval). DIR therefore
 * settles a whole interval before the step it belongs to. As in Klipper: next = last + interval. */
#ifndef CIB_STEPPER_H
#define CIB_STEPPER_H

#include <stdint.h> /* uint32_t, int32_t */

#ifdef __cplusplus
extern "C" {
#endif

#define STEPPER_RING 64                /* entries (power of two) */
#define STEPPER_DIR_NEG 0x40000000u    /* entry bit: step in the negative direction */
#define STEPPER_INTERVAL_MASK 0x3fffffffu /* entry bits: interval from the previous step (ticks) */
#define STEPPER_START_LEAD_US 50u      /* first step of a run at least this far after the start */

/* Reset (boot): ring empty, STEP low, position 0. */
void stepper_init(void);
/* Set the STEP high time (ticks). */
void stepper_set_pulse(uint32_t pulse_ticks);
/* Free entries in the ring. */
uint32_t stepper_space(void);
/* Append one step entry (interval | STEPPER_DIR_NEG); caller checks stepper_space() first. */
void stepper_push(uint32_t entry);
/* If idle and entries are waiting, start stepping with the first step's interval counted from now. */
void stepper_kick(void);
/* 1 while steps are being output or waiting in the ring. */
int stepper_busy(void);
/* Stop at once (e-stop): disarm the timer, STEP low, drop the ring. */
void stepper_halt(void);
/* 1 after stepper_halt (possibly from an interrupt) until stepper_resume: nothing restarts it. */
int stepper_halted(void);
/* Allow stepping again (the main loop has dropped its moves). */
void stepper_resume(void);
/* Commanded position (microsteps); updated in the interrupt. */
int32_t stepper_position(void);
/* Set the position (only while idle: re-zeroing after homing). */
void stepper_set_position(int32_t pos);
/* Time of the last step edge (ticks) and its interval (ticks), for speed reports. */
uint32_t stepper_last_step_time(void);
uint32_t stepper_last_interval(void);
/* Direction of the last step: +1 or -1. */
int stepper_last_dir(void);
/* Steps output since boot (for tests and benchmarks). */
uint32_t stepper_step_count(void);
/* 1 if the interrupt found its next step already in the past (timing violated); cleared by reading. */
int stepper_take_underrun(void);

/* The interrupt handler of channel CIB_TIMER_STEP (core_channel_event). */
int stepper_event(uint32_t *next);

#ifdef __cplusplus
}
#endif
#endif
