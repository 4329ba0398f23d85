#include "acquisition.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/camera_files.h"
extern "C" {
#include "cib/codes.h"
}
#include "cib/controlled_stop.hpp"
#include "cib/exposure_done.hpp"
#include "cib/program_control.hpp"
#include "link/code_text.h"

namespace cib::station {
using nlohmann::json;
using std::chrono::milliseconds;

namespace {

int64_t MonotonicUs() { return link::HostNowUs(); }

int64_t UnixUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

const char* BlockName(int b) { return b == 0 ? "I" : b == 1 ? "II" : "III"; }
std::string BlockLabel(int b) { return std::string("block ") + BlockName(b); }

std::string UnusableWhy(const measure::FrameQuality& q) {
  std::string why = "frame unusable:";
  for (const auto& f : q.flags) why += " " + f;
  return why;
}

bool InBlockPhase(Phase p) {
  return p == Phase::kBlock || p == Phase::kReshoot || p == Phase::kPausing || p == Phase::kPaused || p == Phase::kCamera;
}

}  // namespace

Acquisition::Acquisition(const StationConfig& config, AcquisitionLink& link, capture::CameraSource& camera,
                         SessionStore& store, json session_description, AcquisitionCallbacks callbacks)
    : config_(config),
      link_(link),
      camera_(camera),
      store_(store),
      description_(std::move(session_description)),
      cb_(std::move(callbacks)),
      plan_(PlanFromConfig(config)) {
  capture::PairerOptions po;
  po.frame_timeout_us = static_cast<int64_t>(config.frame_timeout_ms * 1000.0);
  const capture::FrameTiming timing = camera.frame_timing();
  if (timing.max_lag_us > 0) {
    po.by_order = true;
    po.initial_window_us = std::min(timing.max_lag_us, po.frame_timeout_us);
  }
  po.min_window_us = std::max(po.min_window_us, timing.jitter_us);
  pairer_ = capture::FramePairer(po);
  meta_ = measure::SessionMetaFromJson(description_);
  measurer_ = std::make_unique<measure::SessionMeasurer>(meta_);
  stops_.resize(plan_.stops.size());
  for (size_t b = 0; b < plan_.stops.size(); ++b) stops_[b].resize(plan_.stops[b].size());
  epoch_offset_us_ = UnixUs() - MonotonicUs();
}

// ---- Phases and what an observer sees -------------------------------------------------------------

void Acquisition::Enter(Phase next, const std::string& message) {
  if (!TransitionAllowed(phase_, next))
    throw std::logic_error(std::string("acquisition: no transition from ") + PhaseName(phase_) + " to " + PhaseName(next));
  phase_ = next;
  store_.SetState(PhaseName(next));
  Say(message);
}

void Acquisition::Say(const std::string& message) {
  message_ = message;
  if (cb_.on_state) cb_.on_state(PhaseName(phase_), message);
  Publish();
}

void Acquisition::Publish() {
  AcquisitionStatus s;
  s.phase = phase_;
  s.message = message_;
  s.block = block_;
  s.stop = current_stop_;
  if (block_ >= 0) {
    s.stops_done = DoneStops(block_);
    s.stops_total = static_cast<int>(stops_[static_cast<size_t>(block_)].size());
  }
  for (const auto& b : stops_)
    for (const Stop& st : b) s.good_stops += st.state == StopState::kGood;
  s.frames_stored = summary_.frames_stored;
  s.reshoots = summary_.reshoots;
  s.flagged = summary_.flagged;
  s.orphans = summary_.orphans;
  s.resets = summary_.resets;
  s.missed_exposures = summary_.missed_exposures;
  s.fault = fault_;
  {
    std::lock_guard<std::mutex> lock(status_mu_);
    status_ = s;
  }
  if (cb_.on_status) cb_.on_status(s);
}

AcquisitionStatus Acquisition::status() const {
  std::lock_guard<std::mutex> lock(status_mu_);
  return status_;
}

AcquisitionSummary Acquisition::SoFar() const {
  AcquisitionSummary s = summary_;
  s.good_stops = 0;
  for (const auto& block : stops_)
    for (const Stop& stop : block) s.good_stops += stop.state == StopState::kGood;
  return s;
}

// ---- The pump --------------------------------------------------------------------------------------

void Acquisition::Pump(Clock::time_point deadline) {
  // 1. The firmware's messages: wait for the first until the deadline, then take those queued. The
  //    camera's frames are looked at after each: a frame is paired while its shot is the only one
  //    waiting (the pairer refuses a frame that fits two shots before it has learnt the lag).
  const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now()).count();
  int wait_ms = static_cast<int>(std::max<int64_t>(0, left));
  while (auto m = link_.Pop(wait_ms)) {
    HandleMessage(*m);
    HandleFrames();
    wait_ms = 0;
  }
  // 2. The firmware's resets.
  for (const link::ResetInfo& r : link_.TakeResets()) OnReset(r);
  // 3. The camera: its frames, then what it says (unplugged, back, a fault).
  HandleFrames();
  HandleCameraNotices();
  // 4. The operator.
  ApplyControl();
}

void Acquisition::HandleMessage(const link::Incoming& m) {
  cib::trigger_event te;
  cib::block_event be;
  cib::fault_event fe;
  cib::homing_result hr;
  if (m.Decode(&te)) {
    OnTrigger(te, m.host_recv_us);
  } else if (m.Decode(&be)) {
    OnBlockEvent(be);
  } else if (m.Decode(&fe)) {
    OnFault(fe);
  } else if (m.Decode(&hr)) {
    homing_done_ = true;
    homing_status_ = hr.status;
  }
}

void Acquisition::OnTrigger(const cib::trigger_event& te, int64_t host_recv_us) {
  capture::Shot shot;
  shot.block = te.block;
  shot.stop = te.stop;
  shot.attempt = te.attempt;
  shot.position = te.position;
  shot.exposure_confirmed = te.result == CIB_OK && te.t_exposure_start_us != 0;
  shot.t_received_us = host_recv_us;
  shot.t_trigger_us = HostTime(te.t_trigger_us, host_recv_us);
  shot.t_exposure_us = HostTime(te.t_exposure_start_us, 0);
  shot.t_trigger_mcu_us = te.t_trigger_us;
  shot.t_exposure_mcu_us = te.t_exposure_start_us;
  const bool feedback = config_.exposure_timeout_ms > 0;
  if (te.result != CIB_OK) {
    ++summary_.missed_exposures;
    store_.RecordEvent("missed_exposure",
                       {{"block", te.block}, {"stop", te.stop}, {"attempt", te.attempt}, {"code", CodeName(te.result)}});
  }
  // A host-triggered camera's shots are the host's (ExposeAt): a trigger event is none of them.
  if (block_ < 0 || te.block != block_ || te.stop < 0 || te.stop >= static_cast<int>(stops_[static_cast<size_t>(block_)].size()) ||
      camera_.trigger_mode() == capture::TriggerMode::kHost) {
    store_.RecordEvent("stray_trigger", {{"block", te.block}, {"stop", te.stop}});
    return;
  }
  Stop& s = StopOf(te.stop);
  current_stop_ = te.stop;
  SeeMcuTime(te.t_trigger_us);
  if (te.result == CIB_FAULT_EXPOSURE_FAILED) {
    RetryOrFlag(te.stop, "no exposure feedback after the firmware's retries");
    return;
  }
  // Without feedback every trigger is an exposure; with it, only a confirmed one will bring a frame.
  if (!feedback || shot.exposure_confirmed) {
    ++s.awaiting;
    camera_.OnShutter(shot);
    pairer_.AddShot(shot);
  }
  Publish();
}

void Acquisition::OnBlockEvent(const cib::block_event& be) {
  if (be.block != block_) return;
  switch (be.kind) {
    case cib::block_event::STARTED: SeeMcuTime(be.mcu_time_us); break;
    case cib::block_event::STOP_REACHED:
      current_stop_ = be.stop;
      if (camera_.trigger_mode() == capture::TriggerMode::kHost) ExposeAt(be);
      break;
    case cib::block_event::PAUSED: program_held_ = true; break;
    case cib::block_event::RESUMED: program_held_ = false; break;
    case cib::block_event::FINISHED:
    case cib::block_event::ABORTED:
      program_running_ = false;
      if (be.kind == cib::block_event::ABORTED && !aborting_)
        throw AcquisitionError(BlockLabel(block_) + " aborted by the firmware: " + CodeText(be.status), be.status);
      break;
    default: break;
  }
}

// Stop-and-wait (a host-triggered camera): the program waits at this settled stop until the camera
// has exposed (OnExposed); its frame is paired with this shot by order, like a cable's.
void Acquisition::ExposeAt(const cib::block_event& be) {
  const int n = static_cast<int>(stops_[static_cast<size_t>(block_)].size());
  if (be.stop < 0 || be.stop >= n) {
    store_.RecordEvent("stray_stop", {{"block", be.block}, {"stop", be.stop}});
    return;
  }
  const int64_t now = MonotonicUs();
  capture::Shot shot;
  shot.block = block_;
  shot.stop = be.stop;
  shot.position = plan_.stops[static_cast<size_t>(block_)][static_cast<size_t>(be.stop)];
  shot.t_received_us = shot.t_trigger_us = now;
  shot.t_trigger_mcu_us = be.mcu_time_us;  // settled: the exposure follows at once
  SeeMcuTime(be.mcu_time_us);
  ++StopOf(be.stop).awaiting;
  pairer_.AddShot(shot);
  waiting_stop_ = be.stop;
  settled_host_us_ = std::min(now, HostTime(be.mcu_time_us, now));  // not after its event came
  triggered_host_us_ = now;
  camera_.Trigger({block_, be.stop, shot.position});
  Publish();
}

// The camera's exposure is over: the program may move on while the file is still on its way.
void Acquisition::OnExposed(const capture::CameraNotice& n) {
  if (n.block != block_ || n.stop != waiting_stop_) {
    store_.RecordEvent("stray_exposure", {{"block", n.block}, {"stop", n.stop}});
    return;
  }
  waiting_stop_ = -1;
  if (!n.ok) {
    // No frame will come: its shot times out in the pairer and the stop is shot again.
    ++summary_.missed_exposures;
    store_.RecordEvent("missed_exposure", {{"block", n.block}, {"stop", n.stop}, {"message", n.message}});
  }
  cib::exposure_done done{};
  done.host_time_us = MonotonicUs();
  done.block = static_cast<int16_t>(n.block);
  done.stop = static_cast<int16_t>(n.stop);
  done.exposed = n.ok ? 1 : 0;
  summary_.stop_wait_ms.push_back((done.host_time_us - settled_host_us_) / 1000.0);
  summary_.exposure_ms.push_back((done.host_time_us - triggered_host_us_) / 1000.0);
  summary_.trigger_lag_ms.push_back((triggered_host_us_ - settled_host_us_) / 1000.0);
  try {
    Command(done, "exposure_done");
  } catch (const AcquisitionError& e) {
    // The program stopped waiting meanwhile (aborted: the camera went, the operator): nothing to answer.
    if (e.code() != CIB_ERR_NOT_RUNNING && e.code() != CIB_ERR_BAD_ARGUMENT) throw;
  }
}

void Acquisition::OnFault(const cib::fault_event& fe) {
  if (fe.code == CIB_FAULT_EXPOSURE_MISSED || fe.code == CIB_FAULT_EXPOSURE_FAILED) return;  // handled per trigger
  if (fe.code == CIB_FAULT_ESTOP_COMMAND) RecordEmergencyStop();
  store_.RecordEvent("fault", {{"code", CodeName(fe.code)}, {"detail", fe.detail}, {"position", fe.position}});
  if (fe.code == CIB_FAULT_EVENTS_LOST)
    fault_ = "link: " + std::to_string(fe.detail) + " firmware events were lost (" + CodeText(fe.code) + ")";
  else
    fault_ = "firmware fault " + CodeText(fe.code) + " (detail " + std::to_string(fe.detail) + ")";
  throw AcquisitionError(fault_, fe.code);
}

void Acquisition::OnReset(const link::ResetInfo& r) {
  ++summary_.resets;
  store_.RecordEvent("firmware_reset", {{"old_boot_id", r.old_boot_id},
                                        {"new_boot_id", r.new_boot_id},
                                        {"dropped", r.dropped},
                                        {"during", PhaseName(phase_)}});
  // Shots in flight at the reset will bring no frame: forget their wait, the stops stay pending.
  if (block_ >= 0)
    for (Stop& s : stops_[static_cast<size_t>(block_)]) s.awaiting = 0;
  program_running_ = program_held_ = false;
  waiting_stop_ = -1;
  reset_pending_ = true;
  Publish();
}

void Acquisition::HandleFrames() {
  if (block_ < 0) return;  // no block yet: the camera's frames wait in it
  while (auto img = camera_.Next(0)) {
    pairer_.AddFrame(img->frame);
    captured_[img->frame.camera_seq] = std::move(*img);
  }
  const capture::PairerUpdate u = pairer_.Poll(MonotonicUs());
  for (const capture::Pair& p : u.paired) {
    capture::CapturedImage image = std::move(captured_[p.frame.camera_seq]);
    captured_.erase(p.frame.camera_seq);
    if (p.shot.block != block_) continue;
    HandlePaired(p, std::move(image));
  }
  for (const capture::Shot& s : u.timed_out) {
    if (s.block != block_) continue;
    Stop& st = StopOf(s.stop);
    st.awaiting = std::max(0, st.awaiting - 1);
    RetryOrFlag(s.stop, "no frame within " + std::to_string(static_cast<int>(config_.frame_timeout_ms)) + " ms");
  }
  for (const capture::Frame& f : u.orphans) {
    StoreOrphan(f, captured_[f.camera_seq]);
    captured_.erase(f.camera_seq);
  }
}

namespace {

std::string Extension(const std::string& name) {
  const size_t dot = name.rfind('.');
  std::string ext = dot == std::string::npos ? "bin" : name.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// A frame's files: the one measured first (the camera's own file the image was decoded from, kept
// as it is, else a PNG of the image), then the camera's other files, byte for byte.
std::vector<FrameFile> FrameFiles(const capture::CapturedImage& c, const cv::Mat& grey) {
  std::vector<FrameFile> files;
  const int measured = c.decoded_from;
  if (measured >= 0 && measured < static_cast<int>(c.originals.size())) {
    const capture::OriginalFile& o = c.originals[static_cast<size_t>(measured)];
    files.push_back({Extension(o.name), o.bytes, true});
  } else if (!grey.empty()) {
    files.push_back({"png", {}, false});
    cv::imencode(".png", grey, files.back().bytes);
  }
  for (size_t i = 0; i < c.originals.size(); ++i)
    if (static_cast<int>(i) != measured) files.push_back({Extension(c.originals[i].name), c.originals[i].bytes, true});
  return files;
}

}  // namespace

void Acquisition::HandlePaired(const capture::Pair& p, capture::CapturedImage image) {
  const int stop = p.shot.stop;
  Stop& s = StopOf(stop);
  s.awaiting = std::max(0, s.awaiting - 1);
  FrameRecord r;
  r.block = block_;
  r.stop = stop;
  r.attempt = s.stored++;
  r.position = p.shot.position;
  r.alpha_deg = config_.applied_drive.AlphaDeg(config_.drive, p.shot.position);
  r.alpha_sigma_deg = config_.applied_drive.alpha_prior_deg;
  r.t_trigger_mcu_us = p.shot.t_trigger_mcu_us;
  r.t_exposure_mcu_us = p.shot.t_exposure_mcu_us;
  r.t_exposure_host_us = (p.shot.t_exposure_us ? p.shot.t_exposure_us : p.shot.t_trigger_us) + epoch_offset_us_;
  r.image_id = StationImageId(block_, stop);
  r.metadata = image.metadata;
  cv::Mat grey;
  if (image.image.channels() == 3) cv::cvtColor(image.image, grey, cv::COLOR_BGR2GRAY);
  else grey = image.image;
  if (!grey.empty() && grey.depth() != CV_8U) grey.convertTo(grey, CV_8U);
  r = store_.StoreFrame(r, FrameFiles(image, grey));
  ++summary_.frames_stored;
  if (s.state != StopState::kPending) {
    // A second frame for a stop that has its good one (e.g. shot again across a firmware reset): it
    // is kept, not measured, and the good one stays.
    store_.RecordEvent("extra_frame", {{"block", block_}, {"stop", stop}, {"file", r.file}});
    Publish();
    return;
  }
  if (grey.empty())
    throw AcquisitionError("camera " + camera_.Describe() + ": its files (" + r.file +
                           ") cannot be decoded here: set the camera to JPEG or RAW+JPEG");
  const measure::FrameQuality q = measurer_->AddFrame(r.image_id, grey);
  if (cb_.on_frame) cb_.on_frame(r, q);
  if (q.usable()) {
    s.state = StopState::kGood;
    s.want_reshoot = false;
    files_[r.image_id] = r.file;
  } else {
    RetryOrFlag(stop, UnusableWhy(q));
  }
  Publish();
}

void Acquisition::StoreOrphan(const capture::Frame& f, const capture::CapturedImage& image) {
  // Kept as the camera gave it (its own files), or as a PNG of the image.
  std::vector<FrameFile> files;
  for (const capture::OriginalFile& o : image.originals) files.push_back({Extension(o.name), o.bytes, true});
  if (files.empty()) {
    files.push_back({"png", {}, false});
    if (!image.image.empty()) cv::imencode(".png", image.image, files.back().bytes);
  }
  std::vector<std::string> names;
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string name = "frames/orphan-" + std::to_string(f.camera_seq) + (i ? "-" + std::to_string(i + 1) : "") +
                             "." + files[i].ext;
    WriteFileAtomic(store_.dir() + "/" + name, std::string(files[i].bytes.begin(), files[i].bytes.end()));
    names.push_back(name);
  }
  store_.RecordEvent("orphan_frame", {{"file", names.front()}, {"files", names}, {"camera_seq", f.camera_seq}, {"t_us", f.t_us}});
  ++summary_.orphans;
  Publish();
}

void Acquisition::HandleCameraNotices() {
  while (auto n = camera_.NextNotice()) {
    switch (n->kind) {
      case capture::CameraNotice::Kind::kFault:
        store_.RecordEvent("camera_fault", {{"message", n->message}, {"block", block_}});
        fault_ = "camera: " + n->message;
        throw AcquisitionError(fault_);
      case capture::CameraNotice::Kind::kUnplugged:
        store_.RecordEvent("camera_unplugged", {{"message", n->message}, {"block", block_}});
        HandleFrames();  // a source delivers what it had in full before it says it is gone
        if (!camera_lost_) OnCameraLost(n->message);
        break;
      case capture::CameraNotice::Kind::kBack:
        store_.RecordEvent("camera_back", {{"message", n->message}, {"block", block_}});
        OnCameraBack(n->message);
        break;
      case capture::CameraNotice::Kind::kExposed:
        OnExposed(*n);
        break;
    }
  }
}

void Acquisition::OnCameraLost(const std::string& why) {
  camera_lost_ = true;
  start_program_ = true;  // once it is back, from the first stop without a good frame
  // The exposures in flight went with the camera: their stops are shot again.
  for (const capture::Shot& s : pairer_.ExpireShots()) {
    if (s.block != block_) continue;
    StopOf(s.stop).awaiting = std::max(0, StopOf(s.stop).awaiting - 1);
    RetryOrFlag(s.stop, "its frame went with the camera");
  }
  waiting_stop_ = -1;
  if (!InBlockPhase(phase_)) return;  // between blocks: the next one holds before it starts
  reshoot_stop_ = -1;
  if (program_running_) {
    aborting_ = true;
    SendProgramControl(cib::program_control::ABORT);
  }
  Enter(Phase::kCamera, BlockLabel(block_) + " holds until the camera is back: " + why);
}

void Acquisition::OnCameraBack(const std::string& message) {
  camera_lost_ = false;
  if (phase_ == Phase::kCamera) {
    Enter(Phase::kBlock, BlockLabel(block_) + ": " + message + ": going on at the first stop without a good frame");
  } else {
    Say(message);
    if (paused_) holding_ = false;  // the pause holds again once nothing is in flight
  }
}

void Acquisition::ApplyControl() {
  if (!control_ || ending_) return;
  const SessionControl::Stop stop = control_->stop_requested();
  if (stop == SessionControl::Stop::kEmergency) EmergencyStopped();
  if (stop == SessionControl::Stop::kAbort) AbortSession();
  // A pause means something while a block is under way; before it (preparing, turning, adjusting)
  // it stays asked and holds the block before its first stop.
  if (!InBlockPhase(phase_)) return;
  const bool want = control_->pause_requested();
  if (want && !paused_) Pause();
  else if (!want && paused_) Resume();
}

// ---- Commands ------------------------------------------------------------------------------------

template <typename T>
bool Acquisition::Command(const T& message, const std::string& what) {
  auto future = link_.Send(message);
  if (future.wait_for(std::chrono::seconds(30)) != std::future_status::ready)
    throw AcquisitionError(what + ": no answer from the firmware in 30 s", CIB_LINK_TIMEOUT);
  const link::CommandResult r = future.get();
  if (r.dropped_by_reset) {
    // The link completes the commands a reset dropped just before it reports the reset: take it
    // now, so that whoever handles the reset sees it.
    const auto until = Clock::now() + std::chrono::seconds(2);
    while (!reset_pending_ && Clock::now() < until) {
      for (const link::ResetInfo& reset : link_.TakeResets()) OnReset(reset);
      if (!reset_pending_) std::this_thread::sleep_for(milliseconds(1));
    }
    reset_pending_ = true;
    return false;
  }
  if (!r.ok()) throw AcquisitionError(what + " refused: " + r.message, r.status);
  return true;
}

void Acquisition::SendProgramControl(int8_t action) {
  cib::program_control pc{};
  pc.host_time_us = MonotonicUs();
  pc.action = action;
  try {
    Command(pc, action == cib::program_control::PAUSE    ? "pause"
                : action == cib::program_control::RESUME ? "resume"
                                                         : "abort");
  } catch (const AcquisitionError& e) {
    // The program ended between our look and the command: nothing to pause, resume or abort.
    if (e.code() != CIB_ERR_NOT_RUNNING) throw;
  }
}

// ---- Preparation: identify, configure, home --------------------------------------------------------

void Acquisition::Prepare() {
  // A reset while preparing (the watchdog, a power glitch) starts the preparation again, a few times.
  for (int attempt = 0;; ++attempt) {
    if (PrepareOnce()) return;
    if (attempt >= 3) throw AcquisitionError("the firmware keeps resetting while it is being prepared");
  }
}

bool Acquisition::PrepareOnce() {
  const bool again = phase_ != Phase::kIdle;  // only a reset prepares the firmware a second time
  reset_pending_ = false;
  Enter(Phase::kIdentify, again ? "firmware reset: identifying it again" : "identifying the firmware");
  const link::IdentifyResult id = link_.WaitIdentified(std::chrono::seconds(20));
  if (id.status != CIB_OK)
    throw AcquisitionError(id.status < 0 ? "no firmware answered on " + link_.port_description() + " within 20 s"
                                         : id.message,
                           id.status < 0 ? CIB_LINK_TIMEOUT : id.status);
  Enter(Phase::kConfigure, "configuring the drive and the trigger");
  cib::clear_fault clear{};
  clear.mask = -1;
  if (!Command(clear, "clear_fault") || !Command(ConfigureMessage(config_), "configure")) return false;
  Enter(Phase::kHome, "homing");
  cib::home home{};
  home.host_time_us = MonotonicUs();
  if (!Command(home, "home")) return false;
  return WaitHoming();
}

bool Acquisition::WaitHoming() {
  const auto deadline = Clock::now() + std::chrono::minutes(5);
  homing_done_ = false;
  while (!homing_done_) {
    if (Clock::now() > deadline) throw AcquisitionError("homing did not end within 5 minutes");
    PumpFor(milliseconds(50));
    if (reset_pending_) return false;
  }
  if (homing_status_ != CIB_OK) throw AcquisitionError("homing failed: " + CodeText(homing_status_), homing_status_);
  return true;
}

// ---- A block -------------------------------------------------------------------------------------

void Acquisition::RunBlock(int block) {
  const auto t0 = Clock::now();
  block_ = block;
  current_stop_ = -1;
  block_mcu_first_us_ = block_mcu_last_us_ = 0;
  last_progress_ = -1;
  reshoot_stop_ = -1;
  program_started_ = false;
  start_program_ = true;
  const int total = static_cast<int>(stops_[static_cast<size_t>(block)].size());
  Enter(Phase::kBlock, BlockLabel(block) + ": " + std::to_string(total) + " stops");
  if (camera_lost_) Enter(Phase::kCamera, BlockLabel(block) + " waits for the camera to come back");
  ApplyControl();  // a pause asked before the block: its program does not start until resumed
  while (true) {
    if (reset_pending_) ContinueAfterReset();
    if (start_program_ && !paused_ && !camera_lost_) {
      start_program_ = false;
      StartProgram();
    }
    PumpFor(milliseconds(10));
    const int done = DoneStops(block);
    if (done != last_progress_) {
      if (cb_.on_progress) cb_.on_progress(block, done, total);
      last_progress_ = done;
    }
    if (Hold() || camera_lost_ || reset_pending_ || start_program_ || program_running_ || Waiting()) continue;
    if (reshoot_stop_ >= 0 && !ReshootAnswered()) continue;
    if (Reshoot()) continue;
    // The stop check of the measurement runs when the block's last frame is in: a frame that shows
    // another stop than it should is unusable, and its stop is shot again.
    if (!RecheckStops()) break;
  }
  FinishBlock(t0);
}

void Acquisition::ContinueAfterReset() {
  reshoot_stop_ = -1;
  if (paused_) {
    // The operator's pause outlives the reset: the station holds again once it is prepared.
    holding_ = false;
    if (control_) control_->SetHolding(false);
  }
  Prepare();
  Enter(camera_lost_ ? Phase::kCamera : Phase::kBlock, BlockLabel(block_) + ": resuming after a firmware reset");
  start_program_ = true;  // from the first stop without a good frame (after the resume if paused)
}

// Paused: the station holds once the program holds (or is over) and the last frame is in.
bool Acquisition::Hold() {
  if (!paused_) return false;
  if (!holding_ && (!program_running_ || program_held_) && !Waiting() && reshoot_stop_ < 0) {
    holding_ = true;
    if (control_) control_->SetHolding(true);
    const int total = static_cast<int>(stops_[static_cast<size_t>(block_)].size());
    Enter(Phase::kPaused, program_started_ ? BlockLabel(block_) + " holds (" + std::to_string(DoneStops(block_)) + " of " +
                                                 std::to_string(total) + " stops done)"
                                           : BlockLabel(block_) + " holds before its first stop");
  }
  return true;
}

bool Acquisition::ReshootAnswered() {
  const Stop& s = StopOf(reshoot_stop_);
  if (s.awaiting == 0 && s.state == StopState::kPending && !s.want_reshoot && Clock::now() < reshoot_deadline_)
    return false;  // its trigger event has not come yet
  reshoot_stop_ = -1;
  return true;
}

// The program is over and nothing is in flight: shoot again, one stop at a time.
bool Acquisition::Reshoot() {
  const int total = static_cast<int>(stops_[static_cast<size_t>(block_)].size());
  for (int k = 0; k < total; ++k) {
    Stop& s = StopOf(k);
    if (s.state != StopState::kPending) continue;
    if (!s.want_reshoot) RetryOrFlag(k, "no trigger event reached the host");  // never shot at all
    if (s.state != StopState::kPending) continue;
    if (phase_ != Phase::kReshoot) Enter(Phase::kReshoot, BlockLabel(block_) + ": shooting again the stops without a good frame");
    ShootAgain(k);
    s.want_reshoot = false;
    // The shot's trigger event will raise awaiting; the loop waits for it (or gives up) before the next.
    reshoot_stop_ = k;
    reshoot_deadline_ = Clock::now() + milliseconds(static_cast<int>(config_.frame_timeout_ms) + 30000);
    return true;
  }
  return false;
}

bool Acquisition::RecheckStops() {
  bool again = false;
  for (const measure::FrameQuality& q : measurer_->Qualities()) {
    int b, im;
    if (q.usable() || !meta_.Find(q.image, &b, &im) || b != block_) continue;
    Stop& s = StopOf(im);
    if (s.state != StopState::kGood) continue;
    s.state = StopState::kPending;
    files_.erase(q.image);
    RetryOrFlag(im, UnusableWhy(q));
    again = true;
  }
  return again;
}

void Acquisition::FinishBlock(Clock::time_point t0) {
  const size_t i = static_cast<size_t>(std::min(block_, 1));
  block_end_ = Clock::now();
  summary_.block_seconds[i] = std::chrono::duration<double>(block_end_ - t0).count();
  summary_.block_limit_seconds[i] = PhysicalLimitSeconds(config_, plan_.stops[static_cast<size_t>(block_)]);
  // A reset restarts the MCU clock: the span is then that of the last boot's part (the report says so).
  summary_.block_mcu_seconds[i] = (block_mcu_last_us_ - block_mcu_first_us_) / 1e6;
  for (const Stop& s : stops_[static_cast<size_t>(block_)]) summary_.good_stops += s.state == StopState::kGood;
}

void Acquisition::StartProgram() {
  const auto& stops = plan_.stops[static_cast<size_t>(block_)];
  int first = -1;
  for (size_t k = 0; k < stops.size() && first < 0; ++k)
    if (StopOf(static_cast<int>(k)).state == StopState::kPending) first = static_cast<int>(k);
  if (first < 0) return;
  cib::run_block rb{};
  rb.host_time_us = MonotonicUs();
  rb.block = static_cast<int16_t>(block_);
  rb.first_stop = static_cast<int16_t>(first);
  rb.n_stops = static_cast<int16_t>(stops.size());
  rb.first_position = stops[0];
  rb.direction = static_cast<int8_t>(config_.block_direction);
  rb.settle_us = -1;
  rb.trigger = TriggerKind();
  if (stops.size() <= 64) {
    // Explicit positions: exactly the plan's, with no rounding of an integer spacing.
    rb.n_positions = static_cast<int16_t>(stops.size());
    for (size_t k = 0; k < stops.size(); ++k) rb.positions[k] = stops[k];
  }
  if (!Command(rb, "run_block")) return;  // the reset is handled next: the program starts again after it
  program_running_ = program_started_ = true;
  aborting_ = false;
}

void Acquisition::ShootAgain(int stop) {
  cib::shoot sh{};
  sh.host_time_us = MonotonicUs();
  sh.block = static_cast<int16_t>(block_);
  sh.stop = static_cast<int16_t>(stop);
  sh.move = 1;
  sh.position = plan_.stops[static_cast<size_t>(block_)][static_cast<size_t>(stop)];
  sh.trigger = TriggerKind();
  if (!Command(sh, "shoot")) return;  // as in StartProgram: the program starts again, this stop included
  ++summary_.reshoots;
  Publish();
}

int8_t Acquisition::TriggerKind() const {
  return camera_.trigger_mode() == capture::TriggerMode::kHost ? cib::run_block::TRIGGER_HOST : cib::run_block::TRIGGER_LINE;
}

void Acquisition::RetryOrFlag(int stop, const std::string& why) {
  Stop& s = StopOf(stop);
  ++s.attempts;
  if (s.state == StopState::kGood) return;
  if (s.attempts > config_.max_reshoots) {
    s.state = StopState::kFlagged;
    s.want_reshoot = false;
    ++summary_.flagged;
    store_.RecordEvent("flagged", {{"block", block_}, {"stop", stop}, {"reason", why}, {"attempts", s.attempts}});
    Say(StationImageId(block_, stop) + " flagged: " + why);
    return;
  }
  s.want_reshoot = true;
  store_.RecordEvent("reshoot", {{"block", block_}, {"stop", stop}, {"reason", why}});
}

bool Acquisition::Waiting() const {
  if (block_ < 0) return false;
  for (const Stop& s : stops_[static_cast<size_t>(block_)])
    if (s.awaiting > 0) return true;
  return false;
}

int Acquisition::DoneStops(int block) const {
  int n = 0;
  for (const Stop& s : stops_[static_cast<size_t>(block)]) n += s.state != StopState::kPending;
  return n;
}

// ---- The operator (session_control.h) --------------------------------------------------------------

void Acquisition::Pause() {
  paused_ = true;
  holding_ = false;
  store_.RecordEvent("paused", {{"block", block_}, {"done", DoneStops(block_)}});
  Enter(Phase::kPausing, BlockLabel(block_) + ": pausing after the current stop");
  if (program_running_) SendProgramControl(cib::program_control::PAUSE);
}

void Acquisition::Resume() {
  paused_ = holding_ = program_held_ = false;
  control_->SetHolding(false);
  store_.RecordEvent("resumed", {{"block", block_}, {"done", DoneStops(block_)}});
  Enter(camera_lost_ ? Phase::kCamera : Phase::kBlock, BlockLabel(block_) + (camera_lost_ ? ": resumed, waiting for the camera" : ": resumed"));
  // A program not started yet (paused before it, or reset meanwhile) is started by the block's loop.
  if (!start_program_ && program_running_) SendProgramControl(cib::program_control::RESUME);
}

void Acquisition::AbortSession() {
  ending_ = true;
  Enter(Phase::kStopping, "aborted by the operator: controlled stop");
  aborting_ = true;
  if (program_running_) {
    SendProgramControl(cib::program_control::ABORT);
  } else {
    cib::controlled_stop cs{};
    cs.host_time_us = MonotonicUs();
    Command(cs, "controlled stop");
  }
  // The program's end, and the frames of shots in flight (each comes or times out in the pairer).
  const auto deadline = Clock::now() + milliseconds(static_cast<int>(config_.frame_timeout_ms) + 30000);
  while (Clock::now() < deadline && block_ >= 0) {
    try {
      PumpFor(milliseconds(10));
    } catch (const AcquisitionError&) {
      // a fault while stopping (e.g. the heartbeat): recorded by OnFault; we are stopping anyway
    }
    if (!program_running_ && !Waiting()) break;
  }
  int done = 0, total = 0;
  for (const auto& b : stops_)
    for (const Stop& s : b) {
      done += s.state == StopState::kGood;
      ++total;
    }
  store_.RecordEvent("aborted", {{"block", block_}, {"good_stops", done}, {"stops", total}});
  summary_.good_stops = done;
  throw SessionAborted("aborted by the operator with " + std::to_string(done) + " of " + std::to_string(total) +
                       " stops done: continue with `cib resume " + store_.dir() + "`");
}

void Acquisition::RecordEmergencyStop() {
  if (estop_recorded_ || !control_ || control_->stop_requested() != SessionControl::Stop::kEmergency) return;
  estop_recorded_ = true;
  store_.RecordEvent("emergency_stop", {{"by", "operator"}, {"block", block_}});
}

void Acquisition::EmergencyStopped() {
  ending_ = true;
  RecordEmergencyStop();
  // The e-stop went to the firmware from the operator's thread; its fault event is the record.
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  while (Clock::now() < deadline) PumpFor(milliseconds(10));  // throws on the fault event
  throw AcquisitionError("emergency stop by the operator: " + CodeText(CIB_FAULT_ESTOP_COMMAND), CIB_FAULT_ESTOP_COMMAND);
}

// ---- After a block, and the whole session ----------------------------------------------------------

void Acquisition::WriteDescription() {
  json d = description_;
  for (json& b : d["blocks"])
    for (json& im : b["images"]) {
      auto it = files_.find(im["id"].get<std::string>());
      if (it != files_.end()) im["file"] = it->second;
    }
  WriteFileAtomic(store_.dir() + "/session.json", d.dump(1) + "\n");
}

void Acquisition::AdjustCompleted(int block) {
  WriteDescription();
  const project::Project measured = WithAlphaPriors(measurer_->Project(), config_.applied_drive.alpha_prior_deg);
  json document = project::ProjectDocument(measured);
  const json measurement = measurer_->ProjectDocument().value("measurement", json());
  if (!measurement.is_null()) document["measurement"] = measurement;
  store_.WriteProject(document);
  std::vector<std::string> ids;
  for (int b = 0; b <= block; ++b) ids.push_back(BlockName(b));
  Enter(Phase::kAdjust, "adjusting " + std::string(block == 0 ? "block I" : "blocks I and II"));
  const project::Result* warm = summary_.solutions.empty() ? nullptr : &summary_.solutions.back().result;
  try {
    std::string label;
    for (const std::string& id : ids) label += (label.empty() ? "" : "+") + id;
    AdjustProgress progress;
    if (cb_.on_adjust_progress)
      progress = [&](int step, int steps, const std::string& what) { cb_.on_adjust_progress(label, step, steps, what); };
    BlockSolution s = AdjustBlocks(measured, ids, warm, config_.applied_drive.alpha_prior_deg, progress,
                                   store_.dir() + "/plots/" + label, measurement);
    store_.WriteResult(s.blocks, project::ResultDocument(s.result));
    s.latency_s = std::chrono::duration<double>(Clock::now() - block_end_).count();
    if (cb_.on_solution) cb_.on_solution(s);
    summary_.solutions.push_back(std::move(s));
  } catch (const std::exception& e) {
    // The frames and observations are stored; the adjustment can be run again with `cib adjust`.
    store_.RecordEvent("adjustment_failed", {{"blocks", ids}, {"message", e.what()}});
    Say(std::string("adjustment failed: ") + e.what());
  }
}

void Acquisition::MeasureStored(const SessionState& resume) {
  // Measure again what was stored; those stops are done.
  for (const FrameRecord& f : resume.frames) {
    if (f.block < 0 || f.block >= static_cast<int>(stops_.size())) continue;
    if (f.stop < 0 || f.stop >= static_cast<int>(stops_[static_cast<size_t>(f.block)].size())) continue;
    cv::Mat grey = capture::ReadStoredFrame(store_.dir() + "/" + f.file);
    if (grey.empty()) continue;
    const measure::FrameQuality q = measurer_->AddFrame(f.image_id, grey);
    Stop& s = stops_[static_cast<size_t>(f.block)][static_cast<size_t>(f.stop)];
    s.attempts = f.attempt + 1;
    s.stored = std::max(s.stored, f.attempt + 1);
    if (q.usable()) {
      s.state = StopState::kGood;
      files_[f.image_id] = f.file;
    }
  }
}

AcquisitionSummary Acquisition::Run(const SessionState* resume) {
  try {
    if (resume) MeasureStored(*resume);
    Prepare();
    for (int b = 0; b < static_cast<int>(stops_.size()); ++b) {
      if (DoneStops(b) == static_cast<int>(stops_[static_cast<size_t>(b)].size())) continue;
      if (b > 0 && DoneStops(b) == 0) {
        Enter(Phase::kTurn, "turn the camera 180 degrees on the bar for " + BlockLabel(b));
        if (cb_.wait_for_turn && !cb_.wait_for_turn(b)) throw AcquisitionError("stopped by the operator before " + BlockLabel(b));
      }
      RunBlock(b);
      AdjustCompleted(b);
      PumpFor(milliseconds(0));  // an abort asked during the adjustment ends the session before the next block
    }
  } catch (const SessionAborted& e) {
    Enter(Phase::kAborted, e.what());
    throw;
  } catch (const std::exception& e) {
    if (fault_.empty()) fault_ = e.what();
    Enter(Phase::kFault, e.what());
    throw;
  }
  summary_.pairing_lag_ms = pairer_.lag_us() / 1000.0;
  Enter(Phase::kDone, "session complete");
  return summary_;
}

int64_t Acquisition::HostTime(int64_t mcu_us, int64_t fallback) const {
  if (mcu_us == 0) return 0;
  int64_t host = 0;
  return link_.HostFromMcu(mcu_us, &host) ? host : fallback;
}

void Acquisition::SeeMcuTime(int64_t mcu_us) {
  if (mcu_us <= 0) return;
  if (block_mcu_first_us_ == 0 || mcu_us < block_mcu_first_us_) block_mcu_first_us_ = mcu_us;
  block_mcu_last_us_ = std::max(block_mcu_last_us_, mcu_us);
}

}  // namespace cib::station
