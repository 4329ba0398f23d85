/* The simulated station behind the emulator's HAL: step driver, motor, worm gear, home switch,
 * camera, e-stop, and the faults that can be injected into them. Physical quantities are in
 * motor microsteps (bar positions as the motor microsteps that would reach them) and ticks of
 * the virtual clock. Floating point is fine here: this is the world, not the firmware. */
#ifndef CIB_SIM_PLANT_H
#define CIB_SIM_PLANT_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

struct plant_settings {
  /* mechanics */
  int32_t microsteps_per_rev;   /* motor microsteps per motor revolution */
  int32_t gear_ratio;           /* motor revolutions per bar revolution */
  double backlash;              /* dead band of the worm (motor microsteps) */
  /* The drive's angle error (bar microsteps): the bar is at g (1 + ratio_error) + A1 sin(2 pi u + p1)
   * + A2 sin(4 pi u + p2), g the worm wheel's position, u = g / microsteps_per_rev the worm's turns. */
  double periodic_error;        /* A1: amplitude once per worm revolution (microsteps) */
  double periodic_phase_deg;    /* p1 (degrees of the worm's turn) */
  double periodic_error_2;      /* A2: amplitude twice per worm revolution (microsteps) */
  double periodic_phase_2_deg;  /* p2 */
  double ratio_error;           /* relative error of the gear ratio (the bar turns 1 + this per turn) */
  double start_position;        /* bar position at power-on (microsteps) */
  /* home switch (on the bar) */
  double switch_position;       /* closing edge when moving positive (microsteps, bar frame) */
  double switch_width;          /* closed over [position, position + width) (microsteps) */
  double switch_hysteresis;     /* opens this far beyond the closing edge (microsteps) */
  double switch_noise;          /* standard deviation of the edge position per transition (microsteps) */
  int32_t switch_bounces;       /* extra toggles after each transition */
  double switch_bounce_us;      /* bouncing lasts this long (us) */
  int32_t switch_stuck;         /* 0 = works, 1 = stuck open, 2 = stuck closed, 3 = chatters */
  /* camera */
  double shutter_lag_us;        /* shutter press to flash-sync closing (us) */
  double shutter_jitter_us;     /* standard deviation of the lag (us) */
  double exposure_us;           /* flash-sync closed this long (us) */
  int32_t miss_first;           /* the first N presses give no exposure */
  int32_t miss_every;           /* every Nth press gives no exposure (0 = never) */
  double miss_probability;      /* each press misses with this probability */
  /* faults */
  int64_t lose_steps_at;        /* after this many steps (-1 = never) ... */
  int32_t lose_steps;           /* ... the motor skips this many (stall) */
  double estop_at_us;           /* e-stop input closes at this virtual time (us; <0 = never) */
  double driver_fault_at_us;    /* the driver reports a fault from this virtual time on (us; <0 = never) */
  uint32_t seed;                /* random numbers of noise, jitter and misses */
};

/* Output of the plant into the firmware's inputs, reported with the time it happens. */
typedef void (*plant_input_fn)(uint8_t pin, uint8_t level, uint64_t t_ticks);
/* Ask the simulation to call plant_event() at time t (ticks). */
typedef void (*plant_schedule_fn)(uint64_t t_ticks, int kind, int arg);

/* Defaults: the station of config_defaults() with a working switch and a reliable camera. */
void plant_defaults(struct plant_settings *s);
/* Start the plant (power-on). ticks_per_us: the virtual clock. */
void plant_init(const struct plant_settings *s, uint32_t ticks_per_us, plant_input_fn input, plant_schedule_fn schedule);
/* Output line written by the firmware at time now. */
void plant_output(uint8_t pin, uint8_t level, uint64_t now);
/* Level of an input line now. */
uint8_t plant_input(uint8_t pin);
/* A scheduled plant event is due. */
void plant_event(int kind, int arg, uint64_t now);

/* Observations for tests and benchmarks. */
struct plant_state {
  int64_t motor;                /* motor position (microsteps) */
  int64_t commanded;            /* start_position + the signed STEP pulses received, lost ones too:
                                   where the firmware believes the motor is (microsteps) */
  double bar;                   /* bar position (microsteps, after backlash and gear error) */
  int64_t steps;                /* step pulses received */
  int64_t steps_lost;           /* pulses that did not move the motor */
  int64_t presses;              /* shutter presses */
  int64_t exposures;            /* exposures made */
  uint8_t enabled, focus, shutter, home, flash, estop, driver_fault;
  uint64_t last_step_tick;      /* time of the last step pulse (ticks) */
  uint32_t min_pulse_ticks;     /* shortest STEP high time seen (ticks) */
};
const struct plant_state *plant_get(void);
/* Step times recorder: every STEP rising edge time (ticks) is appended while enabled (benchmarks). */
void plant_record_steps(uint64_t *buf, uint32_t cap, uint32_t *count);
/* The truth of every shutter press, for the emulator's truth log: called at the press (time in ticks)
 * with the bar's position and its error against the commanded one, bar - commanded (microsteps). */
typedef void (*plant_press_fn)(uint64_t t_ticks, double bar, double bar_error);
void plant_on_press(plant_press_fn fn);

/* Test hook: the motor stalls for n pulses after pulse number at. */
void plant_test_lose(int64_t at, int32_t n);

/* Events kinds for plant_schedule_fn. */
enum { PLANT_EV_SWITCH = 1, PLANT_EV_FLASH_ON, PLANT_EV_FLASH_OFF, PLANT_EV_ESTOP, PLANT_EV_CHATTER, PLANT_EV_DRIVER_FAULT };

#ifdef __cplusplus
}
#endif
#endif
