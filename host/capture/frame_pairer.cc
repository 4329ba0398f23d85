#include "frame_pairer.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace cib::capture {

FramePairer::FramePairer(PairerOptions options) : options_(options), lag_us_(static_cast<double>(options.initial_lag_us)) {}

void FramePairer::AddShot(const Shot& shot) { shots_.push_back(shot); }

void FramePairer::AddFrame(const Frame& frame) {
  last_frame_us_ = frames_seen_ ? std::max(last_frame_us_, frame.t_us) : frame.t_us;
  frames_seen_ = true;
  // Keep frames in the camera's order (sources deliver them in order; a replay may not).
  auto it = std::upper_bound(frames_.begin(), frames_.end(), frame,
                             [](const Frame& a, const Frame& b) { return a.camera_seq < b.camera_seq; });
  frames_.insert(it, frame);
}

int64_t FramePairer::window_us() const {
  if (!learnt_) return options_.initial_window_us;
  return std::max<int64_t>(options_.min_window_us, static_cast<int64_t>(4.0 * spread_us_));
}

int FramePairer::OldestShotBefore(const Frame& f) const {
  int oldest = -1;
  for (size_t i = 0; i < shots_.size(); ++i) {
    const int64_t ref = shots_[i].ReferenceUs();
    if (ref > f.t_us || f.t_us - ref > options_.initial_window_us) continue;
    if (oldest < 0 || ref < shots_[static_cast<size_t>(oldest)].ReferenceUs()) oldest = static_cast<int>(i);
  }
  return oldest;
}

std::vector<Shot> FramePairer::ExpireShots() {
  std::vector<Shot> expired(shots_.begin(), shots_.end());
  shots_.clear();
  return expired;
}

PairerUpdate FramePairer::Poll(int64_t now_us) {
  PairerUpdate out;
  const int64_t window = window_us();
  for (auto f = frames_.begin(); f != frames_.end();) {
    // The nearest and second-nearest shots to this frame's expected reference time.
    const double expected_ref = static_cast<double>(f->t_us) - lag_us_;
    int best = -1, second = -1;
    double best_d = 0, second_d = 0;
    for (size_t i = 0; i < shots_.size(); ++i) {
      const double d = std::abs(static_cast<double>(shots_[i].ReferenceUs()) - expected_ref);
      if (best < 0 || d < best_d) {
        second = best;
        second_d = best_d;
        best = static_cast<int>(i);
        best_d = d;
      } else if (second < 0 || d < second_d) {
        second = static_cast<int>(i);
        second_d = d;
      }
    }
    bool inside = best >= 0 && best_d <= static_cast<double>(window);
    bool ambiguous = inside && second >= 0 && second_d <= static_cast<double>(window) &&
                     second_d - best_d < static_cast<double>(window) / 2;
    if (options_.by_order) {
      best = OldestShotBefore(*f);
      inside = best >= 0;
      ambiguous = false;
    }
    if (inside && !ambiguous) {
      const Shot shot = shots_[static_cast<size_t>(best)];
      const int64_t lag = f->t_us - shot.ReferenceUs();
      // Learn the lag and its spread from this pairing.
      if (!learnt_) {
        lag_us_ = static_cast<double>(lag);
        spread_us_ = static_cast<double>(options_.min_window_us) / 4.0;
        learnt_ = true;
      } else {
        const double e = static_cast<double>(lag) - lag_us_;
        lag_us_ += options_.gain * e;
        spread_us_ = std::sqrt((1.0 - options_.gain) * spread_us_ * spread_us_ + options_.gain * e * e);
      }
      out.paired.push_back({shot, *f, lag});
      shots_.erase(shots_.begin() + best);
      f = frames_.erase(f);
      continue;
    }
    if (now_us - f->t_us > options_.orphan_grace_us) {
      out.orphans.push_back(*f);
      f = frames_.erase(f);
      continue;
    }
    ++f;
  }
  for (auto s = shots_.begin(); s != shots_.end();) {
    // (By order, a shot older than the longest lag with a frame after it lost its frame.)
    const bool passed = options_.by_order && frames_seen_ && last_frame_us_ - s->ReferenceUs() > options_.initial_window_us;
    if (passed || now_us - s->t_received_us > options_.frame_timeout_us) {
      out.timed_out.push_back(*s);
      s = shots_.erase(s);
    } else {
      ++s;
    }
  }
  return out;
}

}  // namespace cib::capture
