/* Move queue and step generator (see motion.h). */
#include "motion.h"

#include "board/gpio.h"  /* gpio_out_write */
#include "board/timer.h" /* CIB_TIMER_HZ */
#include "cib/codes.h"   /* CIB_OK, CIB_ERR_QUEUE_FULL */
#include "planner.h"     /* plan_trapezoid, plan_trap_time */
#include "stepper.h"     /* stepper_push, stepper_kick */

enum { MV_TRAP = 0, MV_SCURVE = 1 };

/* One rest-to-rest move (or the tail of one, after a controlled stop). */
struct mv {
  uint8_t kind;         /* MV_TRAP / MV_SCURVE */
  int8_t dir;           /* +1 / -1 */
  int32_t start;        /* position at the start (microsteps) */
  uint32_t steps;       /* steps of this move */
  uint32_t i0;          /* profile index of the move's first step - 1 (non-zero for stop tails) */
  uint64_t t0_fp;       /* profile time at i0 (ticks, PLAN_FRAC fixed point) */
  struct plan_trap trap;
#ifdef CIB_HAVE_SCURVE
  struct plan_scurve sc;
  double t_last;        /* profile time of the last generated step (s) */
#endif
};

static struct {
  struct mv q[MOTION_QUEUE];
  uint8_t head, n;          /* queue: index of the current move, number of moves */
  uint32_t done;            /* steps of the current move generated so far */
  uint64_t last_tick;       /* rounded time of the last generated step in the current move (ticks) */
  struct plan_cruise cruise; /* accumulator of the cruise ... */
  uint32_t cruise_i;        /* ... valid for this profile index (0 = not started) */
  int32_t planned_end;      /* position after every queued move */
  int8_t last_dir;          /* direction of the last queued move */
  uint32_t v_max, accel, jerk;
  int32_t backlash;
  int8_t approach;
  uint8_t enabled;
  struct gpio_out en;
} mo;

void motion_init(void) {
  mo.head = mo.n = 0;
  mo.done = 0;
  mo.last_tick = 0;
  mo.cruise_i = 0;
  mo.planned_end = 0;
  mo.last_dir = 0;
  mo.v_max = 1000;
  mo.accel = 1000;
  mo.jerk = 0;
  mo.backlash = 0;
  mo.approach = 1;
  mo.enabled = 0;
  mo.en = gpio_out_setup(CIB_PIN_ENABLE, 0);
  stepper_init();
}

void motion_configure(const fw_config *c) {
  mo.v_max = (uint32_t)c->max_speed;
  mo.accel = (uint32_t)c->acceleration;
  mo.jerk = (uint32_t)c->jerk;
  mo.backlash = c->backlash_takeup;
  mo.approach = c->approach_direction;
  /* ns -> ticks, rounded up so the pulse is never shorter than configured. */
  uint64_t ticks = ((uint64_t)c->step_pulse_ns * CIB_TIMER_HZ + 999999999u) / 1000000000u;
  stepper_set_pulse((uint32_t)ticks);
}

void motion_enable_driver(int on) {
  mo.enabled = on ? 1 : 0;
  gpio_out_write(mo.en, mo.enabled);
}

int motion_driver_enabled(void) { return mo.enabled; }

/* Queue one straight move from the planned end to target. */
static int queue_leg(int32_t target, uint32_t speed) {
  int32_t d = target - mo.planned_end;
  if (d == 0) return CIB_OK;
  if (mo.n >= MOTION_QUEUE) return CIB_ERR_QUEUE_FULL;
  struct mv *m = &mo.q[(mo.head + mo.n) % MOTION_QUEUE];
  m->dir = d > 0 ? 1 : -1;
  m->start = mo.planned_end;
  m->steps = (uint32_t)(d > 0 ? d : -d);
  m->i0 = 0;
  m->t0_fp = 0;
  m->kind = MV_TRAP;
#ifdef CIB_HAVE_SCURVE
  if (mo.jerk > 0) {
    m->kind = MV_SCURVE;
    plan_scurve(&m->sc, m->steps, speed, mo.accel, mo.jerk);
    m->t_last = 0;
  }
#endif
  plan_trapezoid(&m->trap, m->steps, speed, mo.accel);
  mo.n++;
  mo.planned_end = target;
  mo.last_dir = m->dir;
  return CIB_OK;
}

int motion_move_to(int32_t target, uint32_t speed, int approach) {
  if (speed == 0 || speed > mo.v_max) speed = mo.v_max;
  if (mo.n + 2 > MOTION_QUEUE) return CIB_ERR_QUEUE_FULL;
  if (!mo.enabled) motion_enable_driver(1);
  int32_t d = target - mo.planned_end;
  if (approach && mo.backlash > 0 && (d * mo.approach < 0 || (mo.last_dir != 0 && mo.last_dir != mo.approach))) {
    /* Overshoot so that the last leg runs backlash_takeup microsteps in the approach direction. */
    int r = queue_leg(target - mo.approach * mo.backlash, speed);
    if (r != CIB_OK) return r;
  }
  return queue_leg(target, speed);
}

/* Profile time of profile index i of move m (ticks, PLAN_FRAC fixed point). */
static uint64_t move_time(struct mv *m, uint32_t i) {
  if (m->kind == MV_TRAP && plan_trap_in_cruise(&m->trap, i)) {
    /* Cruise: one addition per step (the same value as plan_trap_time). */
    if (mo.cruise_i != 0 && mo.cruise_i + 1 == i) {
      plan_cruise_next(&mo.cruise);
    } else {
      plan_cruise_start(&m->trap, i, &mo.cruise);
    }
    mo.cruise_i = i;
    return plan_cruise_fp(&mo.cruise);
  }
#ifdef CIB_HAVE_SCURVE
  if (m->kind == MV_SCURVE) {
    m->t_last = plan_scurve_time(&m->sc, (double)i, m->t_last);
    return (uint64_t)(m->t_last * (double)CIB_TIMER_HZ * (double)(1u << PLAN_FRAC) + 0.5);
  }
#endif
  return plan_trap_time(&m->trap, i);
}

static void pop_move(void) {
  mo.cruise_i = 0;
  mo.head = (uint8_t)((mo.head + 1) % MOTION_QUEUE);
  mo.n--;
  mo.done = 0;
  mo.last_tick = 0;
}

int motion_poll(void) {
  int result = CIB_OK;
  if (stepper_halted()) return CIB_OK; /* halted from an interrupt: safety_poll will clean up */
  if (stepper_take_underrun()) result = CIB_FAULT_STEP_UNDERRUN;
  /* The ring ran dry in the middle of a move: the planner did not keep up. */
  if (mo.n && mo.done > 0 && mo.done < mo.q[mo.head].steps && !stepper_busy()) result = CIB_FAULT_STEP_UNDERRUN;
  while (mo.n && stepper_space() > 0) {
    struct mv *m = &mo.q[mo.head];
    if (mo.done >= m->steps) {
      pop_move();
      continue;
    }
    uint32_t k = mo.done + 1;
    uint64_t t_fp = move_time(m, m->i0 + k) - m->t0_fp;
    uint64_t tick = (t_fp + (1u << (PLAN_FRAC - 1))) >> PLAN_FRAC;
    uint64_t interval = tick - mo.last_tick;
    if (interval < 1) interval = 1;
    if (interval > STEPPER_INTERVAL_MASK) interval = STEPPER_INTERVAL_MASK;
    stepper_push((uint32_t)interval | (m->dir < 0 ? STEPPER_DIR_NEG : 0));
    mo.last_tick = tick;
    mo.done = k;
  }
  if (mo.n && mo.done >= mo.q[mo.head].steps) pop_move();
  stepper_kick();
  return result;
}

void motion_stop(void) {
  mo.cruise_i = 0;
  if (!mo.n) return;
  /* Keep only the current move. */
  mo.n = 1;
  struct mv *m = &mo.q[mo.head];
  if (mo.done == 0) {
    /* Not started: nothing to decelerate. */
    mo.n = 0;
    mo.planned_end = m->start;
  } else {
    uint32_t i = m->i0 + mo.done; /* profile index of the last generated step */
#ifdef CIB_HAVE_SCURVE
    if (m->kind == MV_SCURVE) {
      uint32_t d = plan_scurve_stop(&m->sc, m->t_last, mo.accel, &m->trap);
      if (d) {
        /* The tail is a move of its own starting at the last generated step: profile indices
         * d+1 .. 2d, times counted from T(d); intervals stay relative to that last step. */
        m->kind = MV_TRAP;
        m->start += m->dir * (int32_t)mo.done;
        m->steps = d;
        m->i0 = d;
        m->t0_fp = plan_trap_time(&m->trap, d);
        mo.done = 0;
        mo.last_tick = 0;
      }
    } else
#endif
    {
      plan_trap_stop(&m->trap, i);
      m->steps = m->trap.n - m->i0;
    }
    mo.planned_end = m->start + m->dir * (int32_t)m->steps;
  }
  mo.last_dir = mo.n ? mo.q[mo.head].dir : mo.last_dir;
}

void motion_halt(void) {
  stepper_halt();
  stepper_resume(); /* the queue is dropped below: later moves may step again */
  mo.n = 0;
  mo.done = 0;
  mo.last_tick = 0;
  mo.planned_end = stepper_position();
  mo.last_dir = 0;
}

int motion_busy(void) { return mo.n || stepper_busy(); }

int32_t motion_position(void) { return stepper_position(); }

void motion_set_position(int32_t pos) {
  stepper_set_position(pos);
  mo.planned_end = pos;
}

int32_t motion_velocity(void) {
  if (!stepper_busy() || stepper_last_interval() == 0) return 0;
  return (int32_t)(CIB_TIMER_HZ / stepper_last_interval()) * stepper_last_dir();
}

int motion_direction(void) {
  if (!motion_busy()) return 0;
  if (mo.n) return mo.q[mo.head].dir;
  return stepper_last_dir();
}
