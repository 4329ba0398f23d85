// Pairs captured frames with the camera trigger events of the firmware.
//
// A frame belongs to the shot whose expected frame time — the exposure start from the flash-sync
// input (or the shutter edge when there is no feedback) plus the measured shutter-to-frame lag — is
// nearest to the frame's own time, inside a window. The lag and its spread are learnt from the
// pairings (exponential averages); the window is four times the spread, never narrower than
// min_window_us, and wide (initial_window_us) until the first pairing. All times are host times
// (us): MCU times are mapped by the clock synchronisation before they come here.
//
// Nothing is paired by guess: a frame that matches no shot within the window, after a grace time in
// which its trigger event may still arrive, is an orphan — kept aside and reported; a shot that
// gets no frame within frame_timeout_us is reported timed out, so the stop can be re-shot; a frame
// that fits two shots equally well (both within the window, nearer to each other than half of it) is
// an orphan too.
//
// A camera whose frames may come later than the next shot (a DSLR writes its file, then reports it,
// and a large file downloading delays the next one's report: the lag can be longer than a stop) is
// paired by order instead (by_order): a frame goes with the oldest shot waiting that was taken
// before it, at most initial_window_us before; a shot older than that with no frame times out. A
// lost file then shifts the pairing by one until the measurement's stop check re-shoots the stops
// whose frames show another stop: with flash-sync feedback only exposures that happened wait for a
// file, and a camera that is unplugged gives up the shots it had (ExpireShots).
#ifndef CIB_CAPTURE_FRAME_PAIRER_H
#define CIB_CAPTURE_FRAME_PAIRER_H

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace cib::capture {

// One camera trigger, from a cib::trigger_event with its MCU times mapped to host time.
struct Shot {
  int block = 0, stop = 0, attempt = 0;
  int32_t position = 0;            // microsteps at the shutter edge
  bool exposure_confirmed = false; // flash sync seen
  int64_t t_trigger_us = 0;        // shutter edge (host us)
  int64_t t_exposure_us = 0;       // flash-sync start (host us), 0 if none
  int64_t t_received_us = 0;       // when the event reached the host (host us)
  int64_t t_trigger_mcu_us = 0;    // the same times on the MCU clock, as the firmware reported them (us)
  int64_t t_exposure_mcu_us = 0;
  int64_t ReferenceUs() const { return t_exposure_us ? t_exposure_us : t_trigger_us; }
};

// One frame delivered by a camera source.
struct Frame {
  uint64_t camera_seq = 0;  // the source's own frame counter
  int64_t t_us = 0;         // capture time (host us)
  std::string id;           // where the frame is (file name or buffer id)
};

struct Pair {
  Shot shot;
  Frame frame;
  int64_t lag_us = 0;  // frame time - shot reference time
};

struct PairerOptions {
  int64_t initial_lag_us = 0;            // expected frame - exposure lag before any pairing
  int64_t initial_window_us = 1000000;   // +- window until the first pairing
  int64_t min_window_us = 20000;         // +- window never narrower than this
  int64_t frame_timeout_us = 5000000;    // a shot with no frame after this (from t_received) is timed out
  int64_t orphan_grace_us = 1000000;     // a frame waits this long for its trigger event
  double gain = 0.2;                     // weight of a new pairing in the lag averages
  bool by_order = false;                 // a frame's shot is the oldest waiting before it (see above)
};

struct PairerUpdate {
  std::vector<Pair> paired;
  std::vector<Shot> timed_out;
  std::vector<Frame> orphans;
};

class FramePairer {
 public:
  explicit FramePairer(PairerOptions options = {});

  void AddShot(const Shot& shot);
  void AddFrame(const Frame& frame);
  // Pair what can be paired and report what is overdue at now_us (host us).
  PairerUpdate Poll(int64_t now_us);
  // Every shot waiting, given up at once (the camera that would have delivered them is gone).
  std::vector<Shot> ExpireShots();

  double lag_us() const { return lag_us_; }        // learnt shutter-to-frame lag
  double lag_spread_us() const { return spread_us_; }  // its standard deviation
  int64_t window_us() const;                       // current +- pairing window
  size_t pending_shots() const { return shots_.size(); }
  size_t pending_frames() const { return frames_.size(); }

 private:
  int OldestShotBefore(const Frame& f) const;  // index into shots_, -1 none within initial_window_us

  PairerOptions options_;
  std::deque<Shot> shots_;
  std::deque<Frame> frames_;
  bool learnt_ = false;
  bool frames_seen_ = false;
  int64_t last_frame_us_ = 0;  // the latest frame seen (by order: shots long before it cannot get one)
  double lag_us_, spread_us_ = 0.0;
};

}  // namespace cib::capture

#endif
