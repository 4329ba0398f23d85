// Camera sources: where frames come from. Every source delivers frames with the host time of their
// capture and its own frame counter; pairing them with trigger events is frame_pairer.h's job.
//
//   "gphoto2:" | "gphoto2:MODEL" | "gphoto2:usb:BUS,DEV"
//                           a tethered camera through libgphoto2 (gphoto2_camera.h)
//   "aravis:" | "aravis:DEVICE-ID"
//                           a GenICam camera (GigE Vision, USB3 Vision) through Aravis (aravis_source.h)
//   "v4l2:/dev/videoN"      a V4L2 device through OpenCV (cv::CAP_V4L2)
//   "gstreamer:PIPELINE"    a GStreamer pipeline ending in appsink (cv::CAP_GSTREAMER)
//   "files:DIR"             an image sequence (replay): the images of DIR in name order
//   "synthetic"             the renderer of host/render, exposed at each shutter edge (synthetic_camera.h)
//
// What a source promises, whatever the camera:
//  1. Trigger: kLine, the camera exposes at the firmware's shutter edge (a release cable, a trigger
//     input) and OnShutter tells the source of each edge; or kHost, the host makes it expose, with
//     Trigger() at each settled stop (libgphoto2's trigger capture over USB, a GenICam software
//     trigger), and the source answers each request with a kExposed notice once the exposure is
//     over (the bar may move then), while its files may still be on their way.
//  2. Frames (Next): the image to measure, decoded, and the camera's own files of that exposure
//     kept byte for byte (JPEG, RAW or both), with their per-frame facts (EXIF, ...) as metadata.
//     Frame::t_us is host monotonic time (HostTimeUs: the clock of the link and the pairer); a
//     source whose camera stamps its frames maps its clock to that one.
//  3. Notices (NextNotice): exposures done, the camera unplugged and back, and a fault (the camera
//     busy or silent beyond its watchdog), each with one line for the operator.
#ifndef CIB_CAPTURE_CAMERA_SOURCE_H
#define CIB_CAPTURE_CAMERA_SOURCE_H

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "camera_setting.h"
#include "frame_pairer.h"

namespace cib::capture {

// A camera that cannot be opened or read: the message names the source and the reason.
class CameraError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class TriggerMode {
  kLine,  // the firmware's shutter line fires the camera ("cable")
  kHost,  // the host asks the camera to expose ("usb" for libgphoto2)
};

// One file as the camera wrote it, kept byte for byte.
struct OriginalFile {
  std::string name;            // the camera's name for it ("DSC_0042.NEF")
  std::vector<uint8_t> bytes;
};

struct CapturedImage {
  cv::Mat image;  // to measure: 8-bit grey or BGR; empty when no original could be decoded (RAW alone)
  Frame frame;    // counter, capture time (host monotonic us), id
  std::vector<OriginalFile> originals;      // the camera's files of this exposure (none: synthetic, V4L2)
  int decoded_from = -1;                    // the original `image` was decoded from (-1: none of them)
  nlohmann::json metadata = nlohmann::json::object();  // per-frame facts, stored with the frame
};

// A host-triggered exposure asked for (TriggerMode::kHost).
struct ShotRequest {
  int block = 0, stop = 0;
  int32_t position = 0;  // where the bar stands (microsteps)
};

struct CameraNotice {
  enum class Kind {
    kExposed,    // a ShotRequest's exposure is over (block, stop; t_us when it was triggered)
    kUnplugged,  // the camera is gone; the source looks for it again
    kBack,       // ... and is back, open again
    kFault,      // the camera cannot go on (busy or silent beyond the watchdog, refused the trigger)
  };
  Kind kind = Kind::kExposed;
  int block = -1, stop = -1;
  int64_t t_us = 0;     // host monotonic (us)
  bool ok = true;       // kExposed: false when the camera refused the trigger (message says why)
  std::string message;  // one line
};

// How a source's frames follow their exposures, for the pairer (frame_pairer.h).
struct FrameTiming {
  int64_t max_lag_us = 0;  // > 0: a frame may come up to this long after its exposure, later than the
                           // next shot: the first pairing goes by order (0: the pairer's defaults)
  int64_t jitter_us = 0;   // how much that lag varies from frame to frame (the pairing window's floor)
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  // The source as given ("v4l2:/dev/video0"), with the camera found if it says more.
  virtual std::string Describe() const = 0;
  virtual TriggerMode trigger_mode() const { return TriggerMode::kLine; }
  virtual FrameTiming frame_timing() const { return {}; }
  // The firmware reported a shutter edge. A real camera saw the shutter line itself and ignores
  // this; the synthetic camera exposes a frame.
  virtual void OnShutter(const Shot& shot) { (void)shot; }
  // kHost: expose now for this stop; returns at once (the answer is a kExposed notice).
  virtual void Trigger(const ShotRequest& request) { (void)request; }
  // The next frame, waiting up to timeout_ms; nullopt if none came in that time (a camera that never
  // delivers a frame is seen here, and its trigger times out in the pairer).
  virtual std::optional<CapturedImage> Next(int timeout_ms) = 0;
  // The next notice, at once, or nullopt.
  virtual std::optional<CameraNotice> NextNotice() { return std::nullopt; }
};

// How a source is to run, from station.toml ([trigger] mode, [camera]).
struct CameraOptions {
  TriggerMode trigger = TriggerMode::kLine;
  bool keep_on_card = false;     // libgphoto2: captures to the card and left there, else RAM / deleted
  double busy_timeout_s = 10.0;  // a camera busy or silent longer than this is a fault
  // GenICam cameras (aravis:): the input the shutter line is wired to (kLine), exposure and gain.
  std::string trigger_line = "Line0";
  CameraSetting exposure_us;     // microseconds
  CameraSetting gain;            // the camera's unit (dB on most)
};

// Open a camera, device, pipeline or image sequence ("synthetic" is built by MakeSyntheticCamera).
// Only libgphoto2 and GenICam cameras can be host-triggered: kHost for another source is a CameraError.
std::unique_ptr<CameraSource> OpenCameraSource(const std::string& spec, const CameraOptions& options = {});

// Host monotonic time now (us): the clock frames are stamped with, the link's (link::HostNowUs).
int64_t HostTimeUs();

}  // namespace cib::capture

#endif
