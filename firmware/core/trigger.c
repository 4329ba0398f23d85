/* Camera trigger sequencing (see trigger.h). The timer handler only writes lines and records
 * times; decisions (timeouts, retries, events) are taken in the main loop. */
#include "trigger.h"

#include "board/gpio.h"  /* gpio_out_write */
#include "board/irq.h"   /* irq_save */
#include "board/timer.h" /* timer_read_time */
#include "cib/codes.h"   /* CIB_FAULT_EXPOSURE_* */
#include "clock.h"       /* clock_extend, clock_ticks_to_us */
#include "events.h"      /* events_push */
#include "scheduler.h"   /* sched_arm */
#include "stepper.h"     /* stepper_position */

/* Line sequence, advanced by the timer handler. */
enum { L_IDLE = 0, L_FOCUS, L_SHUTTER, L_DONE };
/* Stop sequence, advanced by the main loop. */
enum { S_IDLE = 0, S_PULSE, S_FEEDBACK };

static struct {
  /* configuration (ticks) */
  uint32_t pulse, lead, min_interval, timeout;
  uint8_t retries, use_focus, feedback;
  struct gpio_out focus, shutter;
  /* line sequence (interrupt) */
  volatile uint8_t line;
  uint32_t t_shutter_on;      /* wake time of the shutter edge (ticks) */
  uint32_t t_release;         /* wake time of the release (ticks) */
  volatile uint32_t shutter_time; /* measured time of the shutter edge (ticks) */
  volatile int32_t shutter_pos;   /* position at the shutter edge */
  uint8_t have_last;
  uint32_t last_shutter;      /* previous shutter edge (ticks), for the minimum interval */
  uint32_t start_time;        /* when the current attempt was requested (ticks) */
  /* flash sync (interrupt) */
  volatile uint8_t armed;     /* accept flash-sync edges */
  volatile uint32_t exp_start, exp_end;
  volatile uint8_t have_start, have_end;
  struct gpio_in flash;
  /* stop sequence */
  uint8_t state;
  int16_t block, stop;
  int8_t attempt;
  int result;
} tg;

void trigger_init(void) {
  sched_disarm(CIB_TIMER_TRIGGER);
  tg.pulse = timer_from_us(100000);
  tg.lead = 0;
  tg.min_interval = 0;
  tg.timeout = 0;
  tg.retries = 0;
  tg.use_focus = 0;
  tg.feedback = 0;
  tg.focus = gpio_out_setup(CIB_PIN_FOCUS, 0);
  tg.shutter = gpio_out_setup(CIB_PIN_SHUTTER, 0);
  tg.flash = gpio_in_setup(CIB_PIN_FLASH_SYNC);
  tg.line = L_IDLE;
  tg.have_last = 0;
  tg.last_shutter = tg.start_time = tg.shutter_time = 0;
  tg.armed = tg.have_start = tg.have_end = 0;
  tg.state = S_IDLE;
  tg.result = CIB_OK;
}

void trigger_configure(const fw_config *c) {
  tg.pulse = timer_from_us((uint32_t)c->trigger_pulse_us);
  tg.lead = timer_from_us((uint32_t)c->focus_lead_us);
  tg.use_focus = c->focus_lead_us > 0;
  tg.min_interval = timer_from_us((uint32_t)c->min_trigger_interval_us);
  tg.timeout = timer_from_us((uint32_t)c->exposure_timeout_us);
  tg.feedback = c->exposure_timeout_us > 0;
  tg.retries = (uint8_t)c->trigger_retries;
}

/* Schedule the lines of one attempt, the first edge not before at. */
static void fire_at(uint32_t at) {
  uint32_t now = timer_read_time();
  uint32_t t0 = now + timer_from_us(TRIGGER_ARM_LEAD_US);
  if (timer_is_before(t0, at)) t0 = at;
  tg.start_time = t0;
  uint32_t on = t0 + tg.lead;
  if (tg.have_last && timer_is_before(on, tg.last_shutter + tg.min_interval)) {
    on = tg.last_shutter + tg.min_interval;
    t0 = on - tg.lead;
  }
  tg.t_shutter_on = on;
  tg.t_release = on + tg.pulse;
  tg.have_start = tg.have_end = 0;
  tg.armed = 0;
  irqstatus_t f = irq_save();
  if (tg.use_focus) {
    tg.line = L_FOCUS;
    sched_arm(CIB_TIMER_TRIGGER, t0);
  } else {
    tg.line = L_SHUTTER;
    sched_arm(CIB_TIMER_TRIGGER, on);
  }
  irq_restore(f);
  tg.state = S_PULSE;
}

static void fire(void) { fire_at(timer_read_time()); }

int trigger_event(uint32_t *next) {
  switch (tg.line) {
  case L_FOCUS:
    gpio_out_write(tg.focus, 1);
    tg.line = L_SHUTTER;
    *next = tg.t_shutter_on;
    return 1;
  case L_SHUTTER:
    gpio_out_write(tg.shutter, 1);
    tg.shutter_time = timer_read_time();
    tg.shutter_pos = stepper_position();
    tg.armed = 1;
    tg.line = L_DONE;
    *next = tg.t_release;
    return 1;
  case L_DONE:
    gpio_out_write(tg.shutter, 0);
    gpio_out_write(tg.focus, 0);
    tg.line = L_IDLE;
    return 0;
  default:
    return 0;
  }
}

void trigger_flash_edge(uint8_t level, uint32_t t) {
  if (!tg.armed) return;
  if (level && !tg.have_start) {
    tg.exp_start = t;
    tg.have_start = 1;
  } else if (!level && tg.have_start && !tg.have_end) {
    tg.exp_end = t;
    tg.have_end = 1;
  }
}

int trigger_start_at(int16_t block, int16_t stop, uint32_t t0) {
  if (tg.state != S_IDLE) return CIB_ERR_BUSY;
  tg.block = block;
  tg.stop = stop;
  tg.attempt = 0;
  fire_at(t0);
  return CIB_OK;
}

int trigger_start(int16_t block, int16_t stop) { return trigger_start_at(block, stop, timer_read_time()); }

int trigger_busy(void) { return tg.state != S_IDLE; }
int trigger_last_result(void) { return tg.result; }
uint32_t trigger_last_shutter_time(void) { return tg.last_shutter; }
uint32_t trigger_last_start_time(void) { return tg.start_time; }

void trigger_abort(void) {
  irqstatus_t f = irq_save();
  sched_disarm(CIB_TIMER_TRIGGER);
  gpio_out_write(tg.shutter, 0);
  gpio_out_write(tg.focus, 0);
  tg.line = L_IDLE;
  tg.armed = 0;
  irq_restore(f);
  tg.state = S_IDLE;
}

/* One trigger_event for the current attempt. */
static void report(int result) {
  struct core_event e;
  e.kind = EV_TRIGGER;
  e.u.trigger.block = tg.block;
  e.u.trigger.stop = tg.stop;
  e.u.trigger.attempt = tg.attempt;
  e.u.trigger.result = (int8_t)result;
  e.u.trigger.position = tg.shutter_pos;
  e.u.trigger.t_trigger_us = clock_ticks_to_us(clock_extend(tg.shutter_time));
  e.u.trigger.t_exposure_start_us = tg.have_start ? clock_ticks_to_us(clock_extend(tg.exp_start)) : 0;
  e.u.trigger.t_exposure_end_us = tg.have_end ? clock_ticks_to_us(clock_extend(tg.exp_end)) : 0;
  events_push(&e);
}

void trigger_poll(void) {
  if (tg.state == S_IDLE) return;
  uint32_t now = timer_read_time();
  if (tg.state == S_PULSE) {
    if (tg.line != L_IDLE) return; /* lines still running */
    tg.last_shutter = tg.shutter_time;
    tg.have_last = 1;
    if (!tg.feedback) {
      tg.armed = 0;
      tg.state = S_IDLE;
      tg.result = CIB_OK;
      report(CIB_OK);
      return;
    }
    tg.state = S_FEEDBACK;
  }
  /* S_FEEDBACK: exposure confirmed by the end of the flash-sync pulse, or its start plus timeout. */
  int timed_out = !timer_is_before(now, tg.shutter_time + tg.timeout);
  if (tg.have_end || (tg.have_start && timed_out)) {
    tg.armed = 0;
    tg.state = S_IDLE;
    tg.result = CIB_OK;
    report(CIB_OK);
  } else if (timed_out) {
    tg.armed = 0;
    if (tg.attempt < tg.retries) {
      report(CIB_FAULT_EXPOSURE_MISSED);
      tg.attempt++;
      fire();
    } else {
      tg.state = S_IDLE;
      tg.result = CIB_FAULT_EXPOSURE_FAILED;
      report(CIB_FAULT_EXPOSURE_FAILED);
    }
  }
}
