// A tethered camera (DSLR, mirrorless) through libgphoto2, as a camera source (camera_source.h).
//
// One camera session is opened when the source is made and kept for the whole station session (a
// gphoto2 process per shot costs seconds); one thread of its own does every libgphoto2 call, in
// this order of concerns:
//  1. the camera's events first: each file added is downloaded (and deleted from the camera unless
//     keep_on_card); the files of one exposure (DSC_0042.JPG and DSC_0042.NEF) make one frame, kept
//     byte for byte, its time the host time of the first one's arrival (the pairer learns the lag);
//     a capture-complete answers the oldest host trigger with a kExposed notice (so the bar may
//     move while the files come);
//  2. then one queued request: a host trigger (kHost, `[trigger] mode = "usb"`), retried while the
//     camera says busy, or a job posted by the caller (tests, configuration).
// In cable mode (kLine) the camera exposes at the firmware's shutter edge by itself and only its
// files are awaited; a file that never comes is a missed frame, whose stop the acquisition shoots
// again.
//
// The pitfalls, each a clear message and no hang:
//  * the camera held by another program (the desktop's gvfs): the source cannot be made, and the
//    message names the process and how to free it (gphoto2_session.h, ClaimAdvice);
//  * a camera busy or silent (a low battery makes some bodies report busy for many seconds, and
//    libgphoto2 busy-waits): a watchdog, checked whenever the caller asks for frames or notices,
//    turns a call running longer than busy_timeout_s into a kFault notice with its text, and asks
//    libgphoto2 to cancel;
//  * the camera unplugged: a kUnplugged notice, then the camera is looked for every half second
//    (by model: it comes back at another USB address), opened again, and kBack is noticed.
#ifndef CIB_CAPTURE_GPHOTO2_CAMERA_H
#define CIB_CAPTURE_GPHOTO2_CAMERA_H

#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "camera_source.h"
#include "gphoto2_session.h"

namespace cib::capture {

struct Gphoto2Timing {
  int event_poll_ms = 50;         // wait for the camera's next event when nothing is queued
  int companion_ms = 400;         // the files of one exposure come within this of each other
  int reconnect_period_ms = 500;  // an unplugged camera is looked for this often
};

class Gphoto2Camera : public CameraSource {
 public:
  // Opens the camera (CameraError: none found, not that one, held by another program).
  Gphoto2Camera(const std::string& source, const CameraOptions& options, const Gphoto2Session::Options& session = {},
                const Gphoto2Timing& timing = {});
  ~Gphoto2Camera() override;

  std::string Describe() const override;
  TriggerMode trigger_mode() const override;
  // A body writes its file, then reports it: up to seconds after the exposure, varying with the file.
  FrameTiming frame_timing() const override { return {5000000, 150000}; }
  void Trigger(const ShotRequest& request) override;
  std::optional<CapturedImage> Next(int timeout_ms) override;
  std::optional<CameraNotice> NextNotice() override;

  // Runs job on the camera's thread with the open session, between the camera's events (after the
  // requests queued before it); dropped while the camera is unplugged.
  void Post(std::function<void(Gphoto2Session&)> job);

  struct State;  // shared with the camera's thread, which may outlive this object (a call that never returns)

 private:
  std::shared_ptr<State> state_;
  std::thread thread_;
};

}  // namespace cib::capture

#endif
