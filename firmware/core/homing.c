/* Homing and the lost-steps check (see homing.h). */
#include "homing.h"

#include "board/gpio.h"  /* gpio_in_read */
#include "board/irq.h"   /* irq_save */
#include "board/timer.h" /* timer_from_us */
#include "cib/codes.h"   /* CIB_FAULT_HOME_* */
#include "clock.h"       /* clock_now, clock_extend */
#include "events.h"      /* events_push */
#include "motion.h"      /* motion_move_to, motion_stop */
#include "safety.h"      /* safety_fault_controlled */
#include "stepper.h"     /* stepper_position */

enum { H_IDLE = 0, H_FAST, H_FAST_STOP, H_RELEASE, H_RELEASE_STOP, H_BACKOFF, H_SLOW, H_SLOW_STOP, H_TO_ZERO };

struct sw_edge {
  uint8_t level;
  int8_t dir;       /* direction of the step output at the edge */
  uint32_t t;       /* ticks */
  int32_t pos;      /* step position at the edge (microsteps) */
};

static struct {
  /* configuration */
  int8_t dir;
  uint32_t fast, slow;
  int32_t backoff, offset, rev, threshold;
  uint64_t debounce_ticks;
  /* switch edges from the interrupt */
  struct sw_edge ring[HOMING_EDGE_RING];
  volatile uint8_t r_head, r_tail;
  struct gpio_in in;
  /* debouncing */
  uint8_t stable;           /* debounced level */
  uint8_t raw;              /* last raw level */
  uint64_t raw_t;           /* time of the last raw edge (ticks, 64-bit) */
  struct sw_edge first;     /* first edge of the transition in progress */
  uint8_t pending;          /* raw differs from stable: a transition is in progress */
  uint16_t bounces;         /* edges seen since the level was last stable */
  /* sequence */
  uint8_t state;
  uint8_t homed;
  uint8_t released;         /* the switch opened during the release move */
  uint8_t verify;           /* verify only: report the edge, keep the frame */
  int32_t latch_pos;        /* raw latched edge (microsteps) */
  int32_t check_diff;
  uint32_t checks;
} hm;

void homing_init(void) {
  hm.dir = 1;
  hm.fast = 1000;
  hm.slow = 100;
  hm.backoff = 100;
  hm.offset = 0;
  hm.rev = 1;
  hm.threshold = 1;
  hm.debounce_ticks = 0;
  hm.r_head = hm.r_tail = 0;
  hm.in = gpio_in_setup(CIB_PIN_HOME);
  hm.stable = hm.raw = gpio_in_read(hm.in);
  hm.raw_t = 0;
  hm.pending = 0;
  hm.bounces = 0;
  hm.state = H_IDLE;
  hm.homed = 0;
  hm.released = 0;
  hm.latch_pos = 0;
  hm.check_diff = 0;
  hm.checks = 0;
}

void homing_configure(const fw_config *c) {
  hm.dir = c->homing_direction;
  hm.fast = (uint32_t)c->homing_fast_speed;
  hm.slow = (uint32_t)c->homing_slow_speed;
  hm.backoff = c->homing_backoff;
  hm.offset = c->home_offset;
  hm.rev = config_rev_steps(c);
  hm.threshold = c->lost_steps_threshold;
  hm.debounce_ticks = timer_from_us((uint32_t)c->home_debounce_us);
  hm.homed = 0;
}

void homing_switch_edge(uint8_t level, uint32_t t) {
  uint8_t h = hm.r_head;
  if ((uint8_t)(h - hm.r_tail) >= HOMING_EDGE_RING) return; /* full: the debouncer sees it as chatter anyway */
  struct sw_edge *e = &hm.ring[h % HOMING_EDGE_RING];
  e->level = level;
  e->t = t;
  e->pos = stepper_position();
  e->dir = (int8_t)stepper_last_dir();
  hm.r_head = (uint8_t)(h + 1);
}

static void finish(int status) {
  struct core_event e;
  e.kind = EV_HOMING;
  e.u.homing.status = (int16_t)status;
  e.u.homing.switch_position = hm.latch_pos;
  e.u.homing.position = motion_position();
  events_push(&e);
  hm.state = H_IDLE;
  if (status == CIB_FAULT_LOST_STEPS) {
    hm.homed = 0;
    safety_fault_controlled(status, hm.check_diff);
  } else if (status != CIB_OK) {
    safety_fault_controlled(status, motion_position());
  }
}

/* Back off (against the homing direction) until the switch opens: at most a quarter revolution
 * plus the back-off distance, the widest switch cam this allows. */
static void start_release(void) {
  hm.released = 0;
  hm.state = H_RELEASE;
  motion_move_to(motion_position() - hm.dir * (hm.rev / 4 + hm.backoff), hm.fast, 0);
}

int homing_start(int verify_only) {
  if (hm.state != H_IDLE || motion_busy()) return CIB_ERR_BUSY;
  hm.verify = verify_only && hm.homed;
  if (!hm.verify) hm.homed = 0;
  hm.latch_pos = 0;
  hm.bounces = 0;
  if (hm.stable) {
    /* Already on the switch: skip the fast seek. */
    start_release();
    return CIB_OK;
  }
  int32_t range = (int32_t)(((int64_t)hm.rev * HOMING_SEEK_REV_NUM) / HOMING_SEEK_REV_DEN);
  hm.state = H_FAST;
  motion_move_to(motion_position() + hm.dir * range, hm.fast, 0);
  return CIB_OK;
}

void homing_abort(void) { hm.state = H_IDLE; }
int homing_active(void) { return hm.state != H_IDLE; }
int homing_homed(void) { return hm.homed; }
void homing_invalidate(void) { hm.homed = 0; }
int homing_switch_level(void) { return hm.stable; }
int32_t homing_last_check_diff(void) { return hm.check_diff; }
uint32_t homing_checks(void) { return hm.checks; }

/* Wrap a difference to [-rev/2, rev/2). */
static int32_t wrap_rev(int32_t d, int32_t rev) {
  d %= rev;
  if (d >= rev / 2) d -= rev;
  if (d < -rev / 2) d += rev;
  return d;
}

/* A debounced closing edge at e: the lost-steps check when homed. */
static void check_revolution(const struct sw_edge *e) {
  if (!hm.homed || hm.state != H_IDLE || e->dir != hm.dir) return;
  int32_t d = wrap_rev(e->pos - hm.offset, hm.rev);
  hm.check_diff = d;
  hm.checks++;
  if (d > hm.threshold || d < -hm.threshold) {
    hm.homed = 0;
    safety_fault_controlled(CIB_FAULT_LOST_STEPS, d);
  }
}

/* Debounce: consume raw edges, return 1 when the level became stable (sets *edge to the first
 * edge of the transition). */
static int debounce(uint64_t now, struct sw_edge *edge) {
  while (hm.r_tail != hm.r_head) {
    struct sw_edge e = hm.ring[hm.r_tail % HOMING_EDGE_RING];
    hm.r_tail = (uint8_t)(hm.r_tail + 1);
    if (e.level == hm.raw) continue;
    hm.raw = e.level;
    hm.raw_t = clock_extend(e.t);
    if (hm.raw != hm.stable && !hm.pending) {
      hm.pending = 1; /* keep the first edge of a bouncing transition: it is the repeatable one */
      hm.first = e;
    }
    hm.bounces++;
    /* The fast seek reacts to the very first closing edge: no time to wait for debouncing. */
    if (hm.state == H_FAST && e.level) {
      hm.state = H_FAST_STOP;
      motion_stop();
    }
  }
  if (hm.pending && now - hm.raw_t >= hm.debounce_ticks) {
    /* Quiet for the debounce time: either a real transition or a glitch that came back. */
    hm.pending = 0;
    hm.bounces = 0;
    if (hm.raw != hm.stable) {
      hm.stable = hm.raw;
      *edge = hm.first;
      return 1;
    }
  }
  if (hm.bounces >= HOMING_CHATTER_EDGES) {
    hm.bounces = 0;
    if (hm.state != H_IDLE) finish(CIB_FAULT_HOME_CHATTER);
  }
  return 0;
}

void homing_poll(void) {
  uint64_t now = clock_now();
  struct sw_edge edge;
  int changed = debounce(now, &edge);
  if (changed && edge.level) check_revolution(&edge);
  switch (hm.state) {
  case H_IDLE:
    break;
  case H_FAST:
    if (!motion_busy()) finish(CIB_FAULT_HOME_NOT_FOUND);
    break;
  case H_FAST_STOP:
    if (!motion_busy()) start_release();
    break;
  case H_RELEASE:
    if (changed && !edge.level) {
      /* Open: stop, then go on to back_off beyond the opening edge. */
      hm.latch_pos = edge.pos;
      hm.state = H_RELEASE_STOP;
      motion_stop();
    } else if (!motion_busy()) {
      finish(CIB_FAULT_HOME_NO_RELEASE);
    }
    break;
  case H_RELEASE_STOP:
    if (!motion_busy()) {
      hm.state = H_BACKOFF;
      motion_move_to(hm.latch_pos - hm.dir * hm.backoff, hm.fast, 0);
    }
    break;
  case H_BACKOFF:
    if (!motion_busy()) {
      if (hm.stable || hm.raw) { /* still closed after the whole back-off */
        finish(CIB_FAULT_HOME_NO_RELEASE);
        break;
      }
      hm.state = H_SLOW;
      motion_move_to(motion_position() + hm.dir * 2 * hm.backoff, hm.slow, 0);
    }
    break;
  case H_SLOW:
    if (changed && edge.level) {
      hm.latch_pos = edge.pos;
      hm.state = H_SLOW_STOP;
      motion_stop();
    } else if (!motion_busy()) {
      finish(CIB_FAULT_HOME_NOT_FOUND);
    }
    break;
  case H_SLOW_STOP:
    if (!motion_busy() && hm.verify) {
      /* Verify only: the edge against where it should be, as the per-revolution check does. */
      int32_t d = wrap_rev(hm.latch_pos - hm.offset, hm.rev);
      hm.check_diff = d;
      hm.checks++;
      hm.state = H_IDLE;
      if (d > hm.threshold || d < -hm.threshold) {
        finish(CIB_FAULT_LOST_STEPS); /* reports the edge; the fault below carries the difference */
        break;
      }
      finish(CIB_OK);
    } else if (!motion_busy()) {
      /* Re-zero: the latched edge is home_offset in the bar frame; then go to bar zero. */
      motion_set_position(motion_position() - hm.latch_pos + hm.offset);
      hm.state = H_TO_ZERO;
      motion_move_to(0, hm.fast, 1);
    }
    break;
  case H_TO_ZERO:
    if (!motion_busy()) {
      hm.homed = 1;
      finish(CIB_OK);
    }
    break;
  }
}
