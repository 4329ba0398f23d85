/* Trapezoid step times in integer fixed point (see planner.h for the formulas). */
#include "planner.h"

#include "board/timer.h" /* CIB_TIMER_HZ */

#define F ((uint64_t)CIB_TIMER_HZ)

uint32_t plan_isqrt64(uint64_t x) {
  /* Digit-by-digit (binary restoring) square root: one result bit per iteration, no division. */
  uint64_t res = 0, bit = (uint64_t)1 << 62;
  while (bit > x) bit >>= 2;
  while (bit) {
    if (x >= res + bit) {
      x -= res + bit;
      res = (res >> 1) + bit;
    } else {
      res >>= 1;
    }
    bit >>= 2;
  }
  return (uint32_t)res;
}

uint64_t plan_sqrt_fp(uint64_t x) {
  /* r = floor(sqrt(x)) and rem = x - r^2 <= 2r; sqrt(r^2 + rem) - r lies in [rem/(2r+1), rem/(2r)],
   * so rem/(2r+1) is the fraction to within rem/(4r^2) <= 1/(2r). */
  uint64_t r = plan_isqrt64(x);
  uint64_t rem = x - r * r;
  uint64_t frac = (rem << PLAN_FRAC) / (2 * r + 1);
  return (r << PLAN_FRAC) + frac;
}

/* i * C with C in 32.32 fixed point: ticks^2 (integer). */
static uint64_t times_c(const struct plan_trap *p, uint32_t i) {
  return (uint64_t)i * p->c_int + (((uint64_t)i * p->c_frac) >> 32);
}

/* i * P in ticks, PLAN_FRAC fixed point (for the move's end time). */
static uint64_t times_p_fp(const struct plan_trap *p, uint32_t i) {
  return (((uint64_t)i * p->p_int) << PLAN_FRAC) + (((uint64_t)i * p->p_frac) >> (32 - PLAN_FRAC));
}

void plan_trapezoid(struct plan_trap *p, uint32_t n, uint32_t v, uint32_t a) {
  p->n = n;
  p->v = v;
  p->a = a;
  uint64_t two_f2 = 2 * F * F; /* < 2^55 for F <= 128 MHz */
  p->c_int = two_f2 / a;
  p->c_frac = (uint32_t)(((two_f2 % a) << 32) / a);
  p->p_int = (uint32_t)(F / v);
  p->p_frac = (uint32_t)(((F % v) << 32) / v);
  uint64_t fv = F * v; /* < 2^47 */
  p->o_fp = (fv << PLAN_FRAC) / (2 * (uint64_t)a);
  /* Triangle when the move is shorter than accelerating to v and back: n < v^2 / a. */
  p->triangle = (uint64_t)n * a < (uint64_t)v * v;
  if (p->triangle)
    p->t_end_fp = plan_sqrt_fp(times_c(p, n) * 2);
  else
    p->t_end_fp = 2 * p->o_fp + times_p_fp(p, n);
}

uint64_t plan_trap_time(const struct plan_trap *p, uint32_t i) {
  if (i == 0) return 0;
  if (i >= p->n) return p->t_end_fp;
  uint64_t v2 = (uint64_t)p->v * p->v;
  if (p->triangle) {
    if (2 * (uint64_t)i <= p->n) return plan_sqrt_fp(times_c(p, i));
    return p->t_end_fp - plan_sqrt_fp(times_c(p, p->n - i));
  }
  if (2 * (uint64_t)p->a * i <= v2) return plan_sqrt_fp(times_c(p, i)); /* i <= s_acc */
  if (2 * (uint64_t)p->a * (p->n - i) <= v2)                              /* n - i <= s_acc */
    return p->t_end_fp - plan_sqrt_fp(times_c(p, p->n - i));
  struct plan_cruise c;
  plan_cruise_start(p, i, &c);
  return plan_cruise_fp(&c);
}

void plan_cruise_start(const struct plan_trap *p, uint32_t i, struct plan_cruise *c) {
  /* O (PLAN_FRAC bits) + i * P (32 fraction bits), kept as integer ticks + 32-bit fraction. */
  uint64_t ip_frac = (uint64_t)i * p->p_frac;
  uint64_t frac = (ip_frac & 0xffffffffu) + ((p->o_fp & ((1u << PLAN_FRAC) - 1)) << (32 - PLAN_FRAC));
  c->ticks = (p->o_fp >> PLAN_FRAC) + (uint64_t)i * p->p_int + (ip_frac >> 32) + (frac >> 32);
  c->frac = (uint32_t)frac;
  c->p_int = p->p_int;
  c->p_frac = p->p_frac;
}

uint32_t plan_trap_speed(const struct plan_trap *p, uint32_t i) {
  /* v(s) = sqrt(2 a s) while accelerating, sqrt(2 a (n - s)) while decelerating, capped at v. */
  uint64_t up = 2 * (uint64_t)p->a * i;
  uint64_t down = 2 * (uint64_t)p->a * (i < p->n ? p->n - i : 0);
  uint64_t m = up < down ? up : down;
  uint32_t s = plan_isqrt64(m);
  return s < p->v ? s : p->v;
}

uint32_t plan_trap_stop_steps(const struct plan_trap *p, uint32_t i) {
  uint64_t v2 = (uint64_t)p->v * p->v, two_a = 2 * (uint64_t)p->a;
  if (i >= p->n) return 0;
  if (p->triangle ? 2 * (uint64_t)i > p->n : two_a * (p->n - i) <= v2) return p->n - i; /* decelerating */
  if (p->triangle || two_a * i <= v2) return i;                                     /* the ramp mirrored */
  return (uint32_t)((v2 + two_a - 1) / two_a); /* cruise: one ramp, rounded up so it never exceeds a */
}

void plan_trap_stop(struct plan_trap *p, uint32_t i) {
  uint32_t n = i + plan_trap_stop_steps(p, i);
  if (n < p->n) plan_trapezoid(p, n, p->v, p->a);
}
