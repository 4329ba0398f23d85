#include "camera_clock.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace cib::capture {

void CameraClock::AddFrame(int64_t t_cam_us, int64_t host_arrival_us) {
  if (!samples_.empty() && t_cam_us < samples_.back().cam_us) samples_.clear();  // the camera's clock restarted
  samples_.push_back({t_cam_us, static_cast<double>(host_arrival_us - t_cam_us)});
  while (samples_.size() > opt_.window) samples_.pop_front();
  Refit();
}

void CameraClock::Refit() {
  fit_ = {};
  fit_.n_frames = samples_.size();
  if (samples_.empty()) return;
  fit_.valid = true;
  const int64_t first = samples_.front().cam_us, span = samples_.back().cam_us - first;
  // The earliest frame (smallest delay) of each span of camera time.
  std::vector<Sample> edge;
  if (span >= opt_.min_span_us && opt_.bins >= 2) {
    std::vector<const Sample*> best(opt_.bins, nullptr);
    for (const Sample& s : samples_) {
      size_t b = static_cast<size_t>(static_cast<double>(s.cam_us - first) / static_cast<double>(span) * static_cast<double>(opt_.bins));
      b = std::min(b, opt_.bins - 1);
      if (!best[b] || s.delay_us < best[b]->delay_us) best[b] = &s;
    }
    for (const Sample* s : best)
      if (s) edge.push_back(*s);
  }
  double mean_t = 0;
  for (const Sample& s : samples_) mean_t += static_cast<double>(s.cam_us - first);
  fit_.cam_ref_us = first + static_cast<int64_t>(std::llround(mean_t / static_cast<double>(samples_.size())));
  if (edge.size() >= 3) {
    double st = 0, sd = 0;
    for (const Sample& s : edge) st += static_cast<double>(s.cam_us - fit_.cam_ref_us), sd += s.delay_us;
    mean_t = st / static_cast<double>(edge.size());
    const double mean_d = sd / static_cast<double>(edge.size());
    double stt = 0, std_ = 0;
    for (const Sample& s : edge) {
      const double t = static_cast<double>(s.cam_us - fit_.cam_ref_us) - mean_t;
      stt += t * t, std_ += t * (s.delay_us - mean_d);
    }
    fit_.drift = stt > 0 ? std_ / stt : 0.0;
    fit_.offset_us = mean_d - fit_.drift * mean_t;
  } else {
    fit_.offset_us = samples_.front().delay_us;  // lowered to the smallest delay below
  }
  // Lowered until no frame arrived before its mapped time.
  double below = 0;
  for (const Sample& s : samples_) {
    const double line = fit_.offset_us + fit_.drift * static_cast<double>(s.cam_us - fit_.cam_ref_us);
    below = std::max(below, line - s.delay_us);
  }
  fit_.offset_us -= below;
}

int64_t CameraClock::HostFromCamera(int64_t t_cam_us) const {
  const double dt = static_cast<double>(t_cam_us - fit_.cam_ref_us);
  return t_cam_us + static_cast<int64_t>(std::llround(fit_.offset_us + fit_.drift * dt));
}

}  // namespace cib::capture
