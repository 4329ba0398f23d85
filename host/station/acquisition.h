// The acquisition flow of a station session (thesis 5.3.2, Fig. 15, made automatic):
//
//   identify -> configure -> home -> block I -> operator turns the camera 180 deg -> block II
//
// A block is one run_block program of the firmware: at each stop it moves, settles and triggers the
// camera; each trigger_event is mapped to host time by the clock synchronisation, handed to the
// camera source (the synthetic camera exposes then) and to the frame pairer. With a host-triggered
// camera ([trigger] mode "usb" / "software") the program is one of stop-and-wait instead: at each
// STOP_REACHED the host triggers the camera and pairs a shot of its own, and answers the camera's
// exposure-done notice with exposure_done, which lets the bar move on while the file downloads. Each
// paired frame is
// stored in the session directory, then measured at once. A stop whose frame did not come, or came
// unusable (black, saturated, blurred, too few targets, wrong stop), is re-shot after the program
// with host-paced move-and-shoot commands, up to max_reshoots times, then flagged. When a block is
// complete its observations are adjusted (block I alone, then I and II together, warm-started) and
// the solution is written and reported.
//
// How it is built: one thread runs the flow; its phase (acquisition_phase.h) changes only through
// Enter(), and whatever it waits for, it waits in Pump(deadline), which always takes all of: the
// firmware's messages, the firmware's resets, the camera's frames (paired, stored, measured) and the
// operator's requests (session_control.h). The phase decides what each of them means now; the
// firmware is reached through AcquisitionLink (acquisition_link.h), which tests replace.
//
// A firmware reset (new boot id), wherever it is seen, is counted once, recorded once, and the
// session re-identifies, re-configures, re-homes and runs the rest of the block from the first stop
// without a good frame (after the operator's resume if paused). A fault (e-stop, lost steps, homing
// failure, heartbeat) ends the session with the fault's code and message; what was stored stays
// stored and `cib resume` continues from it.
#ifndef CIB_STATION_ACQUISITION_H
#define CIB_STATION_ACQUISITION_H

#include <nlohmann/json.hpp>

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "capture/camera_source.h"
#include "capture/frame_pairer.h"
#include "measure/session_measurer.h"
#include "station/acquisition_link.h"
#include "station/acquisition_phase.h"
#include "station/block_adjuster.h"
#include "station/configure_message.h"
#include "station/session_control.h"
#include "station/session_plan.h"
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

// Callbacks run on the acquisition's thread; each is optional.
struct AcquisitionCallbacks {
  // Every change of phase, and every new message within one (see AcquisitionStatus::message).
  std::function<void(const std::string& state, const std::string& message)> on_state;
  // Progress of the current block: stops with a good frame out of the total.
  std::function<void(int block, int done, int total)> on_progress;
  std::function<void(const FrameRecord&, const measure::FrameQuality&)> on_frame;
  std::function<void(const BlockSolution&)> on_solution;
  // Progress of the adjustment of blocks ("I", "I+II"): step of steps, what it does (block_adjuster.h).
  std::function<void(const std::string& blocks, int step, int steps, const std::string& what)> on_adjust_progress;
  // The operator turns the camera 180 deg on the bar before block `block`; false aborts the session.
  std::function<bool(int block)> wait_for_turn;
  // The session's observable state, whenever any part of it changed (phase, stop, counts, fault).
  std::function<void(const AcquisitionStatus&)> on_status;
};

struct AcquisitionSummary {
  int frames_stored = 0;     // frames written to the session (every attempt)
  int good_stops = 0;        // stops with a usable frame
  int reshoots = 0;          // host-paced re-shots
  int flagged = 0;           // stops given up after max_reshoots
  int orphans = 0;           // frames with no trigger, kept aside
  int resets = 0;            // firmware resets survived
  int missed_exposures = 0;  // trigger attempts without flash-sync feedback, host triggers the camera failed
  // Host-triggered cameras, per exposure: the settled stop (its STOP_REACHED, on the MCU clock mapped
  // to the host's) to the exposure_done sent (the move follows on the firmware's receipt), and the
  // camera's own part of it, the host's trigger to the camera's exposure-done notice taken, and the
  // settled stop to the host's trigger (the STOP_REACHED event's way to the host).
  std::vector<double> stop_wait_ms, exposure_ms, trigger_lag_ms;
  double pairing_lag_ms = 0;       // learnt shutter-to-frame lag
  double block_seconds[2] = {0, 0};  // wall time of each block's shooting
  double block_limit_seconds[2] = {0, 0};  // its physical limit: moves + settle + trigger pulse (MCU time)
  double block_mcu_seconds[2] = {0, 0};    // on the MCU clock: the program's start to the block's last trigger
  std::vector<BlockSolution> solutions;
};

class Acquisition {
 public:
  Acquisition(const StationConfig& config, AcquisitionLink& link, capture::CameraSource& camera, SessionStore& store,
              nlohmann::json session_description, AcquisitionCallbacks callbacks);

  // Runs the session; from `resume` (what SessionStore::Load found) if given: its good frames are
  // measured again and only the stops without one are shot. Throws AcquisitionError (SessionAborted).
  AcquisitionSummary Run(const SessionState* resume = nullptr);
  // Pause, resume, abort and emergency stop from other threads (see session_control.h); optional.
  void SetControl(SessionControl* control) { control_ = control; }
  // A snapshot of what an observer sees (any thread).
  AcquisitionStatus status() const;
  // What Run has done so far, also after it threw (the report of a stopped session): the summary
  // with good_stops counted from every block's stops at this moment.
  AcquisitionSummary SoFar() const;

 private:
  using Clock = std::chrono::steady_clock;
  enum class StopState { kPending, kGood, kFlagged };
  struct Stop {
    StopState state = StopState::kPending;
    int attempts = 0;    // frames or timeouts seen for this stop
    int stored = 0;      // frames stored for this stop (numbers their files: never one over another)
    int awaiting = 0;    // shots sent whose frame has not come or timed out
    bool want_reshoot = false;
  };

  // ---- phases
  void Enter(Phase next, const std::string& message);
  void Say(const std::string& message);  // a message within the phase
  void Publish();
  // ---- the pump: messages, resets, frames, operator control
  void Pump(Clock::time_point deadline);
  void PumpFor(std::chrono::milliseconds d) { Pump(Clock::now() + d); }
  void HandleMessage(const link::Incoming& m);
  void OnTrigger(const cib::trigger_event& te, int64_t host_recv_us);
  void OnBlockEvent(const cib::block_event& be);
  void OnFault(const cib::fault_event& fe);
  void ExposeAt(const cib::block_event& be);
  void OnExposed(const capture::CameraNotice& n);
  int8_t TriggerKind() const;  // run_block / shoot trigger: the line, or the host (stop-and-wait)
  void OnReset(const link::ResetInfo& r);
  void HandleFrames();
  void HandlePaired(const capture::Pair& p, capture::CapturedImage image);
  void StoreOrphan(const capture::Frame& f, const capture::CapturedImage& image);
  void HandleCameraNotices();
  void OnCameraLost(const std::string& why);
  void OnCameraBack(const std::string& message);
  void ApplyControl();
  // ---- commands (false: dropped by a firmware reset, which the pump then handles)
  template <typename T>
  bool Command(const T& message, const std::string& what);
  void SendProgramControl(int8_t action);
  // ---- preparation
  void Prepare();
  bool PrepareOnce();
  bool WaitHoming();
  // ---- a block
  void RunBlock(int block);
  void ContinueAfterReset();
  bool Hold();
  bool ReshootAnswered();
  bool Reshoot();
  bool RecheckStops();
  void FinishBlock(Clock::time_point t0);
  void StartProgram();
  void ShootAgain(int stop);
  void RetryOrFlag(int stop, const std::string& why);
  bool Waiting() const;
  int DoneStops(int block) const;
  // ---- operator
  void Pause();
  void Resume();
  [[noreturn]] void AbortSession();
  [[noreturn]] void EmergencyStopped();
  void RecordEmergencyStop();
  // ---- after a block, and the whole session
  void AdjustCompleted(int block);
  void WriteDescription();
  void MeasureStored(const SessionState& resume);
  int64_t HostTime(int64_t mcu_us, int64_t fallback) const;
  void SeeMcuTime(int64_t mcu_us);
  Stop& StopOf(int stop) { return stops_[static_cast<size_t>(block_)][static_cast<size_t>(stop)]; }

  StationConfig config_;
  AcquisitionLink& link_;
  capture::CameraSource& camera_;
  SessionStore& store_;
  nlohmann::json description_;
  AcquisitionCallbacks cb_;
  SessionPlan plan_;
  measure::SessionMeta meta_;
  std::unique_ptr<measure::SessionMeasurer> measurer_;
  capture::FramePairer pairer_;
  std::vector<std::vector<Stop>> stops_;
  std::map<uint64_t, capture::CapturedImage> captured_;  // frames waiting for their pairing, by camera_seq
  std::map<std::string, std::string> files_;  // image id -> stored file of its good frame
  SessionControl* control_ = nullptr;

  Phase phase_ = Phase::kIdle;
  int block_ = -1;                // the block being shot (-1 before the first)
  int current_stop_ = -1;         // the stop last reached or shot
  bool reset_pending_ = false;    // a firmware reset was seen and the flow has not prepared again yet
  bool ending_ = false;           // stopping (abort, e-stop): the pump no longer applies control
  bool paused_ = false;           // the operator's pause is in force (sent to the program if it runs)
  bool holding_ = false;          // ... and the station holds (the program's PAUSED event, or nothing in flight)
  bool program_held_ = false;     // the firmware's program said PAUSED
  bool program_running_ = false;  // a run_block was accepted and has not FINISHED or ABORTED
  bool program_started_ = false;  // ... at least once in the current block
  bool start_program_ = false;    // the block's loop starts the program (again) when not paused
  bool aborting_ = false;         // the program's ABORTED event is ours
  bool camera_lost_ = false;      // the camera is unplugged: no program runs until it is back
  bool estop_recorded_ = false;
  bool homing_done_ = false;
  int homing_status_ = 0;
  int reshoot_stop_ = -1;               // the stop shot again whose trigger event is awaited
  int waiting_stop_ = -1;               // stop-and-wait: the stop the program waits at for our exposure_done
  int64_t settled_host_us_ = 0, triggered_host_us_ = 0;  // ... when it settled, when we triggered
  Clock::time_point reshoot_deadline_;  // ... until then
  int last_progress_ = -1;              // stops done when on_progress last ran
  int64_t block_mcu_first_us_ = 0, block_mcu_last_us_ = 0;  // MCU times seen in the current block's events
  int64_t epoch_offset_us_ = 0;  // host monotonic -> Unix time
  Clock::time_point block_end_;  // when the current block's last frame was in
  AcquisitionSummary summary_;
  std::string message_;  // the phase's last message
  std::string fault_;    // the last fault's text

  mutable std::mutex status_mu_;
  AcquisitionStatus status_;  // what status() returns, refreshed by Publish()
};

}  // namespace cib::station

#endif
