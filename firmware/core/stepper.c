/* Step interrupt (see stepper.h). Everything here runs with the timer interrupt's priority;
 * the main loop touches the ring head only, the interrupt the tail only. */
#include "stepper.h"

#include "board/gpio.h"  /* gpio_out_write */
#include "board/irq.h"   /* irq_save */
#include "board/timer.h" /* timer_read_time */
#include "scheduler.h"   /* sched_arm */

#ifndef CIB_STEP_INLINE_TICKS
#define CIB_STEP_INLINE_TICKS 0 /* ports on real timers set it: longest pulse done inside one interrupt (ticks) */
#endif

static struct {
  uint32_t ring[STEPPER_RING];
  volatile uint32_t head, tail;   /* head: next free (main loop), tail: next to run (ISR) */
  volatile uint8_t running;       /* timer armed */
  uint8_t pulse_high;             /* STEP is high: the next event is the unstep edge */
  uint8_t dir_neg;                /* current DIR line */
  volatile uint8_t underrun;
  volatile uint8_t halted;        /* stepper_halt ran: no restart until stepper_resume */
  uint32_t pulse_ticks;           /* STEP high time (ticks) */
  uint32_t last;                  /* time of the last step edge (ticks) */
  uint32_t next;                  /* time of the next step edge (ticks) */
  uint32_t interval;              /* interval of the last step (ticks) */
  volatile int32_t position;      /* microsteps */
  volatile uint32_t count;        /* steps since boot */
  struct gpio_out step, dir;
} st;

void stepper_init(void) {
  sched_disarm(CIB_TIMER_STEP);
  uint32_t i;
  for (i = 0; i < STEPPER_RING; i++) st.ring[i] = 0;
  st.head = st.tail = 0;
  st.running = st.pulse_high = st.dir_neg = st.underrun = st.halted = 0;
  st.pulse_ticks = timer_from_us(2);
  st.last = st.next = st.interval = 0;
  st.position = 0;
  st.count = 0;
  st.step = gpio_out_setup(CIB_PIN_STEP, 0);
  st.dir = gpio_out_setup(CIB_PIN_DIR, 0);
}

void stepper_set_pulse(uint32_t pulse_ticks) { st.pulse_ticks = pulse_ticks ? pulse_ticks : 1; }

uint32_t stepper_space(void) { return STEPPER_RING - (st.head - st.tail); }

void stepper_push(uint32_t entry) {
  st.ring[st.head % STEPPER_RING] = entry;
  st.head = st.head + 1;
}

/* Take the next entry: set DIR for it and compute its step time. Returns 0 if the ring is empty.
 * Inlined into the interrupt path (it is its only hot caller). */
static inline __attribute__((always_inline)) int load_next(void) {
  if (st.tail == st.head) return 0;
  uint32_t e = st.ring[st.tail % STEPPER_RING];
  st.tail = st.tail + 1;
  uint8_t neg = (e & STEPPER_DIR_NEG) ? 1 : 0;
  if (neg != st.dir_neg) {
    st.dir_neg = neg;
    gpio_out_write(st.dir, neg);
  }
  st.interval = e & STEPPER_INTERVAL_MASK;
  st.next = st.last + st.interval;
  return 1;
}

void stepper_kick(void) {
  irqstatus_t f = irq_save();
  if (!st.running && !st.halted && st.tail != st.head) {
    /* Count the first interval from now (plus a lead so the timer is surely armed in time). */
    st.last = timer_read_time() + timer_from_us(STEPPER_START_LEAD_US);
    load_next();
    st.running = 1;
    sched_arm(CIB_TIMER_STEP, st.next);
  }
  irq_restore(f);
}

/* Unstep edge, then the next step. */
static int unstep(uint32_t *next) {
  gpio_out_write(st.step, 0);
  st.pulse_high = 0;
  if (!load_next()) {
    st.running = 0;
    return 0;
  }
  if (timer_is_before(st.next, timer_read_time())) st.underrun = 1;
  *next = st.next;
  return 1;
}

int stepper_event(uint32_t *next) {
  if (st.pulse_high) return unstep(next);
  /* Step edge. */
  gpio_out_write(st.step, 1);
  st.pulse_high = 1;
  st.last = st.next;
  st.position += st.dir_neg ? -1 : 1;
  st.count++;
#if CIB_STEP_INLINE_TICKS > 0
  /* A pulse shorter than an interrupt's entry and exit: wait it out here and do the unstep edge
   * in the same interrupt (one interrupt per step instead of two). */
  if (st.pulse_ticks <= CIB_STEP_INLINE_TICKS) {
    uint32_t end = st.last + st.pulse_ticks;
    while (timer_is_before(timer_read_time(), end)) {}
    return unstep(next);
  }
#endif
  *next = st.last + st.pulse_ticks;
  return 1;
}

int stepper_busy(void) { return st.running || st.tail != st.head; }

void stepper_halt(void) {
  irqstatus_t f = irq_save();
  sched_disarm(CIB_TIMER_STEP);
  gpio_out_write(st.step, 0);
  st.pulse_high = 0;
  st.running = 0;
  st.tail = st.head;
  st.halted = 1;
  irq_restore(f);
}

int stepper_halted(void) { return st.halted; }
void stepper_resume(void) { st.halted = 0; }

int32_t stepper_position(void) { return st.position; }
void stepper_set_position(int32_t pos) { st.position = pos; }
uint32_t stepper_last_step_time(void) { return st.last; }
uint32_t stepper_last_interval(void) { return st.interval; }
int stepper_last_dir(void) { return st.dir_neg ? -1 : 1; }
uint32_t stepper_step_count(void) { return st.count; }

int stepper_take_underrun(void) {
  int u = st.underrun;
  st.underrun = 0;
  return u;
}
