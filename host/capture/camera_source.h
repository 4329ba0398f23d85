// Camera sources: where frames come from. Every source delivers frames with the host time of their
// capture and its own frame counter; pairing them with trigger events is frame_pairer.h's job.
//
//   "v4l2:/dev/videoN"      a V4L2 device through OpenCV (cv::CAP_V4L2)
//   "gstreamer:PIPELINE"    a GStreamer pipeline ending in appsink (cv::CAP_GSTREAMER)
//   "files:DIR"             an image sequence (replay): the images of DIR in name order
//   "synthetic"             the renderer of host/render, exposed at each shutter edge (synthetic_camera.h)
#ifndef CIB_CAPTURE_CAMERA_SOURCE_H
#define CIB_CAPTURE_CAMERA_SOURCE_H

#include <opencv2/core.hpp>

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "frame_pairer.h"

namespace cib::capture {

// A camera that cannot be opened or read: the message names the source and the reason.
class CameraError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CapturedImage {
  cv::Mat image;  // 8-bit grey or BGR as the source gives it
  Frame frame;    // counter, capture time, id
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  // The source as given ("v4l2:/dev/video0").
  virtual std::string Describe() const = 0;
  // The firmware reported a shutter edge. A real camera saw the shutter line itself and ignores
  // this; the synthetic camera exposes a frame.
  virtual void OnShutter(const Shot& shot) { (void)shot; }
  // The next frame, waiting up to timeout_ms; nullopt if none came in that time (a camera that never
  // delivers a frame is seen here, and its trigger times out in the pairer).
  virtual std::optional<CapturedImage> Next(int timeout_ms) = 0;
};

// Open a device, pipeline or image sequence ("synthetic" is built by MakeSyntheticCamera).
std::unique_ptr<CameraSource> OpenCameraSource(const std::string& spec);

// Host time now (us, CLOCK_REALTIME, the clock frames are stamped with).
int64_t HostTimeUs();

}  // namespace cib::capture

#endif
