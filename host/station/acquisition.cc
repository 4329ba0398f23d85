#include "acquisition.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

extern "C" {
#include "cib/codes.h"
}
#include "cib/controlled_stop.hpp"
#include "cib/program_control.hpp"
#include "station/configure_message.h"
#include "station/session_plan.h"

namespace cib::station {
using nlohmann::json;

namespace {

std::string CodeText(int code) {
  const char* name = cib_code_name(code);
  const char* message = cib_code_message(code);
  return std::string(name ? name : "code " + std::to_string(code)) + ": " + (message ? message : "unknown code");
}

int64_t MonotonicUs() { return link::HostNowUs(); }

int64_t UnixUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

const char* BlockName(int b) { return b == 0 ? "I" : b == 1 ? "II" : "III"; }

}  // namespace

double PhysicalLimitSeconds(const StationConfig& c, const std::vector<int32_t>& stops) {
  // Each move is a trapezoid (or a triangle when too short to reach cruise): t = d/v + v/a, or
  // 2 sqrt(d/a); then the settle time and the shutter pulse. The first stop is where homing left it.
  const double v = c.max_speed_deg_s, a = c.acceleration_deg_s2;
  double t = 0;
  for (size_t k = 0; k < stops.size(); ++k) {
    const double d = k == 0 ? 0.0 : std::abs(c.drive.Degrees(stops[k]) - c.drive.Degrees(stops[k - 1]));
    if (d > 0) t += d >= v * v / a ? d / v + v / a : 2.0 * std::sqrt(d / a);
    t += (c.settle_ms + c.trigger_pulse_ms) / 1000.0;
  }
  return t;
}

// ---- Inbox ------------------------------------------------------------------------------------

link::Link::Callbacks Inbox::Callbacks() {
  link::Link::Callbacks cb;
  cb.on_message = [this](const link::Incoming& m) { Push(m); };
  cb.on_reset = [this](const link::ResetInfo& r) { PushReset(r); };
  return cb;
}

void Inbox::Push(link::Incoming message) {
  std::function<void(const link::Incoming&)> observer;
  {
    std::lock_guard<std::mutex> lock(mu_);
    observer = observer_;
    messages_.push_back(message);
  }
  if (observer) observer(message);
  cv_.notify_one();
}

void Inbox::PushReset(const link::ResetInfo& reset) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    resets_.push_back(reset);
  }
  cv_.notify_one();
}

std::optional<link::Incoming> Inbox::Pop(int timeout_ms) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return !messages_.empty() || !resets_.empty(); });
  if (messages_.empty()) return std::nullopt;
  link::Incoming m = std::move(messages_.front());
  messages_.pop_front();
  return m;
}

std::vector<link::ResetInfo> Inbox::TakeResets() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<link::ResetInfo> r;
  r.swap(resets_);
  return r;
}

void Inbox::SetObserver(std::function<void(const link::Incoming&)> observer) {
  std::lock_guard<std::mutex> lock(mu_);
  observer_ = std::move(observer);
}

// ---- Acquisition -----------------------------------------------------------------------------

Acquisition::Acquisition(const StationConfig& config, link::Link& link, Inbox& inbox, capture::CameraSource& camera,
                         SessionStore& store, json session_description, AcquisitionCallbacks callbacks)
    : config_(config),
      link_(link),
      inbox_(inbox),
      camera_(camera),
      store_(store),
      description_(std::move(session_description)),
      cb_(std::move(callbacks)),
      plan_(PlanFromConfig(config)) {
  capture::PairerOptions po;
  po.frame_timeout_us = static_cast<int64_t>(config.frame_timeout_ms * 1000.0);
  pairer_ = capture::FramePairer(po);
  meta_ = measure::SessionMetaFromJson(description_);
  measurer_ = std::make_unique<measure::SessionMeasurer>(meta_);
  stops_.resize(plan_.stops.size());
  for (size_t b = 0; b < plan_.stops.size(); ++b) stops_[b].resize(plan_.stops[b].size());
  epoch_offset_us_ = UnixUs() - MonotonicUs();
}

void Acquisition::State(const std::string& state, const std::string& message) {
  store_.SetState(state);
  if (cb_.on_state) cb_.on_state(state, message);
}

void Acquisition::SeeMcuTime(int64_t mcu_us) {
  if (mcu_us <= 0) return;
  if (block_mcu_first_us_ == 0 || mcu_us < block_mcu_first_us_) block_mcu_first_us_ = mcu_us;
  block_mcu_last_us_ = std::max(block_mcu_last_us_, mcu_us);
}

int64_t Acquisition::HostTime(int64_t mcu_us, int64_t fallback) const {
  if (mcu_us == 0) return 0;
  int64_t host = 0;
  return link_.HostFromMcu(mcu_us, &host) ? host : fallback;
}

template <typename T>
link::CommandResult Acquisition::Command(const T& message, const std::string& what) {
  auto future = link_.Send(message);
  if (future.wait_for(std::chrono::seconds(30)) != std::future_status::ready)
    throw AcquisitionError(what + ": no answer from the firmware in 30 s", CIB_LINK_TIMEOUT);
  link::CommandResult r = future.get();
  if (r.dropped_by_reset) throw FirmwareReset();
  if (!r.ok()) throw AcquisitionError(what + " refused: " + r.message, r.status);
  return r;
}

void Acquisition::WaitHoming() {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  homing_done_ = false;
  while (!homing_done_) {
    if (std::chrono::steady_clock::now() > deadline) throw AcquisitionError("homing did not end within 5 minutes");
    if (auto m = inbox_.Pop(50)) HandleMessage(*m, -1);
    if (!inbox_.TakeResets().empty()) throw FirmwareReset();
    if (control_ && control_->stop_requested() != SessionControl::Stop::kNone) ApplyControl(-1);
  }
  if (homing_status_ != CIB_OK) throw AcquisitionError("homing failed: " + CodeText(homing_status_), homing_status_);
}

void Acquisition::Prepare(bool after_reset) {
  // A reset while preparing (the watchdog, a power glitch) starts the preparation again, a few times.
  for (int attempt = 0;; ++attempt) {
    try {
      PrepareOnce(after_reset || attempt > 0);
      return;
    } catch (const FirmwareReset&) {
      ++summary_.resets;
      store_.RecordEvent("firmware_reset", {{"during", "preparation"}});
      if (attempt >= 3) throw AcquisitionError("the firmware keeps resetting while it is being prepared");
    }
  }
}

void Acquisition::PrepareOnce(bool after_reset) {
  State("identify", after_reset ? "firmware reset: identifying it again" : "identifying the firmware");
  const link::IdentifyResult id = link_.WaitIdentified(std::chrono::seconds(20));
  if (id.status != CIB_OK)
    throw AcquisitionError(id.status < 0 ? "no firmware answered on " + link_.port_description() + " within 20 s"
                                         : id.message,
                           id.status < 0 ? CIB_LINK_TIMEOUT : id.status);
  State("configure", "configuring the drive and the trigger");
  cib::clear_fault clear{};
  clear.mask = -1;
  Command(clear, "clear_fault");
  Command(ConfigureMessage(config_), "configure");
  State("home", "homing");
  cib::home home{};
  home.host_time_us = MonotonicUs();
  Command(home, "home");
  WaitHoming();
}

void Acquisition::HandleMessage(const link::Incoming& m, int block) {
  cib::trigger_event te;
  cib::block_event be;
  cib::fault_event fe;
  cib::homing_result hr;
  if (m.Decode(&te)) {
    capture::Shot shot;
    shot.block = te.block;
    shot.stop = te.stop;
    shot.attempt = te.attempt;
    shot.position = te.position;
    shot.exposure_confirmed = te.result == CIB_OK && te.t_exposure_start_us != 0;
    shot.t_received_us = m.host_recv_us;
    shot.t_trigger_us = HostTime(te.t_trigger_us, m.host_recv_us);
    shot.t_exposure_us = HostTime(te.t_exposure_start_us, 0);
    shot.t_trigger_mcu_us = te.t_trigger_us;
    shot.t_exposure_mcu_us = te.t_exposure_start_us;
    const bool feedback = config_.exposure_timeout_ms > 0;
    if (te.result != CIB_OK) {
      ++summary_.missed_exposures;
      store_.RecordEvent("missed_exposure", {{"block", te.block}, {"stop", te.stop}, {"attempt", te.attempt},
                                             {"code", cib_code_name(te.result) ? cib_code_name(te.result) : "?"}});
    }
    if (te.block != block || te.stop < 0 || te.stop >= static_cast<int>(stops_[static_cast<size_t>(block)].size())) {
      store_.RecordEvent("stray_trigger", {{"block", te.block}, {"stop", te.stop}});
      return;
    }
    Stop& s = stops_[static_cast<size_t>(block)][static_cast<size_t>(te.stop)];
    SeeMcuTime(te.t_trigger_us);
    if (te.result == CIB_FAULT_EXPOSURE_FAILED) {
      RetryOrFlag(block, te.stop, "no exposure feedback after the firmware's retries");
      return;
    }
    // Without feedback every trigger is an exposure; with it, only a confirmed one will bring a frame.
    if (!feedback || shot.exposure_confirmed) {
      ++s.awaiting;
      camera_.OnShutter(shot);
      pairer_.AddShot(shot);
    }
  } else if (m.Decode(&be)) {
    if (be.block == block && be.kind == cib::block_event::STARTED) SeeMcuTime(be.mcu_time_us);
    if (be.block == block && be.kind == cib::block_event::PAUSED) program_held_ = true;
    if (be.block == block && be.kind == cib::block_event::RESUMED) program_held_ = false;
    if (be.block == block && (be.kind == cib::block_event::FINISHED || be.kind == cib::block_event::ABORTED)) {
      program_running_ = false;
      if (be.kind == cib::block_event::ABORTED && !aborting_)
        throw AcquisitionError("block " + std::string(BlockName(block)) + " aborted by the firmware: " + CodeText(be.status),
                               be.status);
    }
  } else if (m.Decode(&fe)) {
    if (fe.code == CIB_FAULT_EXPOSURE_MISSED || fe.code == CIB_FAULT_EXPOSURE_FAILED) return;  // handled per trigger
    if (fe.code == CIB_FAULT_ESTOP_COMMAND) RecordEmergencyStop(block);
    store_.RecordEvent("fault", {{"code", cib_code_name(fe.code) ? cib_code_name(fe.code) : "?"},
                                 {"detail", fe.detail},
                                 {"position", fe.position}});
    if (fe.code == CIB_FAULT_EVENTS_LOST)
      throw AcquisitionError("link: " + std::to_string(fe.detail) + " firmware events were lost (" + CodeText(fe.code) + ")",
                             fe.code);
    throw AcquisitionError("firmware fault " + CodeText(fe.code) + " (detail " + std::to_string(fe.detail) + ")", fe.code);
  } else if (m.Decode(&hr)) {
    homing_done_ = true;
    homing_status_ = hr.status;
  }
}

void Acquisition::StartProgram(int block) {
  const auto& stops = plan_.stops[static_cast<size_t>(block)];
  int first = -1;
  for (size_t k = 0; k < stops.size(); ++k)
    if (stops_[static_cast<size_t>(block)][k].state == StopState::kPending) {
      first = static_cast<int>(k);
      break;
    }
  if (first < 0) return;
  cib::run_block rb{};
  rb.host_time_us = MonotonicUs();
  rb.block = static_cast<int16_t>(block);
  rb.first_stop = static_cast<int16_t>(first);
  rb.n_stops = static_cast<int16_t>(stops.size());
  rb.first_position = stops[0];
  rb.direction = static_cast<int8_t>(config_.block_direction);
  rb.settle_us = -1;
  rb.trigger = 1;
  if (stops.size() <= 64) {
    // Explicit positions: exactly the plan's, with no rounding of an integer spacing.
    rb.n_positions = static_cast<int16_t>(stops.size());
    for (size_t k = 0; k < stops.size(); ++k) rb.positions[k] = stops[k];
  }
  try {
    Command(rb, "run_block");
  } catch (const FirmwareReset&) {
    return;  // the reset waits in the inbox: HandleResets prepares again and restarts the program
  }
  program_running_ = true;
}

void Acquisition::ShootAgain(int block, int stop) {
  cib::shoot sh{};
  sh.host_time_us = MonotonicUs();
  sh.block = static_cast<int16_t>(block);
  sh.stop = static_cast<int16_t>(stop);
  sh.move = 1;
  sh.position = plan_.stops[static_cast<size_t>(block)][static_cast<size_t>(stop)];
  try {
    Command(sh, "shoot");
  } catch (const FirmwareReset&) {
    return;  // as in StartProgram: the program is restarted after the reset, this stop included
  }
  ++summary_.reshoots;
}

void Acquisition::RetryOrFlag(int block, int stop, const std::string& why) {
  Stop& s = stops_[static_cast<size_t>(block)][static_cast<size_t>(stop)];
  ++s.attempts;
  if (s.state == StopState::kGood) return;
  if (s.attempts > config_.max_reshoots) {
    s.state = StopState::kFlagged;
    s.want_reshoot = false;
    ++summary_.flagged;
    store_.RecordEvent("flagged", {{"block", block}, {"stop", stop}, {"reason", why}, {"attempts", s.attempts}});
    if (cb_.on_state) cb_.on_state("block", StationImageId(block, stop) + " flagged: " + why);
    return;
  }
  s.want_reshoot = true;
  store_.RecordEvent("reshoot", {{"block", block}, {"stop", stop}, {"reason", why}});
}

void Acquisition::HandlePaired(const capture::Pair& p, const cv::Mat& image, int block) {
  const int stop = p.shot.stop;
  Stop& s = stops_[static_cast<size_t>(block)][static_cast<size_t>(stop)];
  s.awaiting = std::max(0, s.awaiting - 1);
  FrameRecord r;
  r.block = block;
  r.stop = stop;
  r.attempt = s.stored++;
  r.position = p.shot.position;
  r.alpha_deg = config_.applied_drive.AlphaDeg(config_.drive, p.shot.position);
  r.alpha_sigma_deg = config_.applied_drive.alpha_prior_deg;
  r.t_trigger_mcu_us = p.shot.t_trigger_mcu_us;
  r.t_exposure_mcu_us = p.shot.t_exposure_mcu_us;
  r.t_exposure_host_us = (p.shot.t_exposure_us ? p.shot.t_exposure_us : p.shot.t_trigger_us) + epoch_offset_us_;
  r.image_id = StationImageId(block, stop);
  cv::Mat grey;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else grey = image;
  if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U);
  std::vector<uint8_t> png;
  cv::imencode(".png", grey, png);
  store_.StoreFrame(r, png, "png");
  ++summary_.frames_stored;
  r.file = "frames/" + r.image_id + (r.attempt ? "-a" + std::to_string(r.attempt) : "") + ".png";
  if (s.state != StopState::kPending) {
    // A second frame for a stop that has its good one (e.g. shot again across a firmware reset): it
    // is kept, not measured, and the good one stays.
    store_.RecordEvent("extra_frame", {{"block", block}, {"stop", stop}, {"file", r.file}});
    return;
  }
  const measure::FrameQuality q = measurer_->AddFrame(r.image_id, grey);
  if (cb_.on_frame) cb_.on_frame(r, q);
  if (q.usable()) {
    s.state = StopState::kGood;
    s.want_reshoot = false;
    files_[r.image_id] = r.file;
  } else {
    std::string why = "frame unusable:";
    for (const auto& f : q.flags) why += " " + f;
    RetryOrFlag(block, stop, why);
  }
}

void Acquisition::HandleFrames(int block) {
  while (auto img = camera_.Next(0)) {
    images_[img->frame.camera_seq] = img->image;
    pairer_.AddFrame(img->frame);
  }
  const capture::PairerUpdate u = pairer_.Poll(MonotonicUs());
  for (const capture::Pair& p : u.paired) {
    cv::Mat image = images_[p.frame.camera_seq];
    images_.erase(p.frame.camera_seq);
    if (p.shot.block != block) continue;
    HandlePaired(p, image, block);
  }
  for (const capture::Shot& s : u.timed_out) {
    if (s.block != block) continue;
    Stop& st = stops_[static_cast<size_t>(block)][static_cast<size_t>(s.stop)];
    st.awaiting = std::max(0, st.awaiting - 1);
    RetryOrFlag(block, s.stop, "no frame within " + std::to_string(static_cast<int>(config_.frame_timeout_ms)) + " ms");
  }
  for (const capture::Frame& f : u.orphans) {
    cv::Mat image = images_[f.camera_seq];
    images_.erase(f.camera_seq);
    std::vector<uint8_t> png;
    if (!image.empty()) cv::imencode(".png", image, png);
    const std::string name = "orphan-" + std::to_string(f.camera_seq);
    WriteFileAtomic(store_.dir() + "/frames/" + name + ".png", std::string(png.begin(), png.end()));
    store_.RecordEvent("orphan_frame", {{"file", "frames/" + name + ".png"}, {"camera_seq", f.camera_seq}, {"t_us", f.t_us}});
    ++summary_.orphans;
  }
}

void Acquisition::HandleResets(int block, bool* program_running) {
  const auto resets = inbox_.TakeResets();
  if (resets.empty()) return;
  summary_.resets += static_cast<int>(resets.size());
  for (const auto& r : resets)
    store_.RecordEvent("firmware_reset", {{"old_boot_id", r.old_boot_id}, {"new_boot_id", r.new_boot_id}, {"dropped", r.dropped}});
  // Shots in flight at the reset will bring no frame: forget their wait, the stops stay pending.
  for (Stop& s : stops_[static_cast<size_t>(block)]) s.awaiting = 0;
  *program_running = false;
  Prepare(true);
  State("block", std::string("block ") + BlockName(block) + ": resuming after a firmware reset");
  if (paused_) {
    // The operator's pause outlives the reset: the program starts again when the session is resumed.
    holding_ = program_held_ = false;
    restart_program_ = true;
    return;
  }
  StartProgram(block);
}

int Acquisition::DoneStops(int block) const {
  int n = 0;
  for (const Stop& s : stops_[static_cast<size_t>(block)]) n += s.state != StopState::kPending;
  return n;
}

void Acquisition::RunBlock(int block) {
  const auto t0 = std::chrono::steady_clock::now();
  block_mcu_first_us_ = block_mcu_last_us_ = 0;
  auto& stops = stops_[static_cast<size_t>(block)];
  const int total = static_cast<int>(stops.size());
  State("block", std::string("block ") + BlockName(block) + ": " + std::to_string(total) + " stops");
  HoldWhilePaused(block);  // a pause asked before the block: it does not start until resumed
  StartProgram(block);
  int last_done = -1;
  while (true) {
    if (auto m = inbox_.Pop(10)) HandleMessage(*m, block);
    HandleResets(block, &program_running_);
    HandleFrames(block);
    ApplyControl(block);
    const int done = DoneStops(block);
    if (done != last_done && cb_.on_progress) cb_.on_progress(block, done, total);
    last_done = done;
    bool waiting = false;
    for (const Stop& s : stops) waiting |= s.awaiting > 0;
    // Paused: the station holds once the program holds (or is over) and the last frame is in.
    if (paused_ && !holding_ && (!program_running_ || program_held_) && !waiting) {
      holding_ = true;
      if (control_) control_->SetHolding(true);
      State("paused", "block " + std::string(BlockName(block)) + " holds (" + std::to_string(DoneStops(block)) + " of " +
                          std::to_string(total) + " stops done)");
    }
    if (program_running_ || waiting || paused_) continue;
    // The program is over and nothing is in flight: re-shoot, one stop at a time.
    bool shot = false;
    for (int k = 0; k < total && !shot; ++k) {
      Stop& s = stops[static_cast<size_t>(k)];
      if (s.state != StopState::kPending) continue;
      if (!s.want_reshoot) RetryOrFlag(block, k, "no trigger event reached the host");  // never shot at all
      if (s.state != StopState::kPending) continue;
      ShootAgain(block, k);
      s.want_reshoot = false;
      shot = true;
      // The shot's trigger event will raise awaiting; until it comes, wait for it here.
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(config_.frame_timeout_ms) + 30000);
      while (s.awaiting == 0 && s.state == StopState::kPending && !s.want_reshoot &&
             std::chrono::steady_clock::now() < deadline) {
        if (auto m = inbox_.Pop(10)) HandleMessage(*m, block);
        HandleResets(block, &program_running_);
        if (program_running_) break;
        if (control_ && control_->stop_requested() != SessionControl::Stop::kNone) ApplyControl(block);
      }
    }
    if (shot) continue;
    // The stop check of the measurement runs when the block's last frame is in: a frame that shows
    // another stop than it should is unusable, and its stop is shot again.
    bool again = false;
    for (const measure::FrameQuality& q : measurer_->Qualities()) {
      int b, im;
      if (q.usable() || !meta_.Find(q.image, &b, &im) || b != block) continue;
      Stop& s = stops[static_cast<size_t>(im)];
      if (s.state != StopState::kGood) continue;
      s.state = StopState::kPending;
      files_.erase(q.image);
      std::string why = "frame unusable:";
      for (const auto& f : q.flags) why += " " + f;
      RetryOrFlag(block, im, why);
      again = true;
    }
    if (!again) break;
  }
  block_end_ = std::chrono::steady_clock::now();
  summary_.block_seconds[std::min(block, 1)] = std::chrono::duration<double>(block_end_ - t0).count();
  summary_.block_limit_seconds[std::min(block, 1)] = PhysicalLimitSeconds(config_, plan_.stops[static_cast<size_t>(block)]);
  // A reset restarts the MCU clock: the span is then that of the last boot's part (the report says so).
  summary_.block_mcu_seconds[std::min(block, 1)] = (block_mcu_last_us_ - block_mcu_first_us_) / 1e6;
  for (const Stop& s : stops) summary_.good_stops += s.state == StopState::kGood;
}

// ---- Operator control (session_control.h) ------------------------------------------------------

void Acquisition::SendProgramControl(int8_t action) {
  cib::program_control pc{};
  pc.host_time_us = MonotonicUs();
  pc.action = action;
  try {
    Command(pc, action == cib::program_control::PAUSE    ? "pause"
                : action == cib::program_control::RESUME ? "resume"
                                                         : "abort");
  } catch (const FirmwareReset&) {
    // The program is gone with the reset; HandleResets restarts it (or the abort ends the session).
  } catch (const AcquisitionError& e) {
    // The program ended between our look and the command: nothing to pause, resume or abort.
    if (e.code() != CIB_ERR_NOT_RUNNING) throw;
  }
}

void Acquisition::ApplyControl(int block) {
  if (!control_) return;
  const SessionControl::Stop stop = control_->stop_requested();
  if (stop == SessionControl::Stop::kEmergency) EmergencyStopped(block);
  if (stop == SessionControl::Stop::kAbort) AbortSession(block);
  if (block < 0) return;
  const bool want = control_->pause_requested();
  if (want && !paused_) {
    paused_ = true;
    holding_ = false;
    store_.RecordEvent("paused", {{"block", block}, {"done", DoneStops(block)}});
    State("pausing", std::string("block ") + BlockName(block) + ": pausing after the current stop");
    if (program_running_) SendProgramControl(cib::program_control::PAUSE);
  } else if (!want && paused_) {
    paused_ = false;
    holding_ = false;
    program_held_ = false;
    control_->SetHolding(false);
    store_.RecordEvent("resumed", {{"block", block}, {"done", DoneStops(block)}});
    State("block", std::string("block ") + BlockName(block) + ": resumed");
    if (restart_program_) {
      restart_program_ = false;
      StartProgram(block);
    } else if (program_running_) {
      SendProgramControl(cib::program_control::RESUME);
    }
  }
}

void Acquisition::HoldWhilePaused(int block) {
  ApplyControl(block);
  if (!paused_) return;
  holding_ = true;
  if (control_) control_->SetHolding(true);
  State("paused", std::string("block ") + BlockName(block) + " holds before its first stop");
  while (paused_) {
    if (auto m = inbox_.Pop(20)) HandleMessage(*m, block);
    if (!inbox_.TakeResets().empty()) {
      ++summary_.resets;
      store_.RecordEvent("firmware_reset", {{"during", "pause"}});
      Prepare(true);
    }
    ApplyControl(block);
  }
}

void Acquisition::AbortSession(int block) {
  State("stopping", "aborted by the operator: controlled stop");
  aborting_ = true;
  if (program_running_) {
    SendProgramControl(cib::program_control::ABORT);
  } else {
    cib::controlled_stop cs{};
    cs.host_time_us = MonotonicUs();
    try {
      Command(cs, "controlled stop");
    } catch (const FirmwareReset&) {
    }
  }
  // The program's end, and the frames of shots in flight (each comes or times out in the pairer).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(config_.frame_timeout_ms) + 30000);
  while (std::chrono::steady_clock::now() < deadline && block >= 0) {
    if (auto m = inbox_.Pop(10)) {
      try {
        HandleMessage(*m, block);
      } catch (const AcquisitionError&) {
        // a fault while stopping (e.g. the heartbeat): recorded by HandleMessage; we are stopping anyway
      }
    }
    HandleFrames(block);
    bool waiting = false;
    for (const Stop& s : stops_[static_cast<size_t>(block)]) waiting |= s.awaiting > 0;
    if (!program_running_ && !waiting) break;
  }
  int done = 0, total = 0;
  for (const auto& b : stops_)
    for (const Stop& s : b) {
      done += s.state == StopState::kGood;
      ++total;
    }
  store_.RecordEvent("aborted", {{"block", block}, {"good_stops", done}, {"stops", total}});
  summary_.good_stops = done;
  throw SessionAborted("aborted by the operator with " + std::to_string(done) + " of " + std::to_string(total) +
                       " stops done: continue with `cib resume " + store_.dir() + "`");
}

void Acquisition::RecordEmergencyStop(int block) {
  if (estop_recorded_ || !control_ || control_->stop_requested() != SessionControl::Stop::kEmergency) return;
  estop_recorded_ = true;
  store_.RecordEvent("emergency_stop", {{"by", "operator"}, {"block", block}});
}

void Acquisition::EmergencyStopped(int block) {
  RecordEmergencyStop(block);
  // The e-stop went to the firmware from the operator's thread; its fault event is the record.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < deadline)
    if (auto m = inbox_.Pop(10)) HandleMessage(*m, block);  // throws on the fault event
  throw AcquisitionError("emergency stop by the operator: " + CodeText(CIB_FAULT_ESTOP_COMMAND), CIB_FAULT_ESTOP_COMMAND);
}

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
  json project = WithAlphaPriors(measurer_->Project(), config_.applied_drive.alpha_prior_deg);
  store_.WriteProject(project);
  std::vector<std::string> ids;
  for (int b = 0; b <= block; ++b) ids.push_back(BlockName(b));
  State("adjust", "adjusting " + std::string(block == 0 ? "block I" : "blocks I and II"));
  const json* warm = summary_.solutions.empty() ? nullptr : &summary_.solutions.back().result;
  try {
    std::string label;
    for (const std::string& id : ids) label += (label.empty() ? "" : "+") + id;
    AdjustProgress progress;
    if (cb_.on_adjust_progress)
      progress = [&](int step, int steps, const std::string& what) { cb_.on_adjust_progress(label, step, steps, what); };
    BlockSolution s =
        AdjustBlocks(project, ids, warm, config_.applied_drive.alpha_prior_deg, progress, store_.dir() + "/plots/" + label);
    store_.WriteResult(s.blocks, s.result);
    s.latency_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - block_end_).count();
    if (cb_.on_solution) cb_.on_solution(s);
    summary_.solutions.push_back(std::move(s));
  } catch (const std::exception& e) {
    // The frames and observations are stored; the adjustment can be run again with `cib adjust`.
    store_.RecordEvent("adjustment_failed", {{"blocks", ids}, {"message", e.what()}});
    if (cb_.on_state) cb_.on_state("adjust", std::string("adjustment failed: ") + e.what());
  }
}

AcquisitionSummary Acquisition::Run(const SessionState* resume) {
  if (resume) {
    // Measure again what was stored; those stops are done.
    for (const FrameRecord& f : resume->frames) {
      if (f.block < 0 || f.block >= static_cast<int>(stops_.size())) continue;
      if (f.stop < 0 || f.stop >= static_cast<int>(stops_[static_cast<size_t>(f.block)].size())) continue;
      cv::Mat grey = cv::imread(store_.dir() + "/" + f.file, cv::IMREAD_GRAYSCALE);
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
  Prepare(false);
  for (int b = 0; b < static_cast<int>(stops_.size()); ++b) {
    if (DoneStops(b) == static_cast<int>(stops_[static_cast<size_t>(b)].size())) continue;
    if (b > 0 && DoneStops(b) == 0) {
      State("turn", "turn the camera 180 degrees on the bar for block " + std::string(BlockName(b)));
      if (cb_.wait_for_turn && !cb_.wait_for_turn(b)) throw AcquisitionError("stopped by the operator before block II");
    }
    RunBlock(b);
    AdjustCompleted(b);
    ApplyControl(-1);  // an abort asked during the adjustment ends the session before the next block
  }
  summary_.pairing_lag_ms = pairer_.lag_us() / 1000.0;
  State("done", "session complete");
  return summary_;
}

}  // namespace cib::station
