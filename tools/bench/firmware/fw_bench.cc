// Firmware benchmarks on the emulator's machine (same core sources as the images):
//   step-error : every step edge of a full 30-stop block (288000 microsteps per bar revolution)
//                against the analytic trapezoid and S-curve, max |dt| in timer ticks (72 MHz);
//   trigger    : end of settling -> shutter edge latency, and the exposure timestamp error;
//   home       : home repeatability over 100 homings with switch noise and bounce.
// Usage: fw_bench [step-error|trigger|home|all]. Prints "name: value" lines.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

extern "C" {
#include "block.h"
#include "cib/codes.h"
#include "config.h"
#include "core.h"
#include "homing.h"
#include "motion.h"
#include "planner.h"
#include "sim.h"
#include "trigger.h"
}

#include "fw_wire.h"

namespace {

constexpr long double kF = 72e6L;  // ticks per second

void NoTx(void*, const uint8_t*, size_t) {}

template <typename P>
bool RunUntil(P pred, uint64_t timeout_us) {
  const uint64_t end = sim_now_us() + timeout_us;
  while (sim_now_us() < end) {
    sim_step();
    if (pred()) return true;
  }
  return pred();
}

// Analytic rest-to-rest trapezoid: time of step i (s), long double.
long double TrapTime(long double n, long double v, long double a, long double i) {
  const long double s_acc = v * v / (2 * a);
  if (n < 2 * s_acc) {
    if (i <= n / 2) return std::sqrt(2 * i / a);
    return 2 * std::sqrt(n / a) - std::sqrt(2 * (n - i) / a);
  }
  if (i <= s_acc) return std::sqrt(2 * i / a);
  if (i >= n - s_acc) return v / a + n / v - std::sqrt(2 * (n - i) / a);
  return v / (2 * a) + i / v;
}

// Analytic S-curve position (long double, independent of planner_scurve.c's evaluation), from the
// planned phase durations: jerk j for tj, accel a for ta, jerk -j for tj, cruise, mirror.
struct Scurve {
  long double j, a, tj, ta, tv, t_acc, d_acc, n, T;
  long double AccelPos(long double t) const {
    if (t <= 0) return 0;
    if (t < tj) return j * t * t * t / 6;
    const long double v1 = j * tj * tj / 2, s1 = j * tj * tj * tj / 6;
    if (t < tj + ta) { const long double u = t - tj; return s1 + v1 * u + a * u * u / 2; }
    const long double v2 = v1 + a * ta, s2 = s1 + v1 * ta + a * ta * ta / 2;
    long double u = t - tj - ta;
    if (u > tj) u = tj;
    return s2 + v2 * u + a * u * u / 2 - j * u * u * u / 6;
  }
  long double Pos(long double t) const {
    if (t <= t_acc) return AccelPos(t);
    const long double v = 2 * d_acc / t_acc;  // peak speed
    if (t <= t_acc + tv) return d_acc + v * (t - t_acc);
    if (t >= T) return n;
    return n - AccelPos(T - t);
  }
  // Inverse of AccelPos by bisection (200 halvings).
  long double InvAccel(long double d) const {
    long double lo = 0, hi = t_acc;
    for (int k = 0; k < 200; k++) {
      const long double m = (lo + hi) / 2;
      (AccelPos(m) < d ? lo : hi) = m;
    }
    return (lo + hi) / 2;
  }
  // Time of position s; the deceleration is solved as the mirror of the acceleration, so that
  // steps near the end do not lose precision to n - (almost n).
  long double Time(long double s) const {
    if (s <= d_acc) return InvAccel(s);
    if (s <= n - d_acc) return t_acc + (s - d_acc) / (2 * d_acc / t_acc);
    return T - InvAccel(n - s);
  }
};

void Boot(fw_config* c, sim_settings* s) {
  sim_init(s, NoTx, nullptr);
  int32_t d;
  if (core_configure(c, &d) != CIB_OK) { std::fprintf(stderr, "configure failed %d\n", d); std::exit(1); }
}

// One block of 30 equal stops, each move from rest to rest; returns max |dt| (ticks).
double StepError(bool scurve, double* mean_abs, long* n_steps) {
  sim_settings s;
  sim_defaults(&s);  // 3200 x 90 = 288000 microsteps per bar revolution
  s.plant.periodic_error = 0;
  fw_config c;
  config_defaults(&c);
  c.jerk = scurve ? 400000 : 0;
  c.backlash_takeup = 0;
  Boot(&c, &s);
  static uint64_t rec[20000];
  uint32_t nrec = 0;
  double max_err = 0, sum = 0;
  long count = 0;
  const int32_t rev = config_rev_steps(&c), stops = 30;
  for (int k = 1; k <= stops; k++) {
    const int32_t from = motion_position();
    const int32_t to = static_cast<int32_t>(std::lround(double(k) * rev / stops));
    plant_record_steps(rec, 20000, &nrec);
    motion_move_to(to, 0, 0);
    RunUntil([] { return !motion_busy(); }, 10000000);
    plant_record_steps(nullptr, 0, nullptr);
    const long double n = to - from;
    Scurve sc{};
    if (scurve) {
      struct plan_scurve p;
      plan_scurve(&p, static_cast<uint32_t>(n), c.max_speed, c.acceleration, c.jerk);
      sc = {p.j, p.a, p.tj, p.ta, p.tv, p.t_acc, p.d_acc, n, p.t_total};
    }
    // The first step fixes the time origin (the start of the move is not observable at the plant).
    auto analytic = [&](long double i) {
      return kF * (scurve ? sc.Time(i) : TrapTime(n, c.max_speed, c.acceleration, i));
    };
    const long double t1 = analytic(1);
    for (uint32_t i = 1; i <= nrec; i++) {
      const long double want = analytic(i) - t1;
      const long double got = static_cast<long double>(rec[i - 1] - rec[0]);
      const double e = static_cast<double>(std::fabs(got - want));
      if (getenv("FW_BENCH_DEBUG") && e > 1) std::fprintf(stderr, "stop %d step %u/%u err %.2f\n", k, i, nrec, e);
      max_err = std::max(max_err, e);
      sum += e;
      count++;
    }
  }
  *mean_abs = sum / count;
  *n_steps = count;
  return max_err;
}

void BenchStepError() {
  double mean;
  long n;
  double m = StepError(false, &mean, &n);
  std::printf("step-error trapezoid: max |dt| %.3f ticks, mean %.3f ticks over %ld steps (30-stop block, 72 MHz)\n", m, mean, n);
  m = StepError(true, &mean, &n);
  std::printf("step-error s-curve (jerk 400000): max |dt| %.3f ticks, mean %.3f ticks over %ld steps\n", m, mean, n);
}

void BenchTrigger() {
  sim_settings s;
  sim_defaults(&s);
  s.plant.microsteps_per_rev = 3200;
  s.plant.gear_ratio = 10;
  s.plant.start_position = 12000;
  s.plant.shutter_jitter_us = 0;
  s.plant.shutter_lag_us = 50000;
  fw_config c;
  config_defaults(&c);
  c.gear_ratio = 10;
  c.focus_lead_us = 0;
  c.settle_us = 100000;
  c.min_trigger_interval_us = 0;
  Boot(&c, &s);
  homing_start(0);
  RunUntil([] { return !homing_active(); }, 60000000);
  double max_lat = 0, max_motion_lat = 0, max_exp_err = 0;
  int shots = 0;
  for (int k = 1; k <= 30; k++) {
    block_shoot(0, static_cast<int16_t>(k), 1, k * 1067, CIB_RUN_BLOCK_TRIGGER_LINE);
    // Settling ends settle_us after the main loop sees the last step done.
    RunUntil([] { return !motion_busy(); }, 10000000);
    const uint64_t last_step = plant_get()->last_step_tick;
    RunUntil([] { return !block_active(nullptr); }, 10000000);
    const uint32_t shutter = trigger_last_shutter_time(), requested = trigger_last_start_time();
    max_lat = std::max(max_lat, double(int32_t(shutter - requested)));
    max_motion_lat = std::max(max_motion_lat, double(int32_t(shutter - uint32_t(last_step))) - c.settle_us * 72.0);
    shots++;
  }
  (void)max_exp_err;
  std::printf("trigger latency end of settling -> shutter edge: max %.0f ticks (%.3f us) over %d stops\n", max_lat,
              max_lat / 72.0, shots);
  std::printf("trigger latency last step -> shutter edge minus settle time: max %.0f ticks (%.2f us)\n",
              max_motion_lat, max_motion_lat / 72.0);
}

cibtest::Received g_rx;
cibtest::Decoder* g_dec = nullptr;
void DecodeTx(void*, const uint8_t* d, size_t n) { g_dec->Feed(d, n, g_rx); }

void BenchExposureTimestamps() {
  // Shutter lag 50000.3 us without jitter: the reported exposure start minus the reported shutter
  // edge differs from the true lag only by the microsecond quantisation of the event fields; the
  // capture itself is exact to a tick.
  sim_settings s;
  sim_defaults(&s);
  s.plant.shutter_jitter_us = 0;
  s.plant.shutter_lag_us = 50000.3;
  s.plant.exposure_us = 20000;
  fw_config c;
  config_defaults(&c);
  c.focus_lead_us = 0;
  c.min_trigger_interval_us = 0;
  cibtest::Decoder dec;
  g_dec = &dec;
  g_rx = cibtest::Received{};
  sim_init(&s, DecodeTx, nullptr);
  int32_t d;
  core_configure(&c, &d);
  for (int k = 0; k < 50; k++) {
    trigger_start(0, static_cast<int16_t>(k));
    RunUntil([] { return !trigger_busy(); }, 10000000);
    RunUntil([] { return false; }, 777);  // move the next shutter edge to another sub-us phase
  }
  RunUntil([] { return false; }, 10000);
  double max_err = 0;
  for (const auto& e : g_rx.triggers)
    max_err = std::max(max_err, std::fabs(double(e.t_exposure_start_us - e.t_trigger_us) - 50000.3));
  std::printf("exposure timestamp: %zu exposures, max |reported (start - trigger) - true lag| %.2f us; capture "
              "resolution 1 tick = %.1f ns (emulator, STM32F103 TIM2 at 72 MHz; mps2-an385: 40 ns), event fields in us\n",
              g_rx.triggers.size(), max_err, 1e9 / 72e6);
}

void BenchHome() {
  sim_settings s;
  sim_defaults(&s);
  s.plant.microsteps_per_rev = 3200;
  s.plant.gear_ratio = 10;
  s.plant.switch_noise = 0.5;
  s.plant.switch_bounces = 4;
  s.plant.switch_bounce_us = 1200;
  fw_config c;
  config_defaults(&c);
  c.gear_ratio = 10;
  c.homing_backoff = 2400;
  c.acceleration = 80000;
  std::vector<double> bar, latch;
  for (int k = 0; k < 100; k++) {
    s.plant.seed = 1000 + k;
    s.plant.start_position = 4000 + 271.0 * k;  // different starts, some on the switch
    Boot(&c, &s);
    homing_start(0);
    RunUntil([] { return !homing_active(); }, 60000000);
    if (!homing_homed()) { std::printf("home: homing %d failed\n", k); continue; }
    double b = std::remainder(plant_get()->bar, 32000.0);
    bar.push_back(b);
  }
  double mean = 0;
  for (double b : bar) mean += b;
  mean /= bar.size();
  double var = 0, lo = 1e9, hi = -1e9;
  for (double b : bar) { var += (b - mean) * (b - mean); lo = std::min(lo, b); hi = std::max(hi, b); }
  std::printf("home repeatability: %zu homings, bar position at home std %.3f microsteps, range %.3f microsteps "
              "(switch noise 0.5 microsteps, 4 bounces within 1.2 ms, debounce 2 ms)\n",
              bar.size(), std::sqrt(var / (bar.size() - 1)), hi - lo);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "all";
  if (what == "step-error" || what == "all") BenchStepError();
  if (what == "trigger" || what == "all") { BenchTrigger(); BenchExposureTimestamps(); }
  if (what == "home" || what == "all") BenchHome();
  return 0;
}
