// A camera's own clock -> host monotonic time, from its frames alone (no round trip to time).
//
// A machine-vision camera stamps each frame with its own clock, t_cam, at the exposure; the frame
// reaches the host at t_arrival = t_cam + offset + d, where offset is host minus camera time and d
// >= d_min > 0 is readout, transfer and scheduling, which only ever add. So the delay
// t_arrival - t_cam has a sharp lower edge — offset + d_min — drifting slowly with the rate error of
// the camera's oscillator, and every frame above that edge was late, not early. The map is a line
// through that lower edge:
//     t_host = t_cam + offset + drift * (t_cam - cam_ref)
// fitted, over the last `window` frames, by least squares through the earliest frame of each of
// up to `bins` equal spans of camera time (with less than `min_span_us` of camera time: no drift,
// offset = the smallest delay), then lowered until no frame lies below it. The frame's host time
// is therefore its exposure as the camera saw it, plus the shortest delay ever seen (a constant the
// frame pairer's learnt lag takes up), without the delays' jitter (a whole frame on the wire).
// A camera time that goes back (the camera restarted its clock) starts the map again.
#ifndef CIB_CAPTURE_CAMERA_CLOCK_H
#define CIB_CAPTURE_CAMERA_CLOCK_H

#include <cstddef>
#include <cstdint>
#include <deque>

namespace cib::capture {

struct CameraClockFit {
  bool valid = false;      // at least one frame
  int64_t cam_ref_us = 0;  // camera time the line is expanded about (us)
  double offset_us = 0;    // host - camera time at cam_ref, shortest delay included (us)
  double drift = 0;        // d(host - camera)/d(camera): the camera oscillator's rate error (1e-6 = 1 ppm)
  size_t n_frames = 0;     // frames in the window
};

class CameraClock {
 public:
  struct Options {
    size_t window = 256;           // frames kept
    size_t bins = 8;               // spans of camera time whose earliest frame defines the edge
    int64_t min_span_us = 10000000;  // less camera time than this in the window: offset only
  };
  CameraClock() : CameraClock(Options{}) {}
  explicit CameraClock(Options options) : opt_(options) {}

  // A frame stamped t_cam_us by the camera reached the host at host_arrival_us (monotonic).
  void AddFrame(int64_t t_cam_us, int64_t host_arrival_us);
  const CameraClockFit& fit() const { return fit_; }
  // Host time (us) of a camera time; needs fit().valid.
  int64_t HostFromCamera(int64_t t_cam_us) const;

 private:
  struct Sample {
    int64_t cam_us;
    double delay_us;  // arrival - camera time
  };
  void Refit();
  Options opt_;
  std::deque<Sample> samples_;
  CameraClockFit fit_;
};

}  // namespace cib::capture

#endif
