/* The core's timer channels multiplexed onto one hardware compare, kept once for every port (as
 * Klipper keeps its timer list once in src/sched.c).
 *
 * Channels (enum cib_timer_channel in board/timer.h: step, trigger, tick) are one-shot: armed for a
 * wake time (32-bit ticks, compared with timer_is_before), they fire their handler once, and the
 * handler may ask to fire again at a next time. The contract, numbered:
 *
 *  1. The core arms and cancels channels with sched_arm / sched_disarm, from the main loop or from
 *     an interrupt (interrupts are masked inside). A wake already past fires as soon as possible.
 *  2. Whenever the earliest armed wake changes, the scheduler tells the port through its one hook
 *     (board/timer.h): timer_set_compare(wake), or timer_stop_compare() when nothing is armed.
 *     Both are called with interrupts masked.
 *  3. The port's compare interrupt calls sched_dispatch(): it runs every channel that is due (in
 *     channel order when several are: the compare fires at the earliest, so each runs on time
 *     unless the interrupt itself was late), again while one is due (a handler's next time may
 *     already have come), then programs the hook with the next wake. A wake closer than SCHED_SPIN_TICKS (set by a
 *     port whose interrupt entry and exit take longer than that) is waited for inside the
 *     interrupt and run on time instead of being programmed.
 *  4. A port that shares its compare with something of its own (the simulated plant's events) runs
 *     sched_run() in its interrupt instead, interleaved with its own work, and programs the
 *     earlier of sched_next_wake() and its own next time.
 *  5. core_channel_event (core.c) maps a channel to its handler: returns 1 and sets *next to fire
 *     again at *next, 0 to leave the channel disarmed. */
#ifndef CIB_SCHED_H
#define CIB_SCHED_H

#include <stdint.h> /* uint8_t, uint32_t */

#include "board/timer.h" /* enum cib_timer_channel, timer_set_compare */

#ifdef __cplusplus
extern "C" {
#endif

#ifndef SCHED_SPIN_TICKS
#define SCHED_SPIN_TICKS 0 /* ports with a slow interrupt entry set it (ticks) */
#endif

/* Reset (boot): every channel disarmed, the hardware compare stopped. */
void sched_init(void);
/* Fire channel ch at wake (ticks). */
void sched_arm(uint8_t ch, uint32_t wake);
/* Cancel channel ch. */
void sched_disarm(uint8_t ch);
/* Earliest armed wake: returns 1 and sets *wake, 0 if nothing is armed. */
int sched_next_wake(uint32_t *wake);
/* Run every channel due now, again until none is due (or due within SCHED_SPIN_TICKS); returns the
 * number run. */
int sched_run(void);
/* The compare interrupt of a port whose compare is the scheduler's alone: sched_run, then the hook. */
void sched_dispatch(void);

/* Implemented by the core (core.c): the handler of channel ch. */
int core_channel_event(uint8_t ch, uint32_t *next);

#ifdef __cplusplus
}
#endif
#endif
