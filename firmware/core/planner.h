/* Motion profiles as pure functions: the time of every step of a rest-to-rest move.
 *
 * The step interrupt does no arithmetic beyond an addition: motion.c asks these functions for the
 * time of step i of the current move, in the main loop, and hands the stepper the differences.
 * Times are ticks of the step timer (CIB_TIMER_HZ = F) in fixed point with PLAN_FRAC fractional
 * bits, counted from the start of the move (the motor at rest); step i is the instant the
 * commanded position reaches i microsteps (i = 1..n).
 *
 * Trapezoid (constant acceleration a, cruise speed v, deceleration a), with s_acc = v^2 / (2a):
 *   accel   (i <= s_acc):          T(i) = sqrt(i * C)                 C = 2 F^2 / a (ticks^2/step)
 *   cruise  (s_acc < i < n-s_acc): T(i) = O + i * P                   O = F v / (2a), P = F / v
 *   decel   (i >= n - s_acc):      T(i) = T_end - sqrt((n - i) * C)   T_end = 2 O + n P
 * A move too short to reach v (n < 2 s_acc) is a triangle peaking at n/2: T_end = sqrt(2 n C).
 * C, O and P are 32.32 fixed point, so T is exact to far below a tick; the integer square root
 * gets PLAN_FRAC fractional bits from one correction step. Only integers: this runs on an M3
 * without FPU and gives the same numbers on every port.
 *
 * The jerk-limited (S-curve) profile (planner_scurve.c, ports with CIB_HAVE_SCURVE) uses seven
 * phases of constant jerk j and needs the root of a cubic per step: that one is computed in double
 * precision (still in the main loop, never in an interrupt). */
#ifndef CIB_PLANNER_H
#define CIB_PLANNER_H

#include <stdint.h> /* uint32_t, uint64_t */

#ifdef __cplusplus
extern "C" {
#endif

#define PLAN_FRAC 8 /* fractional bits of planned step times */

/* Hard limits of the planner's fixed-point ranges; config.c rejects anything outside them. */
#define PLAN_MAX_SPEED 1000000u   /* microsteps/s */
#define PLAN_MIN_ACCEL 10u        /* microsteps/s^2 */
#define PLAN_MAX_ACCEL 100000000u /* microsteps/s^2 */
#define PLAN_MAX_RAMP_S 20u       /* v / a (s): keeps T^2 below 2^64 ticks^2 */

/* A planned trapezoid (or triangle) from rest to rest. */
struct plan_trap {
  uint32_t n;          /* steps of the move */
  uint32_t v;          /* cruise speed (microsteps/s) */
  uint32_t a;          /* acceleration (microsteps/s^2) */
  uint8_t triangle;    /* 1: too short to reach v, peaks at n/2 */
  uint64_t c_int;      /* C = 2 F^2 / a (ticks^2 per step), integer part */
  uint32_t c_frac;     /*   and 32-bit fraction */
  uint32_t p_int;      /* P = F / v (ticks per step at cruise), integer part */
  uint32_t p_frac;     /*   and 32-bit fraction */
  uint64_t o_fp;       /* O = F v / (2a) (ticks, PLAN_FRAC fixed point) */
  uint64_t t_end_fp;   /* T(n): duration of the move (ticks, PLAN_FRAC fixed point) */
};

/* The cruise of a trapezoid as an accumulator: T(i+1) = T(i) + P exactly, in 32-bit fixed point,
 * so the step generator pays one addition per cruise step instead of a multiplication. */
struct plan_cruise {
  uint64_t ticks;   /* integer ticks of T(i) */
  uint32_t frac;    /* 32-bit fraction of T(i) */
  uint32_t p_int, p_frac;
};
/* Start the accumulator at cruise step i. */
void plan_cruise_start(const struct plan_trap *p, uint32_t i, struct plan_cruise *c);
/* Advance to the next step. */
static inline void plan_cruise_next(struct plan_cruise *c) {
  uint32_t f = c->frac + c->p_frac;
  c->ticks += c->p_int + (f < c->frac);
  c->frac = f;
}
/* T(i) in PLAN_FRAC fixed point (the same value plan_trap_time returns in the cruise). */
static inline uint64_t plan_cruise_fp(const struct plan_cruise *c) {
  return (c->ticks << PLAN_FRAC) + (c->frac >> (32 - PLAN_FRAC));
}
/* 1 if step i of p lies in the cruise (constant speed) part. */
static inline int plan_trap_in_cruise(const struct plan_trap *p, uint32_t i) {
  uint64_t v2 = (uint64_t)p->v * p->v;
  return !p->triangle && i < p->n && 2 * (uint64_t)p->a * i > v2 && 2 * (uint64_t)p->a * (p->n - i) > v2;
}

/* Integer square root: floor(sqrt(x)). */
uint32_t plan_isqrt64(uint64_t x);
/* sqrt(x) with PLAN_FRAC fractional bits (error below 1/(2 sqrt(x)) + 2^-PLAN_FRAC). */
uint64_t plan_sqrt_fp(uint64_t x);

/* Plan a trapezoid of n steps at speed v and acceleration a (assumed validated). */
void plan_trapezoid(struct plan_trap *p, uint32_t n, uint32_t v, uint32_t a);
/* Time of step i (0..n) from the start of the move (ticks, PLAN_FRAC fixed point); T(0) = 0. */
uint64_t plan_trap_time(const struct plan_trap *p, uint32_t i);
/* Steps after step i to come to rest along the ramp (a controlled stop): n - i when step i already
 * decelerates; i while accelerating (the ramp done so far, mirrored: a triangle of 2i steps); one
 * ramp, ceil(v^2 / 2a), in the cruise. */
uint32_t plan_trap_stop_steps(const struct plan_trap *p, uint32_t i);
/* Shorten p to come to rest plan_trap_stop_steps(p, i) steps after step i. The times of steps 0..i
 * are unchanged (the same accelerating ramp or cruise), so it replaces a move in progress. */
void plan_trap_stop(struct plan_trap *p, uint32_t i);
/* Speed (microsteps/s) of the profile after step i, rounded down. */
uint32_t plan_trap_speed(const struct plan_trap *p, uint32_t i);

#ifdef CIB_HAVE_SCURVE
/* A jerk-limited rest-to-rest move: phases of constant jerk +j, 0, -j (accel), cruise, and the
 * mirror image (decel). Speeds and accelerations are lowered for moves too short for them. */
struct plan_scurve {
  uint32_t n;      /* steps */
  double j;        /* jerk (microsteps/s^3) */
  double a;        /* peak acceleration reached (microsteps/s^2) */
  double v;        /* peak speed reached (microsteps/s) */
  double tj;       /* duration of each jerk phase (s) */
  double ta;       /* duration of the constant-acceleration phase (s) */
  double tv;       /* duration of the cruise (s) */
  double t_acc;    /* 2 tj + ta: duration of the acceleration half (s) */
  double d_acc;    /* distance covered while accelerating (microsteps) */
  double t_total;  /* duration of the move (s) */
};
/* Plan an S-curve move of n steps with limits v, a, j. */
void plan_scurve(struct plan_scurve *p, uint32_t n, uint32_t v, uint32_t a, uint32_t j);
/* Position (microsteps) and speed (microsteps/s) at time t (s) from the start. */
double plan_scurve_pos(const struct plan_scurve *p, double t, double *speed);
/* Time (s) at which the position reaches s_steps; t_hint is a time not after it (previous step). */
double plan_scurve_time(const struct plan_scurve *p, double s_steps, double t_hint);
/* A controlled stop at time t (s) of p, before its deceleration: the rest is replaced by the second
 * half of a trapezoid *tail of 2d steps (acceleration a) whose speed at step d is at least p's
 * speed at t, with d = v^2 / 2a + 1. Returns d, or 0 when p already decelerates at t (the move
 * then ends as planned). The tail's steps d+1 .. 2d follow p's step at t. */
uint32_t plan_scurve_stop(const struct plan_scurve *p, double t, uint32_t a, struct plan_trap *tail);
#endif

#ifdef __cplusplus
}
#endif
#endif
