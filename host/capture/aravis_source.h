// GenICam cameras (GigE Vision, USB3 Vision) through Aravis, as a camera source (camera_source.h).
//
//   "aravis:"            the one camera Aravis sees (several: refused, naming them)
//   "aravis:DEVICE-ID"   a camera by its Aravis id ("Basler-21234567", as `cib ports` lists it), its
//                        physical id, or its address ("192.168.2.10"); "aravis:Fake_1" is Aravis's
//                        in-process fake camera (its Fake interface, enabled for that id only)
//
// Opening (one clear CameraError for each refusal: no such camera, a trigger line it does not
// have, an exposure or gain outside its range, no software trigger):
//  1. acquisition continuous, the frame-start trigger on: kLine, the camera's input line
//     (`[camera] trigger_line`, "Line0" unless said) takes the firmware's shutter line; kHost, the
//     trigger source is "Software" and Trigger() fires it at each settled stop;
//  2. exposure and gain as station.toml says (a fixed value, "auto", or left as the camera is);
//  3. the pixel format: Mono8 when the camera has it, else a mono or Bayer format converted to
//     8-bit grey here (Bayer by OpenCV's bilinear demosaic; more bits scaled down linearly);
//  4. a stream with its own buffers, read by a thread of this source.
// Frames: the camera's timestamp of the exposure mapped to host monotonic time (camera_clock.h;
// a camera without timestamps: the arrival time); metadata["camera"] (camera_facts.h: vendor,
// model, serial, exposure, gain, source "genicam") and metadata["genicam"] (device id, frame id,
// camera timestamp, pixel format, trigger). kHost: each trigger is answered by a kExposed notice
// when its frame has come (the exposure is surely over), or with ok=false and the camera's reason.
// A GigE camera that stops answering (control lost: unplugged, powered off) is a kUnplugged
// notice; it is looked for again by its id every second and kBack noticed once it streams.
#ifndef CIB_CAPTURE_ARAVIS_SOURCE_H
#define CIB_CAPTURE_ARAVIS_SOURCE_H

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "camera_source.h"

namespace cib::capture {

// One camera Aravis sees (`cib ports`).
struct AravisDevice {
  std::string id, vendor, model, serial, address, protocol;  // protocol: "GigEVision", "USB3Vision", "Fake"
};

// The cameras on every interface (GigE discovery takes up to about a second); with_fake also lists
// Aravis's in-process fake camera.
std::vector<AravisDevice> ListAravisCameras(bool with_fake = false);

class AravisCamera : public CameraSource {
 public:
  AravisCamera(const std::string& source, const CameraOptions& options);
  ~AravisCamera() override;

  std::string Describe() const override;
  TriggerMode trigger_mode() const override;
  // A frame reaches the host within a few tens of milliseconds of its exposure.
  FrameTiming frame_timing() const override { return {0, 20000}; }
  void Trigger(const ShotRequest& request) override;
  std::optional<CapturedImage> Next(int timeout_ms) override;
  std::optional<CameraNotice> NextNotice() override;

  struct State;  // shared with the stream thread

 private:
  std::shared_ptr<State> state_;
  std::thread thread_;
};

}  // namespace cib::capture

#endif
