// The acquisition flow of a station session (thesis 5.3.2, Fig. 15, made automatic):
//
//   identify -> configure -> home -> block I -> operator turns the camera 180 deg -> block II
//
// A block is one run_block program of the firmware: at each stop it moves, settles and triggers the
// camera; each trigger_event is mapped to host time by the clock synchronisation, handed to the
// camera source (the synthetic camera exposes then) and to the frame pairer; each paired frame is
// stored in the session directory, then measured at once. A stop whose frame did not come, or came
// unusable (black, saturated, blurred, too few targets, wrong stop), is re-shot after the program
// with host-paced move-and-shoot commands, up to max_reshoots times, then flagged. When a block is
// complete its observations are adjusted (block I alone, then I and II together, warm-started) and
// the solution is written and reported.
//
// A firmware reset (new boot id) mid-block: the session re-identifies, re-configures, re-homes and
// runs the rest of the block from the first stop without a good frame. A fault (e-stop, lost steps,
// homing failure, heartbeat) ends the session with the fault's code and message; what was stored
// stays stored and `cib resume` continues from it.
#ifndef CIB_STATION_ACQUISITION_H
#define CIB_STATION_ACQUISITION_H

#include <nlohmann/json.hpp>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "capture/camera_source.h"
#include "capture/frame_pairer.h"
#include "link/link.h"
#include "measure/session_measurer.h"
#include "station/block_adjuster.h"
#include "station/session_control.h"
#include "station/session_store.h"
#include "station/station_config.h"

namespace cib::station {

// The session could not go on: what() says why in one line (with the firmware's code if any).
class AcquisitionError : public std::runtime_error {
 public:
  AcquisitionError(const std::string& what, int code = 0) : std::runtime_error(what), code_(code) {}
  int code() const { return code_; }  // code from proto/codes.def, 0 if none

 private:
  int code_;
};

// The operator aborted the session (SessionControl::Abort): it stopped in a controlled way and
// `cib resume` continues it.
class SessionAborted : public AcquisitionError {
 public:
  using AcquisitionError::AcquisitionError;
};

// Where the link's I/O thread leaves firmware messages and resets for the acquisition thread.
class Inbox {
 public:
  // Link callbacks that fill this inbox (give them to the Link's constructor).
  link::Link::Callbacks Callbacks();
  void Push(link::Incoming message);
  void PushReset(const link::ResetInfo& reset);
  // Next message within timeout_ms, or nullopt.
  std::optional<link::Incoming> Pop(int timeout_ms);
  // Resets seen since the last call.
  std::vector<link::ResetInfo> TakeResets();
  // Every message is also handed to this observer (on the I/O thread), e.g. the LCM bridge.
  void SetObserver(std::function<void(const link::Incoming&)> observer);

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<link::Incoming> messages_;
  std::vector<link::ResetInfo> resets_;
  std::function<void(const link::Incoming&)> observer_;
};

struct AcquisitionCallbacks {
  std::function<void(const std::string& state, const std::string& message)> on_state;
  // Progress of the current block: stops with a good frame out of the total.
  std::function<void(int block, int done, int total)> on_progress;
  std::function<void(const FrameRecord&, const measure::FrameQuality&)> on_frame;
  std::function<void(const BlockSolution&)> on_solution;
  // Progress of the adjustment of blocks ("I", "I+II"): step of steps, what it does (block_adjuster.h).
  std::function<void(const std::string& blocks, int step, int steps, const std::string& what)> on_adjust_progress;
  // The operator turns the camera 180 deg on the bar before block `block`; false aborts the session.
  std::function<bool(int block)> wait_for_turn;
};

struct AcquisitionSummary {
  int frames_stored = 0;     // frames written to the session (every attempt)
  int good_stops = 0;        // stops with a usable frame
  int reshoots = 0;          // host-paced re-shots
  int flagged = 0;           // stops given up after max_reshoots
  int orphans = 0;           // frames with no trigger, kept aside
  int resets = 0;            // firmware resets survived
  int missed_exposures = 0;  // trigger attempts without flash-sync feedback
  double pairing_lag_ms = 0;       // learnt shutter-to-frame lag
  double block_seconds[2] = {0, 0};  // wall time of each block's shooting
  double block_limit_seconds[2] = {0, 0};  // its physical limit: moves + settle + trigger pulse (MCU time)
  double block_mcu_seconds[2] = {0, 0};    // on the MCU clock: the program's start to the block's last trigger
  std::vector<BlockSolution> solutions;
};

// The shortest time a block can take on the MCU clock: its moves, settle times and shutter pulses.
double PhysicalLimitSeconds(const StationConfig& config, const std::vector<int32_t>& stops);

class Acquisition {
 public:
  Acquisition(const StationConfig& config, link::Link& link, Inbox& inbox, capture::CameraSource& camera,
              SessionStore& store, nlohmann::json session_description, AcquisitionCallbacks callbacks);

  // Runs the session; from `resume` (what SessionStore::Load found) if given: its good frames are
  // measured again and only the stops without one are shot. Throws AcquisitionError.
  AcquisitionSummary Run(const SessionState* resume = nullptr);
  // Pause, resume, abort and emergency stop from other threads (see session_control.h); optional.
  void SetControl(SessionControl* control) { control_ = control; }

 private:
  enum class StopState { kPending, kGood, kFlagged };
  struct Stop {
    StopState state = StopState::kPending;
    int attempts = 0;    // frames or timeouts seen for this stop
    int stored = 0;      // frames stored for this stop (numbers their files: never one over another)
    int awaiting = 0;    // shots sent whose frame has not come or timed out
    bool want_reshoot = false;
  };

  // Thrown inside the flow when the firmware reset under a command or during homing.
  struct FirmwareReset {};
  void Prepare(bool after_reset);
  void PrepareOnce(bool after_reset);
  void RunBlock(int block);
  template <typename T>
  link::CommandResult Command(const T& message, const std::string& what);
  void WaitHoming();
  void HandleMessage(const link::Incoming& m, int block);
  void HandleResets(int block, bool* program_running);
  void HandleFrames(int block);
  void HandlePaired(const capture::Pair& p, const cv::Mat& image, int block);
  void StartProgram(int block);
  void ShootAgain(int block, int stop);
  void RetryOrFlag(int block, int stop, const std::string& why);
  void AdjustCompleted(int block);
  void WriteDescription();
  int DoneStops(int block) const;
  int64_t HostTime(int64_t mcu_us, int64_t fallback) const;
  void State(const std::string& state, const std::string& message);
  void SeeMcuTime(int64_t mcu_us);
  void ApplyControl(int block);
  void HoldWhilePaused(int block);
  [[noreturn]] void AbortSession(int block);
  [[noreturn]] void EmergencyStopped(int block);
  void RecordEmergencyStop(int block);
  void SendProgramControl(int8_t action);

  StationConfig config_;
  link::Link& link_;
  Inbox& inbox_;
  capture::CameraSource& camera_;
  SessionStore& store_;
  nlohmann::json description_;
  AcquisitionCallbacks cb_;
  SessionPlan plan_;
  measure::SessionMeta meta_;
  std::unique_ptr<measure::SessionMeasurer> measurer_;
  capture::FramePairer pairer_;
  std::vector<std::vector<Stop>> stops_;
  std::map<uint64_t, cv::Mat> images_;  // frames waiting for their pairing, by camera_seq
  std::map<std::string, std::string> files_;  // image id -> stored file of its good frame
  SessionControl* control_ = nullptr;
  bool paused_ = false;     // the operator's pause is in force (sent to the program if it runs)
  bool holding_ = false;    // ... and the station holds (the program's PAUSED event, or nothing in flight)
  bool program_held_ = false;  // the firmware's program said PAUSED
  bool restart_program_ = false;  // a reset while paused: the program starts again on resume
  bool aborting_ = false;   // the program's ABORTED event is ours
  bool estop_recorded_ = false;
  bool program_running_ = false;
  int64_t block_mcu_first_us_ = 0, block_mcu_last_us_ = 0;  // MCU times seen in the current block's events
  bool homing_done_ = false;
  int homing_status_ = 0;
  int64_t epoch_offset_us_ = 0;  // host monotonic -> Unix time
  std::chrono::steady_clock::time_point block_end_;  // when the current block's last frame was in
  AcquisitionSummary summary_;
};

}  // namespace cib::station

#endif
