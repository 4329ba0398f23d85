// Planner: step times of the integer trapezoid against the analytic profile, and the S-curve.
#include <gtest/gtest.h>

#include <cmath>

extern "C" {
#include "planner.h"
}

namespace {

constexpr double kF = 72e6;  // CIB_TIMER_HZ of the host build (ticks/s)

// Analytic time of step i (ticks) of a rest-to-rest trapezoid, in double precision.
double AnalyticTrap(double n, double v, double a, double i) {
  double s_acc = v * v / (2 * a);
  if (n < 2 * s_acc) {  // triangle
    double t_half = std::sqrt(n / a);
    if (i <= n / 2) return kF * std::sqrt(2 * i / a);
    return kF * (2 * t_half - std::sqrt(2 * (n - i) / a));
  }
  double t_end = v / a + n / v;
  if (i <= s_acc) return kF * std::sqrt(2 * i / a);
  if (i >= n - s_acc) return kF * (t_end - std::sqrt(2 * (n - i) / a));
  return kF * (v / (2 * a) + i / v);
}

TEST(Planner, IsqrtIsExactFloor) {
  for (uint64_t x : {0ull, 1ull, 2ull, 3ull, 4ull, 15ull, 16ull, 17ull, 1ull << 40, (1ull << 62) + 12345, ~0ull}) {
    const unsigned __int128 r = plan_isqrt64(x);
    EXPECT_TRUE(r * r <= x) << x;
    EXPECT_TRUE((r + 1) * (r + 1) > x) << x;
  }
  EXPECT_EQ(plan_isqrt64(~0ull), 0xffffffffu);
}

struct Case { uint32_t n, v, a; };

class TrapTimes : public ::testing::TestWithParam<Case> {};

// Every step time within one tick of the analytic profile (the goal), including moves too
// short to reach cruise.
TEST_P(TrapTimes, WithinOneTickOfAnalytic) {
  const Case c = GetParam();
  plan_trap p;
  plan_trapezoid(&p, c.n, c.v, c.a);
  double max_err = 0;
  uint64_t prev = 0;
  for (uint32_t i = 1; i <= c.n; i++) {
    uint64_t t = (plan_trap_time(&p, i) + (1u << (PLAN_FRAC - 1))) >> PLAN_FRAC;
    double err = std::fabs(double(t) - AnalyticTrap(c.n, c.v, c.a, i));
    max_err = std::max(max_err, err);
    ASSERT_GT(t, prev) << "step times must increase, step " << i;
    prev = t;
  }
  EXPECT_LE(max_err, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Moves, TrapTimes,
                         ::testing::Values(Case{1, 1000, 1000}, Case{2, 20000, 40000}, Case{7, 20000, 40000},
                                           Case{500, 20000, 40000},       // triangle
                                           Case{9600, 20000, 40000},      // one stop of a 30-stop block
                                           Case{32000, 20000, 80000}, Case{100000, 300000, 2000000},
                                           Case{288000, 16000, 40000},    // a bar revolution at 1:90
                                           Case{5000, 999, 37}));         // odd numbers

TEST(Planner, TriangleDetectedForShortMoves) {
  plan_trap p;
  plan_trapezoid(&p, 100, 20000, 40000);  // needs 5000 steps to reach cruise
  EXPECT_TRUE(p.triangle);
  plan_trapezoid(&p, 20000, 20000, 40000);
  EXPECT_FALSE(p.triangle);
  // Peak speed of the triangle: sqrt(a n) at the middle, below v.
  plan_trapezoid(&p, 100, 20000, 40000);
  EXPECT_NEAR(plan_trap_speed(&p, 50), std::sqrt(40000.0 * 100), 2);
}

TEST(Planner, StopStepsMatchRamp) {
  plan_trap p;
  plan_trapezoid(&p, 100000, 20000, 40000);
  EXPECT_EQ(plan_trap_stop_steps(&p, 50000), 5000u);  // v^2 / 2a at cruise
  EXPECT_EQ(plan_trap_speed(&p, 50000), 20000u);
  EXPECT_EQ(plan_trap_stop_steps(&p, 1200), 1200u);    // accelerating: the ramp mirrored
  EXPECT_EQ(plan_trap_stop_steps(&p, 97000), 3000u);   // decelerating already: as planned
  plan_trapezoid(&p, 100, 20000, 40000);               // a triangle
  EXPECT_EQ(plan_trap_stop_steps(&p, 30), 30u);
  EXPECT_EQ(plan_trap_stop_steps(&p, 70), 30u);
}

// A controlled stop replaces a move in progress: the times of the steps already generated stay, and
// the move ends at rest after the stop distance (a mirrored ramp, or one ramp after the cruise).
TEST(Planner, StoppedMoveKeepsItsPastAndEndsAlongTheRamp) {
  for (uint32_t i : {1200u, 50000u}) {
    plan_trap p, q;
    plan_trapezoid(&p, 100000, 20000, 40000);
    q = p;
    plan_trap_stop(&q, i);
    EXPECT_EQ(q.n, i + plan_trap_stop_steps(&p, i)) << i;
    for (uint32_t k = 0; k <= i; k += 97) EXPECT_EQ(plan_trap_time(&q, k), plan_trap_time(&p, k)) << i << " " << k;
    EXPECT_EQ(plan_trap_speed(&q, q.n), 0u);
  }
  plan_trap p, q;
  plan_trapezoid(&p, 100000, 20000, 40000);
  q = p;
  plan_trap_stop(&q, 97000);  // already decelerating: unchanged
  EXPECT_EQ(q.n, p.n);
  EXPECT_EQ(q.t_end_fp, p.t_end_fp);
}

#ifdef CIB_HAVE_SCURVE
// S-curve: positions are continuous, speed and acceleration respect the limits, and the step
// times of the solver land within a tick of the profile's own inverse.
TEST(Planner, ScurveRespectsLimitsAndInverts) {
  struct plan_scurve s;
  plan_scurve(&s, 9600, 20000, 40000, 400000);
  EXPECT_LE(s.v, 20000.0 + 1e-6);
  EXPECT_LE(s.a, 40000.0 + 1e-6);
  double v, t = 0;
  EXPECT_NEAR(plan_scurve_pos(&s, s.t_total, &v), 9600, 1e-6);
  EXPECT_NEAR(v, 0, 1e-6);
  double prev_v = 0, max_acc = 0;
  for (double tt = 0; tt <= s.t_total; tt += s.t_total / 5000) {
    plan_scurve_pos(&s, tt, &v);
    max_acc = std::max(max_acc, std::fabs(v - prev_v) / (s.t_total / 5000));
    prev_v = v;
  }
  EXPECT_LE(max_acc, 40000 * 1.01);
  for (uint32_t i = 1; i <= 9600; i++) {
    t = plan_scurve_time(&s, i, t);
    EXPECT_NEAR(plan_scurve_pos(&s, t, &v), i, 1e-6);
  }
}

TEST(Planner, ScurveShortMoveLowersPeak) {
  struct plan_scurve s;
  plan_scurve(&s, 200, 20000, 40000, 400000);
  EXPECT_LT(s.v, 20000.0);
  EXPECT_NEAR(2 * s.d_acc + s.v * s.tv, 200, 1e-3);
}

// A controlled stop of an S-curve before its deceleration: a constant-deceleration tail whose speed at
// its first step is at least the current one; none once the move decelerates.
TEST(Planner, ScurveStopTailStartsAtTheCurrentSpeed) {
  struct plan_scurve s;
  plan_scurve(&s, 96000, 20000, 40000, 400000);
  double v;
  const double t = s.t_acc + s.tv / 2;  // cruising
  plan_scurve_pos(&s, t, &v);
  plan_trap tail;
  const uint32_t d = plan_scurve_stop(&s, t, 40000, &tail);
  ASSERT_GT(d, 0u);
  EXPECT_EQ(tail.n, 2 * d);
  EXPECT_GE(plan_trap_speed(&tail, d), static_cast<uint32_t>(v) - 1);
  EXPECT_NEAR(d, v * v / (2 * 40000.0), 2);
  EXPECT_EQ(plan_scurve_stop(&s, s.t_acc + s.tv + 0.01, 40000, &tail), 0u);
}
#endif

}  // namespace
