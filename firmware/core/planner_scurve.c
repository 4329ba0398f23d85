/* Jerk-limited (S-curve) rest-to-rest profile (see planner.h).
 *
 * The acceleration half has three phases: jerk +j for tj (acceleration ramps to a), constant a for
 * ta, jerk -j for tj (acceleration back to 0, speed v). Its distance is d_acc = v * t_acc / 2 by
 * symmetry of the speed curve about its midpoint. The deceleration half is the mirror image in
 * time, so s(t) = n - s_acc(T - t) there. When v < a^2 / j the acceleration never reaches a: then
 * a = sqrt(v j) and ta = 0. When the move is too short for 2 d_acc <= n, the peak speed is lowered
 * by bisection until 2 d_acc(v) = n. Double precision, main loop only. */
#ifdef CIB_HAVE_SCURVE
#include "planner.h"

#include <math.h> /* sqrt */

/* Fill tj, ta, t_acc, d_acc, a for peak speed v with limits a_max, j. */
static void accel_half(struct plan_scurve *p, double v, double a_max) {
  double a = a_max;
  if (v * p->j < a * a) a = sqrt(v * p->j); /* the jerk phases alone reach v */
  p->a = a;
  p->v = v;
  p->tj = a / p->j;
  p->ta = v / a - p->tj;
  if (p->ta < 0) p->ta = 0;
  p->t_acc = 2 * p->tj + p->ta;
  p->d_acc = v * p->t_acc / 2;
}

void plan_scurve(struct plan_scurve *p, uint32_t n, uint32_t v, uint32_t a, uint32_t j) {
  p->n = n;
  p->j = j;
  accel_half(p, v, a);
  if (2 * p->d_acc > n) {
    double lo = 0, hi = v;
    for (int k = 0; k < 80; k++) {
      double mid = 0.5 * (lo + hi);
      accel_half(p, mid, a);
      if (2 * p->d_acc > n) hi = mid; else lo = mid;
    }
    accel_half(p, lo, a);
  }
  p->tv = (n - 2 * p->d_acc) / p->v;
  if (p->tv < 0) p->tv = 0;
  p->t_total = 2 * p->t_acc + p->tv;
}

/* Position and speed t seconds into the acceleration half. */
static double accel_pos(const struct plan_scurve *p, double t, double *speed) {
  double j = p->j, a = p->a, tj = p->tj, ta = p->ta;
  if (t <= 0) { *speed = 0; return 0; }
  if (t < tj) { *speed = j * t * t / 2; return j * t * t * t / 6; }
  double v1 = j * tj * tj / 2, s1 = j * tj * tj * tj / 6;
  if (t < tj + ta) { double u = t - tj; *speed = v1 + a * u; return s1 + v1 * u + a * u * u / 2; }
  double v2 = v1 + a * ta, s2 = s1 + v1 * ta + a * ta * ta / 2;
  double u = t - tj - ta;
  if (u > tj) u = tj;
  *speed = v2 + a * u - j * u * u / 2;
  return s2 + v2 * u + a * u * u / 2 - j * u * u * u / 6;
}

double plan_scurve_pos(const struct plan_scurve *p, double t, double *speed) {
  if (t <= p->t_acc) return accel_pos(p, t, speed);
  if (t <= p->t_acc + p->tv) { *speed = p->v; return p->d_acc + p->v * (t - p->t_acc); }
  if (t >= p->t_total) { *speed = 0; return p->n; }
  return p->n - accel_pos(p, p->t_total - t, speed);
}

double plan_scurve_time(const struct plan_scurve *p, double s_steps, double t_hint) {
  if (s_steps >= p->n) return p->t_total;
  /* Safeguarded Newton: keep a bracket [lo, hi] with pos(lo) <= s < pos(hi). */
  double lo = t_hint > 0 ? t_hint : 0, hi = p->t_total, t = lo, v;
  for (int k = 0; k < 100; k++) {
    double f = plan_scurve_pos(p, t, &v) - s_steps;
    if (f < 0) lo = t; else hi = t;
    if (f > -1e-9 && f < 1e-9) return t;
    double tn = v > 1e-9 ? t - f / v : 0.5 * (lo + hi);
    if (!(tn > lo && tn < hi)) tn = 0.5 * (lo + hi);
    if (hi - lo < 1e-13) return tn;
    t = tn;
  }
  return t;
}

uint32_t plan_scurve_stop(const struct plan_scurve *p, double t, uint32_t a, struct plan_trap *tail) {
  if (t >= p->t_acc + p->tv) return 0;
  double v;
  plan_scurve_pos(p, t, &v);
  /* The second half of a triangle peaking at index d with (at least) the current speed. */
  uint32_t d = (uint32_t)(v * v / (2.0 * a)) + 1;
  uint32_t vp = plan_isqrt64(2 * (uint64_t)d * a) + 1;
  plan_trapezoid(tail, 2 * d, vp, a);
  return d;
}
#endif
