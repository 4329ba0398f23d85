// The virtual camera as a station's camera (tests of whole sessions through libgphoto2): what a
// real camera's shutter line and the targets in front of it are to the session. At each shutter
// edge (cable mode) or host trigger (USB mode) the picture the synthetic renderer gives for the
// stop becomes the virtual camera's next picture, on the camera's own thread, so that it is what
// the next capture downloads; on the cable, the capture is then injected as the shutter line would
// make the camera take it. Everything else is the gphoto2 source's own doing. The pictures of the
// planned stops are rendered when it is made, so that a shot costs what a camera's does.
#ifndef CIB_TESTS_SUPPORT_VIRTUAL_STATION_CAMERA_H
#define CIB_TESTS_SUPPORT_VIRTUAL_STATION_CAMERA_H

#include <map>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "capture/gphoto2_camera.h"
#include "render/frame_renderer.h"
#include "render/scene.h"
#include "station/session_store.h"
#include "station/units.h"

namespace cib::testing {

// The pictures served for each (block, stop), in the order they were: shared with the test, as the
// session's camera goes when the session ends.
class ServedPictures {
 public:
  void Add(int block, int stop, std::vector<uint8_t> bytes);
  std::vector<std::vector<uint8_t>> Of(int block, int stop) const;

 private:
  mutable std::mutex mu_;
  std::map<std::pair<int, int>, std::vector<std::vector<uint8_t>>> served_;
};

class VirtualStationCamera : public capture::CameraSource {
 public:
  // camera: the source the session opened (a Gphoto2Camera on the virtual camera).
  VirtualStationCamera(std::unique_ptr<capture::CameraSource> camera, const render::Scene& scene, const station::Drive& drive,
                       const station::SessionPlan& plan, std::shared_ptr<ServedPictures> served);

  std::string Describe() const override { return camera_->Describe(); }
  capture::TriggerMode trigger_mode() const override { return camera_->trigger_mode(); }
  capture::FrameTiming frame_timing() const override { return camera_->frame_timing(); }
  void OnShutter(const capture::Shot& shot) override;
  void Trigger(const capture::ShotRequest& request) override;
  std::optional<capture::CapturedImage> Next(int timeout_ms) override { return camera_->Next(timeout_ms); }
  std::optional<capture::CameraNotice> NextNotice() override { return camera_->NextNotice(); }

 private:
  void Serve(int block, int stop, int32_t position, bool inject);
  std::vector<uint8_t> PictureAt(int block, int32_t position) const;

  std::unique_ptr<capture::CameraSource> camera_;
  capture::Gphoto2Camera* gphoto2_;
  render::Scene scene_;
  render::FrameRenderer renderer_;
  station::Drive drive_;
  std::map<std::pair<int, int32_t>, std::vector<uint8_t>> pictures_;  // by (block, position)
  std::shared_ptr<ServedPictures> served_;
};

}  // namespace cib::testing

#endif
