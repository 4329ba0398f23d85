// The synthetic camera (the embedded default camera of the system): at each shutter edge reported
// by the firmware it renders the frame that a camera at the bar's position would take, with the
// renderer of host/render, and delivers it after a shutter-to-frame lag. A drop rate simulates a
// camera that loses frames (fault campaign).
#ifndef CIB_CAPTURE_SYNTHETIC_CAMERA_H
#define CIB_CAPTURE_SYNTHETIC_CAMERA_H

#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <random>

#include "camera_source.h"
#include "render/frame_renderer.h"
#include "render/scene.h"
#include "station/units.h"

namespace cib::capture {

struct SyntheticCameraOptions {
  int64_t lag_us = 60000;        // frame time after the exposure start (us)
  double drop_rate = 0.0;        // probability that an exposure delivers no frame
  uint64_t seed = 1;             // noise and drops
  // The simulated world's error of the bar's angle at a shot (deg: true minus commanded), from the
  // emulator's truth log; unset or nullopt: the bar is where the firmware says it is.
  std::function<std::optional<double>(const Shot&)> bar_error_deg;
};

class SyntheticCamera : public CameraSource {
 public:
  // The firmware's block number indexes scene.blocks (0 -> "I", 1 -> "II").
  SyntheticCamera(const render::Scene& scene, const station::Drive& drive, SyntheticCameraOptions options);
  std::string Describe() const override { return "synthetic"; }
  void OnShutter(const Shot& shot) override;
  std::optional<CapturedImage> Next(int timeout_ms) override;
  int dropped() const { return dropped_; }

 private:
  render::Scene scene_;
  render::FrameRenderer renderer_;
  station::Drive drive_;
  SyntheticCameraOptions options_;
  std::mt19937_64 rng_;
  std::deque<CapturedImage> ready_;
  uint64_t count_ = 0;
  int dropped_ = 0;
};

}  // namespace cib::capture

#endif
