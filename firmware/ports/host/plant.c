/* The simulated station (see plant.h). */
#include "plant.h"

#include <math.h>   /* sin, sqrt, log, floor */
#include <stddef.h> /* NULL */

#include "board/gpio.h" /* CIB_PIN_* */

#define SIN_TABLE 1024

static struct {
  struct plant_settings s;
  struct plant_state st;
  uint32_t tpu;              /* ticks per us */
  plant_input_fn input;
  plant_schedule_fn schedule;
  double rev;                /* bar revolution (microsteps) */
  double gear_pos;           /* worm wheel position before periodic error (microsteps) */
  double edge_noise;         /* noise of the next closing edge (microsteps) */
  uint8_t dir_neg;
  uint8_t chatter_on;
  uint8_t contact;           /* mechanical state of the switch (the line bounces around it) */
  uint8_t step_high;         /* STEP is high (a rising edge was seen) */
  uint32_t rng;
  uint64_t *rec;
  uint32_t rec_cap;
  uint32_t *rec_n;
  uint64_t step_rise;        /* time of the last STEP rising edge (ticks) */
  double wrap;               /* multiple of rev subtracted from the bar position for the switch */
  double sin_table[SIN_TABLE + 1]; /* one period of the gear error, for cheap steps on the M3 port */
  plant_press_fn on_press;
} pl;

void plant_defaults(struct plant_settings *s) {
  s->microsteps_per_rev = 3200;
  s->gear_ratio = 90;
  s->backlash = 24;
  s->periodic_error = 3;
  s->periodic_phase_deg = 0;
  s->periodic_error_2 = 0;
  s->periodic_phase_2_deg = 0;
  s->ratio_error = 0;
  s->start_position = 100000;
  s->switch_position = 0;
  s->switch_width = 8000;
  s->switch_hysteresis = 20;
  s->switch_noise = 0.5;
  s->switch_bounces = 3;
  s->switch_bounce_us = 600;
  s->switch_stuck = 0;
  s->shutter_lag_us = 60000;
  s->shutter_jitter_us = 2000;
  s->exposure_us = 20000;
  s->miss_first = 0;
  s->miss_every = 0;
  s->miss_probability = 0;
  s->lose_steps_at = -1;
  s->lose_steps = 0;
  s->estop_at_us = -1;
  s->driver_fault_at_us = -1;
  s->seed = 1;
}

/* xorshift32 and a normal deviate (Box-Muller). */
static double uniform(void) {
  pl.rng ^= pl.rng << 13;
  pl.rng ^= pl.rng >> 17;
  pl.rng ^= pl.rng << 5;
  return (pl.rng + 0.5) / 4294967296.0;
}
static double gauss(void) { return sqrt(-2 * log(uniform())) * cos(6.283185307179586 * uniform()); }

static void set_input(uint8_t pin, uint8_t level, uint64_t t) {
  uint8_t *p = pin == CIB_PIN_HOME ? &pl.st.home : pin == CIB_PIN_FLASH_SYNC ? &pl.st.flash : &pl.st.estop;
  if (*p == level) return;
  *p = level;
  if (pl.input) pl.input(pin, level, t);
}

/* sin(2 pi u) by table lookup with linear interpolation: the M3 port runs this in its step interrupt. */
static double table_sin(double u) {
  u -= floor(u);
  double x = u * SIN_TABLE;
  int k = (int)x;
  double f = x - k;
  return pl.sin_table[k] + f * (pl.sin_table[k + 1] - pl.sin_table[k]);
}

/* Bar position: the gear follows the motor through the backlash dead band; the wheel turns the bar
 * with the ratio error and a periodic error of two harmonics of the worm (motor) revolution. */
static double bar_of_gear(double g) {
  double b = g * (1 + pl.s.ratio_error);
  double u = g / pl.s.microsteps_per_rev;
  if (pl.s.periodic_error != 0) b += pl.s.periodic_error * table_sin(u + pl.s.periodic_phase_deg / 360.0);
  if (pl.s.periodic_error_2 != 0) b += pl.s.periodic_error_2 * table_sin(2 * u + pl.s.periodic_phase_2_deg / 360.0);
  return b;
}

/* Is bar position b (microsteps) inside the closed region, given the current state? */
static int switch_wants(double b) {
  /* rel = b - switch_position reduced to (-rev/2, rev/2]; the bar moves a microstep at a time, so
   * the multiple of rev to subtract changes rarely (no fmod per step). */
  double rel = b - pl.s.switch_position - pl.wrap;
  while (rel > pl.rev / 2) { pl.wrap += pl.rev; rel -= pl.rev; }
  while (rel <= -pl.rev / 2) { pl.wrap -= pl.rev; rel += pl.rev; }
  if (!pl.contact) return rel >= pl.edge_noise && rel < pl.s.switch_width;
  return rel >= -pl.s.switch_hysteresis && rel < pl.s.switch_width + pl.s.switch_hysteresis;
}

static void switch_update(uint64_t now) {
  if (pl.s.switch_stuck == 1) return;
  if (pl.s.switch_stuck == 2) { set_input(CIB_PIN_HOME, 1, now); return; }
  int want = switch_wants(pl.st.bar);
  if (pl.s.switch_stuck == 3) {
    if (want && !pl.chatter_on) {
      pl.chatter_on = 1;
      set_input(CIB_PIN_HOME, 1, now);
      pl.schedule(now + (uint64_t)(pl.s.switch_bounce_us / 4 * pl.tpu) + 1, PLANT_EV_CHATTER, 0);
    } else if (!want) {
      pl.chatter_on = 0;
    }
    return;
  }
  if (want == pl.contact) return;
  pl.contact = (uint8_t)want;
  set_input(CIB_PIN_HOME, (uint8_t)want, now);
  if (!want) pl.edge_noise = pl.s.switch_noise * gauss(); /* the next closing lands a bit elsewhere */
  /* Contact bounce: pairs of toggles inside switch_bounce_us, ending at the new level. */
  int k;
  for (k = 0; k < pl.s.switch_bounces; k++) {
    double a = pl.s.switch_bounce_us * (2 * k + 1) / (2.0 * pl.s.switch_bounces + 1);
    double b = pl.s.switch_bounce_us * (2 * k + 2) / (2.0 * pl.s.switch_bounces + 1);
    pl.schedule(now + (uint64_t)(a * pl.tpu) + 1, PLANT_EV_SWITCH, !want);
    pl.schedule(now + (uint64_t)(b * pl.tpu) + 1, PLANT_EV_SWITCH, want);
  }
}

void plant_init(const struct plant_settings *s, uint32_t tpu, plant_input_fn input, plant_schedule_fn schedule) {
  pl.s = *s;
  pl.tpu = tpu;
  pl.input = NULL; /* no edges during power-on */
  pl.schedule = schedule;
  pl.rng = s->seed ? s->seed : 1;
  pl.rev = (double)s->microsteps_per_rev * s->gear_ratio;
  struct plant_state z = {0};
  pl.st = z;
  pl.st.min_pulse_ticks = 0xffffffffu;
  int k;
  for (k = 0; k <= SIN_TABLE; k++) pl.sin_table[k] = sin(6.283185307179586 * k / SIN_TABLE);
  pl.wrap = 0;
  pl.gear_pos = s->start_position;
  pl.st.motor = (int64_t)s->start_position;
  pl.st.commanded = pl.st.motor;
  pl.st.bar = bar_of_gear(pl.gear_pos);
  pl.edge_noise = 0;
  pl.dir_neg = 0;
  pl.chatter_on = 0;
  pl.rec = NULL;
  pl.rec_n = NULL;
  pl.on_press = NULL;
  pl.contact = 0;
  pl.step_high = 0;
  switch_update(0);
  if (s->switch_stuck == 2) pl.st.home = pl.contact = 1;
  pl.input = input;
  if (s->estop_at_us >= 0) schedule((uint64_t)(s->estop_at_us * tpu), PLANT_EV_ESTOP, 1);
  if (s->driver_fault_at_us >= 0) schedule((uint64_t)(s->driver_fault_at_us * tpu), PLANT_EV_DRIVER_FAULT, 1);
}

void plant_record_steps(uint64_t *buf, uint32_t cap, uint32_t *count) {
  pl.rec = buf;
  pl.rec_cap = cap;
  pl.rec_n = count;
  if (count) *count = 0;
}

void plant_on_press(plant_press_fn fn) { pl.on_press = fn; }

static void step(uint64_t now) {
  pl.st.steps++;
  pl.st.commanded += pl.dir_neg ? -1 : 1;
  pl.st.last_step_tick = now;
  if (pl.rec && *pl.rec_n < pl.rec_cap) pl.rec[(*pl.rec_n)++] = now;
  if (!pl.st.enabled) { pl.st.steps_lost++; return; }
  if (pl.s.lose_steps_at >= 0 && pl.st.steps > pl.s.lose_steps_at &&
      pl.st.steps <= pl.s.lose_steps_at + pl.s.lose_steps) {
    pl.st.steps_lost++; /* stalled: the pulse did not move the rotor */
    return;
  }
  pl.st.motor += pl.dir_neg ? -1 : 1;
  /* Backlash: the wheel moves only when the worm pushes on one of its flanks. */
  double m = (double)pl.st.motor, h = pl.s.backlash / 2;
  if (m > pl.gear_pos + h) pl.gear_pos = m - h;
  if (m < pl.gear_pos - h) pl.gear_pos = m + h;
  pl.st.bar = bar_of_gear(pl.gear_pos);
  switch_update(now);
}

static void press(uint64_t now) {
  pl.st.presses++;
  if (pl.on_press) pl.on_press(now, pl.st.bar, pl.st.bar - (double)pl.st.commanded);
  int miss = pl.st.presses <= pl.s.miss_first;
  if (pl.s.miss_every > 0 && pl.st.presses % pl.s.miss_every == 0) miss = 1;
  if (pl.s.miss_probability > 0 && uniform() < pl.s.miss_probability) miss = 1;
  if (miss) return;
  double lag = pl.s.shutter_lag_us + pl.s.shutter_jitter_us * gauss();
  if (lag < 1) lag = 1;
  uint64_t on = now + (uint64_t)(lag * pl.tpu);
  pl.schedule(on, PLANT_EV_FLASH_ON, 0);
  pl.schedule(on + (uint64_t)(pl.s.exposure_us * pl.tpu), PLANT_EV_FLASH_OFF, 0);
}

void plant_output(uint8_t pin, uint8_t level, uint64_t now) {
  switch (pin) {
  case CIB_PIN_STEP:
    if (level && !pl.step_high) {
      pl.step_rise = now;
      pl.step_high = 1;
      step(now);
    } else if (!level && pl.step_high) {
      pl.step_high = 0;
      if (now - pl.step_rise < pl.st.min_pulse_ticks) pl.st.min_pulse_ticks = (uint32_t)(now - pl.step_rise);
    }
    break;
  case CIB_PIN_DIR: pl.dir_neg = level; break;
  case CIB_PIN_ENABLE: pl.st.enabled = level; break;
  case CIB_PIN_FOCUS: pl.st.focus = level; break;
  case CIB_PIN_SHUTTER:
    if (level && !pl.st.shutter) press(now);
    pl.st.shutter = level;
    break;
  default: break;
  }
}

uint8_t plant_input(uint8_t pin) {
  switch (pin) {
  case CIB_PIN_HOME: return pl.st.home;
  case CIB_PIN_FLASH_SYNC: return pl.st.flash;
  case CIB_PIN_ESTOP: return pl.st.estop;
  case CIB_PIN_DRIVER_FAULT: return pl.st.driver_fault;
  default: return 0;
  }
}

void plant_event(int kind, int arg, uint64_t now) {
  switch (kind) {
  case PLANT_EV_SWITCH:
    if (pl.s.switch_stuck == 0) set_input(CIB_PIN_HOME, (uint8_t)arg, now);
    break;
  case PLANT_EV_CHATTER:
    if (pl.chatter_on) {
      set_input(CIB_PIN_HOME, !pl.st.home, now);
      pl.schedule(now + (uint64_t)(pl.s.switch_bounce_us / 4 * pl.tpu) + 1, PLANT_EV_CHATTER, 0);
    }
    break;
  case PLANT_EV_FLASH_ON:
    pl.st.exposures++;
    set_input(CIB_PIN_FLASH_SYNC, 1, now);
    break;
  case PLANT_EV_FLASH_OFF: set_input(CIB_PIN_FLASH_SYNC, 0, now); break;
  case PLANT_EV_ESTOP: set_input(CIB_PIN_ESTOP, (uint8_t)arg, now); break;
  case PLANT_EV_DRIVER_FAULT: pl.st.driver_fault = (uint8_t)arg; break; /* polled by the firmware */
  default: break;
  }
}

const struct plant_state *plant_get(void) { return &pl.st; }

/* Test hook: stall the motor for n pulses after pulse number at (in-process tests). */
void plant_test_lose(int64_t at, int32_t n) {
  pl.s.lose_steps_at = at;
  pl.s.lose_steps = n;
}
