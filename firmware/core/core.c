/* Main loop and interrupt glue (see core.h). */
#include "core.h"

#include "block.h"       /* block_poll */
#include "board/gpio.h"  /* gpio_edge_event */
#include "board/irq.h"   /* irq_wait, board_entropy */
#include "board/timer.h" /* timer_read_time */
#include "cib/codes.h"   /* CIB_OK */
#include "cib_status.h"  /* CIB_STATUS_STATE_* */
#include "clock.h"       /* clock_init */
#include "events.h"      /* events_init */
#include "homing.h"      /* homing_poll */
#include "link.h"        /* link_init, link_poll */
#include "motion.h"      /* motion_poll */
#include "safety.h"      /* safety_poll */
#include "scheduler.h"   /* sched_init, sched_arm, core_channel_event */
#include "stepper.h"     /* stepper_event */
#include "trigger.h"     /* trigger_poll */

#ifdef CIB_HAVE_SCURVE
#define SCURVE_OK 1
#else
#define SCURVE_OK 0
#endif

static struct {
  fw_config cfg;
  uint8_t configured;
  int64_t boot_id;
} core;

void core_init(void) {
  sched_init();
  clock_init();
  events_init();
  motion_init();
  trigger_init();
  homing_init();
  block_init();
  core.configured = 0;
  config_defaults(&core.cfg);
  core.boot_id = (int64_t)(board_entropy() & 0x7fffffffffffffffULL);
  safety_init();
  link_init();
  /* The main loop sleeps in irq_wait(): this tick bounds how long, so timeouts, settling and
   * status reports never wait for an unrelated interrupt. */
  sched_arm(CIB_TIMER_TICK, timer_read_time() + timer_from_us(CORE_TICK_US));
}

int core_configure(const fw_config *c, int32_t *detail) {
  int r = config_validate(c, SCURVE_OK, detail);
  if (r != CIB_OK) return r;
  core.cfg = *c;
  motion_configure(c);
  homing_configure(c);
  trigger_configure(c);
  block_configure(c);
  safety_configure(c);
  core.configured = 1;
  return CIB_OK;
}

int core_configured(void) { return core.configured; }
const fw_config *core_config(void) { return &core.cfg; }
int64_t core_boot_id(void) { return core.boot_id; }

int core_state(void) {
  int paused;
  if (safety_faulted() && !motion_busy()) return CIB_STATUS_STATE_FAULT;
  if (homing_active()) return CIB_STATUS_STATE_HOMING;
  if (block_active(&paused)) return paused ? CIB_STATUS_STATE_PAUSED : CIB_STATUS_STATE_BLOCK;
  if (motion_busy()) return safety_faulted() ? CIB_STATUS_STATE_STOPPING : CIB_STATUS_STATE_MOVING;
  return CIB_STATUS_STATE_IDLE;
}

void core_poll(void) {
  clock_now(); /* keeps the 64-bit extension current */
  link_poll();
  homing_poll();
  block_poll();
  trigger_poll();
  int r = motion_poll();
  if (r != CIB_OK) safety_shutdown(r, motion_position());
  safety_poll();
  link_flush_events();
}

void core_run(void) {
  for (;;) {
    core_poll();
    irq_wait();
  }
}

/* ---- interrupt glue: the scheduler and the port call these ---- */

int core_channel_event(uint8_t ch, uint32_t *next) {
  switch (ch) {
  case CIB_TIMER_STEP: return stepper_event(next);
  case CIB_TIMER_TRIGGER: return trigger_event(next);
  case CIB_TIMER_TICK:
    *next = timer_read_time() + timer_from_us(CORE_TICK_US);
    return 1;
  default: return 0;
  }
}

void gpio_edge_event(uint8_t pin, uint8_t level, uint32_t t) {
  switch (pin) {
  case CIB_PIN_HOME: homing_switch_edge(level, t); break;
  case CIB_PIN_FLASH_SYNC: trigger_flash_edge(level, t); break;
  case CIB_PIN_ESTOP: if (level) safety_estop_isr(); break;
  default: break;
  }
}
