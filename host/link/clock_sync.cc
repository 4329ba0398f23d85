#include "clock_sync.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace cib::link {

bool ClockSync::AddSample(int64_t host_send_us, int64_t host_recv_us, int64_t mcu_us) {
  const double rtt = static_cast<double>(host_recv_us - host_send_us);
  if (rtt < 0 || rtt > opt_.max_rtt_us) return false;
  // Midpoint without overflow or rounding: send + rtt / 2.
  samples_.push_back({mcu_us, static_cast<double>(host_send_us) + rtt / 2.0, rtt});
  while (samples_.size() > opt_.window) samples_.pop_front();
  Refit();
  return true;
}

void ClockSync::Reset() {
  samples_.clear();
  fit_ = ClockFit{};
}

void ClockSync::Refit() {
  ClockFit f;
  f.n_samples = samples_.size();
  if (samples_.size() < opt_.min_samples) {
    fit_ = f;
    return;
  }
  // Minimum-round-trip filter: the keep_fraction of samples with the shortest round trips.
  std::vector<const Sample*> by_rtt;
  by_rtt.reserve(samples_.size());
  for (const Sample& s : samples_) by_rtt.push_back(&s);
  std::sort(by_rtt.begin(), by_rtt.end(), [](const Sample* a, const Sample* b) { return a->rtt_us < b->rtt_us; });
  f.min_rtt_us = by_rtt.front()->rtt_us;
  size_t keep = static_cast<size_t>(std::ceil(opt_.keep_fraction * static_cast<double>(by_rtt.size())));
  keep = std::max(keep, opt_.min_samples);
  keep = std::min(keep, by_rtt.size());
  by_rtt.resize(keep);
  f.n_used = keep;

  // Least squares of y = host_mid - mcu against x = mcu - mcu_ref: y = offset + drift * x.
  // Centring x on its mean keeps the normal equations well conditioned (MCU times are ~1e9 us).
  double mean_mcu = 0;
  for (const Sample* s : by_rtt) mean_mcu += static_cast<double>(s->mcu_us - by_rtt.front()->mcu_us);
  mean_mcu /= static_cast<double>(keep);
  f.mcu_ref_us = by_rtt.front()->mcu_us + static_cast<int64_t>(std::llround(mean_mcu));
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  std::vector<double> xs(keep), ys(keep);
  for (size_t i = 0; i < keep; ++i) {
    const Sample* s = by_rtt[i];
    xs[i] = static_cast<double>(s->mcu_us - f.mcu_ref_us);
    ys[i] = s->host_mid_us - static_cast<double>(s->mcu_us);
    sx += xs[i];
    sy += ys[i];
    sxx += xs[i] * xs[i];
    sxy += xs[i] * ys[i];
  }
  const double n = static_cast<double>(keep);
  const double var_x = sxx - sx * sx / n;
  // All samples at (nearly) one MCU time: no slope to fit, take the mean offset.
  f.drift = var_x > 1.0 ? (sxy - sx * sy / n) / var_x : 0.0;
  f.offset_us = (sy - f.drift * sx) / n;
  double ss = 0;
  for (size_t i = 0; i < keep; ++i) {
    const double r = ys[i] - (f.offset_us + f.drift * xs[i]);
    ss += r * r;
  }
  f.residual_us = std::sqrt(ss / n);
  f.valid = true;
  fit_ = f;
}

double ClockSync::HostFromMcu(int64_t mcu_us) const {
  const double x = static_cast<double>(mcu_us - fit_.mcu_ref_us);
  return static_cast<double>(mcu_us) + fit_.offset_us + fit_.drift * x;
}

double ClockSync::McuFromHost(double host_us) const {
  // host = mcu + offset + drift (mcu - ref)  =>  mcu = (host - offset + drift ref) / (1 + drift)
  const double ref = static_cast<double>(fit_.mcu_ref_us);
  return (host_us - fit_.offset_us + fit_.drift * ref) / (1.0 + fit_.drift);
}

}  // namespace cib::link
