// A camera for unit tests of the acquisition: at each shutter edge it delivers the frame the
// synthetic renderer gives for the bar's position, stamped a fixed lag after the exposure; chosen
// shots bring no frame (a camera that missed them); it can be unplugged and plugged back, and
// report a fault. The frames of the planned stops are rendered when it is made (once per process),
// so that a shutter edge costs no rendering time. Made host-triggered (TriggerMode::kHost), it
// exposes at each Trigger instead and answers it with a kExposed notice (ok = false for a dropped one).
#ifndef CIB_TESTS_SUPPORT_FAKE_CAMERA_H
#define CIB_TESTS_SUPPORT_FAKE_CAMERA_H

#include <deque>
#include <map>
#include <mutex>
#include <utility>

#include "capture/camera_source.h"
#include "render/scene.h"
#include "station/session_store.h"
#include "station/units.h"

namespace cib::testing {

class FakeCamera : public capture::CameraSource {
 public:
  FakeCamera(const render::Scene& scene, const station::Drive& drive, const station::SessionPlan& plan,
             int64_t lag_us = 5000, capture::TriggerMode mode = capture::TriggerMode::kLine);
  std::string Describe() const override { return "fake camera"; }
  capture::TriggerMode trigger_mode() const override { return mode_; }
  void OnShutter(const capture::Shot& shot) override;
  void Trigger(const capture::ShotRequest& request) override;
  std::optional<capture::CapturedImage> Next(int timeout_ms) override;

  // The next `times` shutter edges at (block, stop) bring no frame.
  void Drop(int block, int stop, int times = 1);
  // The cable pulled (no frames until plugged back; noticed as a real source does) / plugged back.
  void Unplug();
  void Plug();
  // A fault as a source's watchdog reports it.
  void Fault(const std::string& message);
  std::optional<capture::CameraNotice> NextNotice() override;
  // Every shutter edge (or host trigger) seen, in order: (block, stop).
  std::vector<std::pair<int, int>> shutters() const;

 private:
  bool Expose(const capture::Shot& shot);  // false: no frame (dropped, unplugged)

  render::Scene scene_;
  station::Drive drive_;
  int64_t lag_us_;
  capture::TriggerMode mode_;
  mutable std::mutex mu_;
  std::map<std::pair<int, int>, int> drops_;
  std::vector<std::pair<int, int>> shutters_;
  std::deque<capture::CapturedImage> ready_;
  std::deque<capture::CameraNotice> notices_;
  bool unplugged_ = false;
  uint64_t count_ = 0;
};

}  // namespace cib::testing

#endif
