// One open camera through libgphoto2 (Debian libgphoto2-dev 2.5.30), and the cameras it detects: a
// thin layer that turns libgphoto2's calls and codes into C++ values and one-line messages, with the
// advice users of libgphoto2 need (a camera held by the desktop's gvfs, an unknown model or port).
// Not thread-safe: gphoto2_camera.h owns one on its own thread. Which camera: gphoto2_spec.h.
#ifndef CIB_CAPTURE_GPHOTO2_SESSION_H
#define CIB_CAPTURE_GPHOTO2_SESSION_H

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "camera_source.h"  // CameraError
#include "gphoto2_spec.h"

struct _Camera;
struct _GPContext;

namespace cib::capture {

struct DetectedCamera {
  std::string model;  // "Nikon DSC D750"
  std::string port;   // "usb:001,007"
};
// The cameras libgphoto2 detects now (its autodetection), in its order.
std::vector<DetectedCamera> DetectGphoto2Cameras();

// The processes that have a device node open (read from /proc/PID/fd): "gvfsd-gphoto2 (pid 1234)".
std::vector<std::string> ProcessesHolding(const std::string& device_path, const std::string& proc_root = "/proc");
// The message for a camera that cannot be claimed: who holds it and how to free it.
std::string ClaimAdvice(const std::string& port, const std::string& usb_device_root = "/dev/bus/usb",
                        const std::string& proc_root = "/proc");

struct Gphoto2Event {
  enum class Kind { kTimeout, kFileAdded, kCaptureComplete, kOther } kind = Kind::kTimeout;
  std::string folder, name;  // kFileAdded
};

class Gphoto2Session {
 public:
  struct Options {
    std::string usb_device_root = "/dev/bus/usb";  // where a claimed camera's node is looked for
    std::string proc_root = "/proc";               // ... and the processes holding it
  };
  // Opens the camera that `spec` names among those detected; CameraError otherwise (no camera, not
  // that one, held by another program: which and how to free it).
  Gphoto2Session(const Gphoto2Spec& spec, const Options& options);
  ~Gphoto2Session();
  Gphoto2Session(const Gphoto2Session&) = delete;
  Gphoto2Session& operator=(const Gphoto2Session&) = delete;

  const DetectedCamera& camera() const { return camera_; }

  // Each returns libgphoto2's code (GP_OK = 0, < 0 an error: Text(code) says it).
  int TriggerCapture();
  int WaitForEvent(int timeout_ms, Gphoto2Event* event);
  int Download(const std::string& folder, const std::string& name, std::vector<uint8_t>* bytes);
  int Delete(const std::string& folder, const std::string& name);
  // Sets a configuration widget by name ("capturetarget" to "Memory card"); GP_ERROR_BAD_PARAMETERS
  // if the camera has no such widget.
  int SetConfig(const std::string& name, const std::string& value);
  // "I/O problem (Could not claim interface ...)": the code's text and the context's last error.
  std::string Text(int code) const;
  // libgphoto2 gives up what it waits for (a busy camera it retries) once *cancel is true.
  void SetCancel(const std::atomic<bool>* cancel) { hooks_.cancel = cancel; }

  // Whether a code means the camera is gone (unplugged, or its USB connection broke).
  static bool Lost(int code);

  // What libgphoto2's context tells us (its callbacks write here).
  struct Hooks {
    std::string last_error;                  // the context's last error message
    const std::atomic<bool>* cancel = nullptr;
  };

 private:
  _GPContext* context_ = nullptr;
  _Camera* handle_ = nullptr;
  DetectedCamera camera_;
  Hooks hooks_;
};

}  // namespace cib::capture

#endif
