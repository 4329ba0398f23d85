/* Safety and the one shutdown path (see safety.h). */
#include "safety.h"

#include "board/gpio.h"  /* gpio_in_read, gpio_out_write */
#include "board/irq.h"   /* watchdog_kick, board_reset_was_watchdog */
#include "board/timer.h" /* timer_from_us */
#include "block.h"       /* block_abort */
#include "cib/codes.h"   /* CIB_FAULT_* */
#include "clock.h"       /* clock_now */
#include "events.h"      /* events_push */
#include "homing.h"      /* homing_abort, homing_invalidate */
#include "motion.h"      /* motion_halt, motion_stop, motion_enable_driver */
#include "stepper.h"     /* stepper_halt */
#include "trigger.h"     /* trigger_abort */

static struct {
  uint32_t faults;            /* latched bits */
  uint64_t hb_timeout;        /* ticks, 0 = off */
  uint64_t hb_last;           /* last heartbeat or configure (ticks) */
  uint64_t idle_timeout;      /* ticks, 0 = never */
  uint64_t busy_last;         /* last time the axis was moving (ticks) */
  volatile uint8_t estop_isr; /* the e-stop interrupt fired */
  struct gpio_in estop, drv_fault;
} sf;

static void latch(int code, int32_t detail) {
  int bit = code - CIB_FAULT_BASE;
  if (bit < 0 || bit >= CIB_FAULT_BITS) {
    detail = code;
    bit = CIB_FAULT_INTERNAL - CIB_FAULT_BASE;
    code = CIB_FAULT_INTERNAL;
  }
  uint32_t mask = (uint32_t)1 << bit;
  if (sf.faults & mask) return; /* already latched: one event per fault */
  sf.faults |= mask;
  struct core_event e;
  e.kind = EV_FAULT;
  e.u.fault.code = (int16_t)code;
  e.u.fault.detail = detail;
  e.u.fault.position = motion_position();
  events_push(&e);
}

void safety_init(void) {
  sf.faults = 0;
  sf.hb_timeout = 0;
  sf.idle_timeout = 0;
  sf.hb_last = sf.busy_last = clock_now();
  sf.estop_isr = 0;
  sf.estop = gpio_in_setup(CIB_PIN_ESTOP);
  sf.drv_fault = gpio_in_setup(CIB_PIN_DRIVER_FAULT);
  if (board_reset_was_watchdog()) latch(CIB_FAULT_WATCHDOG, 0);
  watchdog_init(SAFETY_WATCHDOG_MS);
}

void safety_configure(const fw_config *c) {
  sf.hb_timeout = timer_from_us((uint32_t)c->heartbeat_timeout_us);
  sf.idle_timeout = timer_from_us((uint32_t)c->motor_idle_timeout_us);
  sf.hb_last = clock_now();
}

void safety_shutdown(int code, int32_t detail) {
  /* Every output to its safe state first, then bookkeeping. */
  motion_halt();
  motion_enable_driver(0);
  trigger_abort();
  homing_abort();
  homing_invalidate();
  block_abort(code);
  latch(code, detail);
}

void safety_fault_controlled(int code, int32_t detail) {
  motion_stop();
  homing_abort();
  homing_invalidate();
  block_abort(code);
  latch(code, detail);
}

uint32_t safety_faults(void) { return sf.faults; }
int safety_faulted(void) { return sf.faults != 0; }

void safety_clear(uint32_t mask) {
  sf.faults &= ~mask;
  sf.hb_last = clock_now();
  if (gpio_in_read(sf.estop)) latch(CIB_FAULT_ESTOP_INPUT, 0);
  if (gpio_in_read(sf.drv_fault)) latch(CIB_FAULT_DRIVER, 0);
}

void safety_heartbeat(void) { sf.hb_last = clock_now(); }

void safety_estop_isr(void) {
  /* In the interrupt: no steps after this instant, driver off. The rest in safety_poll. */
  stepper_halt();
  motion_enable_driver(0);
  sf.estop_isr = 1;
}

void safety_poll(void) {
  uint64_t now = clock_now();
  watchdog_kick();
  if (sf.estop_isr || gpio_in_read(sf.estop)) {
    sf.estop_isr = 0;
    if (!(sf.faults & (1u << (CIB_FAULT_ESTOP_INPUT - CIB_FAULT_BASE))) || motion_busy())
      safety_shutdown(CIB_FAULT_ESTOP_INPUT, 0);
  }
  if (gpio_in_read(sf.drv_fault) && !(sf.faults & (1u << (CIB_FAULT_DRIVER - CIB_FAULT_BASE))))
    safety_shutdown(CIB_FAULT_DRIVER, 0);
  if (sf.hb_timeout && now - sf.hb_last > sf.hb_timeout) {
    sf.hb_last = now; /* once per timeout */
    safety_fault_controlled(CIB_FAULT_HEARTBEAT, 0);
  }
  if (motion_busy() || homing_active() || block_active(0)) {
    sf.busy_last = now;
  } else if (sf.idle_timeout && motion_driver_enabled() && now - sf.busy_last > sf.idle_timeout) {
    motion_enable_driver(0);
  }
}
