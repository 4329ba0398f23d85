#include "synthetic_camera.h"

#include <chrono>
#include <thread>

namespace cib::capture {

SyntheticCamera::SyntheticCamera(const render::Scene& scene, const station::Drive& drive, SyntheticCameraOptions options)
    : scene_(scene), renderer_(scene), drive_(drive), options_(options), rng_(options.seed) {}

void SyntheticCamera::OnShutter(const Shot& shot) {
  if (shot.block < 0 || shot.block >= static_cast<int>(scene_.blocks.size()))
    throw CameraError("synthetic camera: block " + std::to_string(shot.block) + " is not in the scene (it has " +
                      std::to_string(scene_.blocks.size()) + ")");
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (u(rng_) < options_.drop_rate) {
    ++dropped_;
    return;
  }
  const render::BlockPlan& block = scene_.blocks[static_cast<size_t>(shot.block)];
  // The bar is where the firmware says it is: alpha from the microsteps since homing (the same bar
  // angle for both blocks; block II differs by its own R0, the camera turned on the bar), plus the
  // simulated drive's error when the world says what it is.
  double alpha_deg = drive_.Degrees(shot.position);
  if (options_.bar_error_deg)
    if (const std::optional<double> e = options_.bar_error_deg(shot)) alpha_deg += *e;
  render::FrameConditions conditions = render::BlockFrameConditions(scene_, block, alpha_deg);
  std::normal_distribution<double> gain(1.0, scene_.imaging.exposure_sigma);
  conditions.gain = gain(rng_);
  conditions.seed = rng_();
  CapturedImage out;
  out.image = renderer_.Render(render::BlockPose(block, alpha_deg), conditions).image;
  out.frame.camera_seq = count_++;
  out.frame.t_us = shot.ReferenceUs() + options_.lag_us;
  out.frame.id = "synthetic#" + std::to_string(out.frame.camera_seq);
  ready_.push_back(std::move(out));
}

std::optional<CapturedImage> SyntheticCamera::Next(int timeout_ms) {
  if (ready_.empty()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min(timeout_ms, 20)));
    return std::nullopt;
  }
  CapturedImage out = std::move(ready_.front());
  ready_.pop_front();
  return out;
}

}  // namespace cib::capture
