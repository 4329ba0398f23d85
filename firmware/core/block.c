/* Block program (see block.h). A state machine advanced by block_poll() in the main loop. */
#include "block.h"

#include "board/timer.h" /* timer_from_us */
#include "cib/codes.h"   /* CIB_ERR_BLOCK_PLAN */
#include "cib_block_event.h"     /* CIB_BLOCK_EVENT_* (event kinds) */
#include "cib_program_control.h" /* CIB_PROGRAM_CONTROL_* (actions) */
#include "cib_run_block.h"       /* CIB_RUN_BLOCK_TRIGGER_* */
#include "clock.h"       /* clock_now */
#include "events.h"      /* events_push */
#include "motion.h"      /* motion_move_to, motion_busy, motion_stop */
#include "trigger.h"     /* trigger_start, trigger_busy */

enum { B_IDLE = 0, B_MOVE, B_SETTLE, B_TRIGGER, B_WAIT_HOST, B_PAUSED, B_STOPPING };
/* B_SETTLE: the trigger (if any) is already armed for the end of settling; the main loop only
 * reports STOP_REACHED when it sees that time pass. B_WAIT_HOST (trigger = TRIGGER_HOST): settled,
 * STOP_REACHED reported, waiting for the host's exposure_done; then as B_TRIGGER with nothing armed. */

static struct {
  struct block_request req;
  uint8_t state;
  uint8_t single;            /* host-paced single stop: no block-level events */
  uint8_t pause_requested;
  int16_t stop;              /* current stop index */
  int16_t end_stop;          /* one past the last stop */
  int16_t abort_code;
  uint64_t settle_end;       /* ticks */
  uint8_t armed;             /* trigger armed for settle_end */
  uint32_t settle_ticks;     /* configured settle time */
  int32_t rev;               /* microsteps per bar revolution */
} bk;

static void emit(int8_t kind, int16_t stop, int16_t status) {
  /* A single stop reports nothing of its own, except the STOP_REACHED a host-triggered one waits at. */
  if (bk.single && !(kind == CIB_BLOCK_EVENT_STOP_REACHED && bk.req.trigger == CIB_RUN_BLOCK_TRIGGER_HOST)) return;
  struct core_event e;
  e.kind = EV_BLOCK;
  e.u.block.block = bk.req.block;
  e.u.block.stop = stop;
  e.u.block.kind = kind;
  e.u.block.status = status;
  events_push(&e);
}

void block_init(void) {
  bk.state = B_IDLE;
  bk.single = 0;
  bk.pause_requested = 0;
  bk.stop = -1;
  bk.end_stop = 0;
  bk.abort_code = CIB_OK;
  bk.settle_ticks = 0;
  bk.rev = 1;
  bk.req.block = -1;
}

void block_configure(const fw_config *c) {
  bk.settle_ticks = timer_from_us((uint32_t)c->settle_us);
  bk.rev = config_rev_steps(c);
}

int32_t block_stop_position(const struct block_request *r, int32_t rev_steps, int16_t k) {
  if (r->n_positions > 0) return r->positions[k];
  if (r->spacing == 0)
    /* Equal division of one revolution: round(k * rev / n), no accumulated rounding error. */
    return r->first_position + r->direction * (int32_t)(((int64_t)k * rev_steps * 2 + r->n_stops) / (2 * r->n_stops));
  return r->first_position + r->direction * (int32_t)((int64_t)k * r->spacing);
}

static int16_t reported_stop(void);

/* Arm the camera for the end of settling (timer-exact: no main-loop latency on the shutter). */
static void arm_trigger(void) {
  bk.armed = 0;
  if (bk.req.trigger == CIB_RUN_BLOCK_TRIGGER_LINE && trigger_start_at(bk.req.block, reported_stop(), (uint32_t)bk.settle_end) == CIB_OK)
    bk.armed = 1;
}

static void begin_stop(void) {
  int32_t target = block_stop_position(&bk.req, bk.rev, bk.stop);
  motion_move_to(target, 0, 1);
  bk.state = B_MOVE;
}

int block_start(const struct block_request *r, int32_t *detail) {
  *detail = 0;
  if (bk.state != B_IDLE || motion_busy()) return CIB_ERR_BUSY;
  int n = r->n_positions > 0 ? r->n_positions : r->n_stops;
  if (r->n_positions < 0 || r->n_positions > BLOCK_MAX_POSITIONS) { *detail = r->n_positions; return CIB_ERR_BLOCK_PLAN; }
  if (n < 1 || n > BLOCK_MAX_STOPS) { *detail = n; return CIB_ERR_BLOCK_PLAN; }
  if (r->first_stop < 0 || r->first_stop >= n) { *detail = r->first_stop; return CIB_ERR_BLOCK_PLAN; }
  if (r->direction != 1 && r->direction != -1) { *detail = r->direction; return CIB_ERR_BLOCK_PLAN; }
  if (r->spacing < 0 || (int64_t)r->spacing * n > 100LL * bk.rev) { *detail = r->spacing; return CIB_ERR_BLOCK_PLAN; }
  if (r->settle_us < -1 || r->settle_us > CFG_MAX_US) { *detail = r->settle_us; return CIB_ERR_BLOCK_PLAN; }
  if (r->trigger < CIB_RUN_BLOCK_TRIGGER_NONE || r->trigger > CIB_RUN_BLOCK_TRIGGER_HOST) { *detail = r->trigger; return CIB_ERR_BLOCK_PLAN; }
  bk.req = *r;
  if (bk.req.n_positions > 0) bk.req.n_stops = bk.req.n_positions;
  bk.single = 0;
  bk.pause_requested = 0;
  bk.abort_code = CIB_OK;
  bk.stop = r->first_stop;
  bk.end_stop = (int16_t)n;
  emit(CIB_BLOCK_EVENT_STARTED, -1, CIB_OK);
  begin_stop();
  return CIB_OK;
}

int block_shoot(int16_t block, int16_t stop, int move, int32_t position, int8_t trigger) {
  if (trigger != 0 && trigger != CIB_RUN_BLOCK_TRIGGER_LINE && trigger != CIB_RUN_BLOCK_TRIGGER_HOST) return CIB_ERR_BAD_ARGUMENT;
  if (bk.state != B_IDLE || motion_busy()) return CIB_ERR_BUSY;
  bk.req.block = block;
  bk.req.n_positions = 1;
  bk.req.n_stops = 1;
  bk.req.positions[0] = position;
  bk.req.settle_us = move ? -1 : 0;
  bk.req.trigger = trigger == CIB_RUN_BLOCK_TRIGGER_HOST ? CIB_RUN_BLOCK_TRIGGER_HOST : CIB_RUN_BLOCK_TRIGGER_LINE;
  bk.single = 1;
  bk.pause_requested = 0;
  bk.stop = 0;
  bk.end_stop = 1;
  if (move) {
    begin_stop();
  }
  /* Report the caller's stop index in the trigger event. */
  bk.stop = 0;
  bk.req.first_stop = stop; /* reused as the reported index for single stops */
  if (!move) {
    bk.settle_end = clock_now();
    bk.state = B_SETTLE;
    arm_trigger();
  }
  return CIB_OK;
}

/* Stop index to report (single stops report the host's index). */
static int16_t reported_stop(void) { return bk.single ? bk.req.first_stop : bk.stop; }

int block_exposure_done(int16_t block, int16_t stop, int32_t *detail) {
  *detail = 0;
  if (bk.state != B_WAIT_HOST) return CIB_ERR_NOT_RUNNING;
  if (block != bk.req.block || stop != reported_stop()) {
    *detail = reported_stop();
    return CIB_ERR_BAD_ARGUMENT;
  }
  bk.state = B_TRIGGER; /* nothing armed: block_poll moves on at once */
  return CIB_OK;
}

int block_control(int action) {
  if (bk.state == B_IDLE || bk.single || bk.state == B_STOPPING) return CIB_ERR_NOT_RUNNING;
  switch (action) {
  case CIB_PROGRAM_CONTROL_PAUSE:
    bk.pause_requested = 1;
    return CIB_OK;
  case CIB_PROGRAM_CONTROL_RESUME:
    bk.pause_requested = 0;
    if (bk.state == B_PAUSED) {
      emit(CIB_BLOCK_EVENT_RESUMED, bk.stop, CIB_OK);
      begin_stop();
    }
    return CIB_OK;
  case CIB_PROGRAM_CONTROL_ABORT:
    block_abort(CIB_OK);
    return CIB_OK;
  default:
    return CIB_ERR_BAD_ARGUMENT;
  }
}

void block_abort(int code) {
  if (bk.state == B_IDLE) return;
  motion_stop();
  trigger_abort();
  bk.abort_code = (int16_t)code;
  bk.state = B_STOPPING;
}

int block_active(int *paused) {
  if (paused) *paused = bk.state == B_PAUSED;
  return bk.state != B_IDLE;
}

int16_t block_current(int16_t *stop) {
  if (bk.state == B_IDLE) {
    *stop = -1;
    return -1;
  }
  *stop = reported_stop();
  return bk.req.block;
}

void block_poll(void) {
  switch (bk.state) {
  case B_IDLE:
  case B_PAUSED:
  case B_WAIT_HOST:
    break;
  case B_MOVE:
    if (!motion_busy()) {
      uint32_t settle = bk.req.settle_us >= 0 ? timer_from_us((uint32_t)bk.req.settle_us) : bk.settle_ticks;
      bk.settle_end = clock_now() + settle;
      bk.state = B_SETTLE;
      arm_trigger();
    }
    break;
  case B_SETTLE:
    if (clock_now() >= bk.settle_end) {
      emit(CIB_BLOCK_EVENT_STOP_REACHED, reported_stop(), CIB_OK);
      /* wait for the armed trigger (nothing to wait for without one), or for the host */
      bk.state = bk.req.trigger == CIB_RUN_BLOCK_TRIGGER_HOST ? B_WAIT_HOST : B_TRIGGER;
    }
    break;
  case B_TRIGGER:
    if (trigger_busy()) break;
    bk.stop++;
    if (bk.stop >= bk.end_stop) {
      emit(CIB_BLOCK_EVENT_FINISHED, -1, CIB_OK);
      bk.state = B_IDLE;
      bk.single = 0;
    } else if (bk.pause_requested) {
      emit(CIB_BLOCK_EVENT_PAUSED, bk.stop, CIB_OK);
      bk.state = B_PAUSED;
    } else {
      begin_stop();
    }
    break;
  case B_STOPPING:
    if (!motion_busy()) {
      emit(CIB_BLOCK_EVENT_ABORTED, reported_stop(), bk.abort_code);
      bk.state = B_IDLE;
      bk.single = 0;
    }
    break;
  }
}
