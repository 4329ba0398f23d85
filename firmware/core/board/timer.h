/* HAL: the step timer. A free-running 32-bit counter at CIB_TIMER_HZ (set by the port's build) and
 * one hardware compare, on which the core's scheduler (core/scheduler.h) runs its one-shot channels.
 * Times are uint32 ticks that wrap; compare them only with timer_is_before (Klipper's convention).
 * The 64-bit extension lives in the core (clock.c). */
#ifndef CIB_BOARD_TIMER_H
#define CIB_BOARD_TIMER_H

#include <stdint.h> /* uint32_t */

#ifdef __cplusplus
extern "C" {
#endif

#ifndef CIB_TIMER_HZ
#error "CIB_TIMER_HZ (step timer frequency, Hz, a multiple of 1 MHz) must be defined by the port build"
#endif

/* Ticks per microsecond. */
#define CIB_TICKS_PER_US ((uint32_t)(CIB_TIMER_HZ / 1000000))

/* The core's channels (core/scheduler.h): each fires its core handler once when armed. */
enum cib_timer_channel {
  CIB_TIMER_STEP = 0, /* stepper.c: step and unstep edges */
  CIB_TIMER_TRIGGER,  /* trigger.c: focus and shutter edges */
  CIB_TIMER_TICK,     /* core.c: housekeeping tick that wakes the main loop (CORE_TICK_US) */
  CIB_N_TIMERS
};

/* Current counter value (ticks). */
uint32_t timer_read_time(void);

/* The port's one hardware compare, driven by the core's scheduler (core/scheduler.h, which multiplexes
 * the channels above onto it): interrupt at wake (ticks); a wake already past, or nearer than the
 * hardware can program, interrupts as soon as it can. The interrupt calls sched_dispatch() (or, on
 * a port that shares the compare, sched_run()). Called with interrupts masked. */
void timer_set_compare(uint32_t wake);
/* Nothing is armed: the compare may stay quiet (an interrupt that finds nothing due is harmless). */
void timer_stop_compare(void);

/* a is before b (wrap-safe: valid while they are less than 2^31 ticks apart). */
static inline int timer_is_before(uint32_t a, uint32_t b) { return (int32_t)(a - b) < 0; }
/* Microseconds to ticks. */
static inline uint32_t timer_from_us(uint32_t us) { return us * CIB_TICKS_PER_US; }

#ifdef __cplusplus
}
#endif
#endif
