/* Command handlers (see commands.h). Decoding uses the lcm-gen C code of the proto/ .lcm files; every link
 * type is fixed-size, so decoding never allocates. */
#include "commands.h"

#include "block.h"   /* block_start, block_shoot, block_control */
#include "cib/codes.h"
#include "cib_clear_fault.h"
#include "cib_configure.h"
#include "cib_controlled_stop.h"
#include "cib_emergency_stop.h"
#include "cib_exposure_done.h"
#include "cib_home.h"
#include "cib_move.h"
#include "cib_program_control.h"
#include "cib_run_block.h"
#include "cib_shoot.h"
#include "core.h"    /* core_configure */
#include "homing.h"  /* homing_start */
#include "link.h"    /* link_status_now */
#include "motion.h"  /* motion_move_to, motion_stop */
#include "safety.h"  /* safety_shutdown, safety_clear */
#include "trigger.h" /* trigger_busy */

/* Busy: anything moving or sequencing. */
static int busy(void) { return motion_busy() || homing_active() || block_active(0) || trigger_busy(); }

/* The common preconditions of motion commands. */
static int may_move(void) {
  if (!core_configured()) return CIB_ERR_NOT_CONFIGURED;
  if (safety_faulted()) return CIB_ERR_FAULT_LATCHED;
  if (busy()) return CIB_ERR_BUSY;
  return CIB_OK;
}

#define DECODE(type, var)                                                      \
  type var;                                                                    \
  if (type##_decode(f->payload, 0, f->len, &var) < 0) return CIB_ERR_DECODE

static int do_configure(const struct cib_frame *f, int32_t *detail) {
  DECODE(cib_configure, m);
  if (busy()) return CIB_ERR_BUSY;
  return core_configure(&m, detail); /* the message is the configuration (config.h) */
}

static int do_home(const struct cib_frame *f, int32_t *detail) {
  DECODE(cib_home, m);
  (void)detail;
  int r = may_move();
  if (r != CIB_OK) return r;
  return homing_start(m.verify_only);
}

static int do_move(const struct cib_frame *f, int32_t *detail) {
  DECODE(cib_move, m);
  int r = may_move();
  if (r != CIB_OK) return r;
  int64_t target = m.relative ? (int64_t)motion_position() + m.target : m.target;
  if (target > 0x3fffffff || target < -0x3fffffff) {
    *detail = m.target;
    return CIB_ERR_BAD_ARGUMENT;
  }
  return motion_move_to((int32_t)target, 0, 1);
}

static int do_run_block(const struct cib_frame *f, int32_t *detail) {
  DECODE(cib_run_block, m);
  int r = may_move();
  if (r != CIB_OK) return r;
  if (!homing_homed()) return CIB_ERR_NOT_HOMED;
  struct block_request q;
  q.block = m.block;
  q.first_stop = m.first_stop;
  q.n_stops = m.n_stops;
  q.first_position = m.first_position;
  q.spacing = m.spacing;
  q.direction = m.direction;
  q.settle_us = m.settle_us;
  q.trigger = m.trigger;
  q.n_positions = m.n_positions;
  int i;
  for (i = 0; i < BLOCK_MAX_POSITIONS; i++) q.positions[i] = m.positions[i];
  return block_start(&q, detail);
}

static int do_shoot(const struct cib_frame *f, int32_t *detail) {
  DECODE(cib_shoot, m);
  (void)detail;
  int r = may_move();
  if (r != CIB_OK) return r;
  if (m.move && !homing_homed()) return CIB_ERR_NOT_HOMED;
  return block_shoot(m.block, m.stop, m.move, m.position, m.trigger);
}

static int do_exposure_done(const struct cib_frame *f, int32_t *detail) {
  DECODE(cib_exposure_done, m);
  return block_exposure_done(m.block, m.stop, detail);
}

static int do_program_control(const struct cib_frame *f, int32_t *detail) {
  DECODE(cib_program_control, m);
  if (m.action < CIB_PROGRAM_CONTROL_PAUSE || m.action > CIB_PROGRAM_CONTROL_ABORT) {
    *detail = m.action;
    return CIB_ERR_BAD_ARGUMENT;
  }
  return block_control(m.action);
}

static int do_controlled_stop(const struct cib_frame *f, int32_t *detail) {
  DECODE(cib_controlled_stop, m);
  (void)detail;
  (void)m; /* deceleration: the configured ramp is always used (see docs/firmware.md) */
  motion_stop();
  homing_abort();
  block_abort(CIB_OK);
  return CIB_OK;
}

static int do_emergency_stop(const struct cib_frame *f, int32_t *detail) {
  DECODE(cib_emergency_stop, m);
  (void)detail;
  safety_shutdown(CIB_FAULT_ESTOP_COMMAND, m.source);
  return CIB_OK;
}

static int do_clear_fault(const struct cib_frame *f, int32_t *detail) {
  DECODE(cib_clear_fault, m);
  (void)detail;
  if (motion_busy()) return CIB_ERR_BUSY;
  safety_clear((uint32_t)m.mask);
  return CIB_OK;
}

/* One entry per command type; the frame library matches the fingerprint. */
struct ctx { int32_t *detail; };
#define HANDLER(name)                                                          \
  static int h_##name(void *c, const struct cib_frame *f) {                    \
    return do_##name(f, ((struct ctx *)c)->detail);                            \
  }
HANDLER(configure)
HANDLER(home)
HANDLER(move)
HANDLER(run_block)
HANDLER(shoot)
HANDLER(program_control)
HANDLER(controlled_stop)
HANDLER(emergency_stop)
HANDLER(clear_fault)
HANDLER(exposure_done)

/* Filled once (lcm-gen computes fingerprints at run time); static keeps it off the stack. */
static struct cib_dispatch_entry table[10];

__attribute__((noinline)) static void fill_table(void) {
  const struct cib_dispatch_entry t[] = {
    {__cib_configure_get_hash(), h_configure},
    {__cib_home_get_hash(), h_home},
    {__cib_move_get_hash(), h_move},
    {__cib_run_block_get_hash(), h_run_block},
    {__cib_shoot_get_hash(), h_shoot},
    {__cib_program_control_get_hash(), h_program_control},
    {__cib_controlled_stop_get_hash(), h_controlled_stop},
    {__cib_emergency_stop_get_hash(), h_emergency_stop},
    {__cib_clear_fault_get_hash(), h_clear_fault},
    {__cib_exposure_done_get_hash(), h_exposure_done},
  };
  unsigned i;
  for (i = 0; i < sizeof t / sizeof t[0]; i++) table[i] = t[i];
}

int commands_execute(const struct cib_frame *f, int32_t *detail) {
  if (table[0].handler == 0) fill_table();
  struct ctx c;
  *detail = 0;
  c.detail = detail;
  int r = cib_dispatch(table, sizeof table / sizeof table[0], &c, f);
  link_status_now();
  return r;
}

int commands_is_estop(const struct cib_frame *f) {
  return cib_frame_fingerprint(f) == __cib_emergency_stop_get_hash();
}
