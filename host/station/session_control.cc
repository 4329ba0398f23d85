#include "station/session_control.h"

extern "C" {
#include "cib/codes.h"
}

namespace cib::station {

std::string SessionControl::Pause() {
  std::lock_guard<std::mutex> l(mu_);
  if (stop_ != Stop::kNone) return "the session is stopping already";
  pause_ = true;
  return "";
}

std::string SessionControl::Resume() {
  std::lock_guard<std::mutex> l(mu_);
  if (stop_ != Stop::kNone) return "the session is stopping: continue it with `cib resume SESSION` once it ended";
  if (!pause_) return "the session is not paused";
  pause_ = false;
  return "";
}

std::string SessionControl::Abort() {
  std::lock_guard<std::mutex> l(mu_);
  if (stop_ == Stop::kNone) stop_ = Stop::kAbort;
  cv_.notify_all();
  return "";
}

std::string SessionControl::Turned() {
  std::lock_guard<std::mutex> l(mu_);
  if (!waiting_turn_) return "the session is not waiting for the camera to be turned";
  turned_ = true;
  cv_.notify_all();
  return "";
}

bool SessionControl::WaitForTurn() {
  std::unique_lock<std::mutex> l(mu_);
  waiting_turn_ = true;
  turned_ = false;
  cv_.wait(l, [this] { return turned_ || stop_ != Stop::kNone; });
  waiting_turn_ = false;
  return turned_ && stop_ == Stop::kNone;
}

std::string SessionControl::EmergencyStop() {
  std::lock_guard<std::mutex> call(call_mu_);  // the hook is not replaced (its link not gone) meanwhile
  std::function<void()> stopper;
  {
    std::lock_guard<std::mutex> l(mu_);
    stop_ = Stop::kEmergency;
    cv_.notify_all();
    if (!stopper_ || estop_sent_) return "";
    estop_sent_ = true;
    stopper = stopper_;
  }
  stopper();
  return "";
}

bool SessionControl::pause_requested() const {
  std::lock_guard<std::mutex> l(mu_);
  return pause_;
}

SessionControl::Stop SessionControl::stop_requested() const {
  std::lock_guard<std::mutex> l(mu_);
  return stop_;
}

void SessionControl::SetHolding(bool holding) {
  std::lock_guard<std::mutex> l(mu_);
  holding_ = holding;
}

bool SessionControl::holding() const {
  std::lock_guard<std::mutex> l(mu_);
  return holding_;
}

void SessionControl::SetEmergencyStopper(std::function<void()> stopper) {
  std::lock_guard<std::mutex> call(call_mu_);
  bool send = false;
  {
    std::lock_guard<std::mutex> l(mu_);
    stopper_ = stopper;
    send = stopper && stop_ == Stop::kEmergency && !estop_sent_;
    estop_sent_ = estop_sent_ || send;
  }
  if (send) stopper();
}

bool AnswerSessionCommand(SessionControl& control, const cib::station_command& c, const bus::Bridge::Reply& reply) {
  std::string refusal, done;
  switch (c.action) {
    case cib::station_command::PAUSE:
      refusal = control.Pause();
      done = "session pausing after the current stop";
      break;
    case cib::station_command::RESUME:
      refusal = control.Resume();
      done = "session resumed";
      break;
    case cib::station_command::ABORT:
    case cib::station_command::STOP:
      refusal = control.Abort();
      done = "session stopping (controlled); it stays resumable with `cib resume SESSION`";
      break;
    case cib::station_command::ESTOP:
      refusal = control.EmergencyStop();
      done = "emergency stop sent to the firmware; the session ends with FAULT_ESTOP_COMMAND";
      break;
    case cib::station_command::TURNED:
      refusal = control.Turned();
      done = "camera turned: the session goes on with the next block";
      break;
    default:
      return false;
  }
  if (refusal.empty())
    reply(CIB_OK, "", done);
  else
    reply(CIB_ERR_BUSY, "action", bus::ActionName(c.action) + " refused: " + refusal);
  return true;
}

}  // namespace cib::station
