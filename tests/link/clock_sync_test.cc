// Clock sync against synthetic clocks: an MCU clock with a known offset and rate error, round trips
// with random delays both ways (and occasional long stalls). The fit must recover offset and drift
// within tolerances set by the delay jitter, and the round-trip filter must beat using every sample.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "clock_sync.h"

using cib::link::ClockSync;

namespace {

struct Truth {
  double offset_us;  // host - MCU at host time 0 (us)
  double drift;      // MCU rate error
  // MCU time of a host time: the MCU runs (1 + drift) times as fast, and lags by offset.
  int64_t Mcu(double host_us) const { return static_cast<int64_t>(std::llround((host_us - offset_us) * (1.0 + drift))); }
};

struct FitError {
  double offset_err_us;   // |fitted host(mcu) - true host(mcu)| at the last sample (us)
  double drift_err_ppm;
  double residual_us;
};

// n round trips every period_us; each way takes base_us + an exponential delay of mean jitter_us,
// and with probability stall_p one way stalls by stall_us more (a busy scheduler).
FitError Simulate(ClockSync& cs, const Truth& t, int n, double period_us, double base_us, double jitter_us, double stall_p,
             double stall_us, uint32_t seed) {
  std::mt19937 rng(seed);
  std::exponential_distribution<double> jitter(1.0 / jitter_us);
  std::uniform_real_distribution<double> u(0, 1);
  double host = 1e9;  // host clock (us) far from zero, as a real monotonic clock
  for (int i = 0; i < n; ++i, host += period_us) {
    const double there = base_us + jitter(rng) + (u(rng) < stall_p ? stall_us : 0);
    const double back = base_us + jitter(rng) + (u(rng) < stall_p ? stall_us : 0);
    const int64_t send = static_cast<int64_t>(host);
    const int64_t mcu = t.Mcu(host + there);
    const int64_t recv = static_cast<int64_t>(host + there + back);
    cs.AddSample(send, recv, mcu);
  }
  const auto& f = cs.fit();
  EXPECT_TRUE(f.valid);
  // True host time of the MCU time at the end: invert Mcu().
  const int64_t mcu_end = t.Mcu(host);
  const double host_true = static_cast<double>(mcu_end) / (1.0 + t.drift) + t.offset_us;
  // The fit's drift is d(host - mcu)/d(mcu) = 1/(1+drift) - 1 ~ -drift.
  const double fitted_rate_err = -(f.drift) / (1.0 + f.drift);
  return {std::fabs(cs.HostFromMcu(mcu_end) - host_true), std::fabs(fitted_rate_err - t.drift) * 1e6, f.residual_us};
}

TEST(ClockSync, RecoversOffsetAndDriftFromJitteryRoundTrips) {
  // A crystal 45 ppm fast, 2.5 s behind; round trips ~300 us with 100 us jitter each way (a pty).
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    ClockSync cs;  // window 64, half kept
    const Truth t{2.5e6, 45e-6};
    const FitError r = Simulate(cs, t, 400, 100000, 50, 100, 0.05, 20000, seed);
    EXPECT_LT(r.offset_err_us, 60) << "seed " << seed;
    EXPECT_LT(r.drift_err_ppm, 15) << "seed " << seed;
    EXPECT_LT(r.residual_us, 60) << "seed " << seed;
    EXPECT_GT(cs.fit().residual_us, 0);
  }
}

TEST(ClockSync, ExactClocksFitExactly) {
  ClockSync cs;
  const Truth t{-7.25e6, -120e-6};
  const FitError r = Simulate(cs, t, 100, 50000, 100, 1e-9, 0, 0, 3);
  EXPECT_LT(r.offset_err_us, 2.0);
  EXPECT_LT(r.drift_err_ppm, 0.1);
  EXPECT_LT(r.residual_us, 1.0);
  EXPECT_NEAR(cs.fit().min_rtt_us, 200, 1.0);
}

TEST(ClockSync, MinimumRoundTripFilterBeatsUsingEverySample) {
  // Frequent stalls of 5 ms on one way only: their midpoints are off by 2.5 ms.
  double err_filtered = 0, err_all = 0;
  for (uint32_t seed = 10; seed < 20; ++seed) {
    ClockSync filtered;
    ClockSync::Options all_opt;
    all_opt.keep_fraction = 1.0;
    ClockSync all(all_opt);
    const Truth t{1e6, 20e-6};
    err_filtered += Simulate(filtered, t, 300, 100000, 50, 50, 0.2, 5000, seed).offset_err_us;
    err_all += Simulate(all, t, 300, 100000, 50, 50, 0.2, 5000, seed).offset_err_us;
  }
  EXPECT_LT(err_filtered * 5, err_all) << "filtered " << err_filtered / 10 << " us, all " << err_all / 10 << " us";
  EXPECT_LT(err_filtered / 10, 50);
}

TEST(ClockSync, RejectsImpossibleSamplesAndResets) {
  ClockSync cs;
  EXPECT_FALSE(cs.AddSample(1000, 900, 5)) << "negative round trip";
  EXPECT_FALSE(cs.AddSample(0, 200000, 5)) << "round trip beyond max_rtt_us";
  EXPECT_TRUE(cs.AddSample(1000, 1200, 10));
  EXPECT_TRUE(cs.AddSample(2000, 2200, 1010));
  EXPECT_FALSE(cs.fit().valid) << "fewer than min_samples";
  EXPECT_TRUE(cs.AddSample(3000, 3200, 2010));
  ASSERT_TRUE(cs.fit().valid);
  EXPECT_NEAR(cs.HostFromMcu(4010), 5100, 1e-6);
  EXPECT_NEAR(cs.McuFromHost(5100), 4010, 1e-6);
  cs.Reset();
  EXPECT_FALSE(cs.fit().valid);
  EXPECT_EQ(cs.fit().n_samples, 0u);
}

}  // namespace
