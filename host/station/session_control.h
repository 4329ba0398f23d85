// Operator requests to a running session from other threads: cibd's bus commands (PAUSE, RESUME,
// ABORT, STOP, ESTOP), the session's own bus when `cib run` runs it, a signal. The acquisition
// polls it between messages:
//   * pause: the firmware's block program finishes the current stop (move, settle, exposure) and
//     holds; between host-paced re-shoots the host holds; frames in flight are still stored;
//   * resume: the program goes on from where it holds;
//   * abort: a controlled stop of the program, the frames in flight are waited for, and the session
//     ends "aborted": resumable with `cib resume SESSION` (only the stops without a good frame);
//   * emergency stop: sent to the firmware at once from the caller's thread (the hook the session
//     installs) — motor off, FAULT_ESTOP_COMMAND latched — and the session ends with that fault;
//   * turned: the operator turned the camera 180 deg; a session holding in phase "turn" (it was
//     started with operator_turn) goes on with the next block.
#ifndef CIB_STATION_SESSION_CONTROL_H
#define CIB_STATION_SESSION_CONTROL_H

#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>

#include "bus/bridge.h"
#include "cib/station_command.hpp"

namespace cib::station {

class SessionControl {
 public:
  enum class Stop { kNone, kAbort, kEmergency };

  // Each returns "" when taken, or a one-line refusal for the operator.
  std::string Pause();
  std::string Resume();
  std::string Abort();
  std::string EmergencyStop();
  std::string Turned();  // refused unless the session waits for the camera to be turned

  // The session holds here until Turned() (true) or a stop is asked (false).
  bool WaitForTurn();

  bool pause_requested() const;
  Stop stop_requested() const;
  // What the session is doing about a pause: the acquisition says when it holds.
  void SetHolding(bool holding);
  bool holding() const;

  // The session's way to send an emergency stop at once (e.g. link.Send(emergency_stop)); called
  // on the thread that asks for it. An e-stop asked before the hook is set is sent when it is set.
  void SetEmergencyStopper(std::function<void()> stopper);

 private:
  std::mutex call_mu_;  // held while the hook runs or is replaced
  mutable std::mutex mu_;
  std::condition_variable cv_;  // WaitForTurn
  bool waiting_turn_ = false, turned_ = false;
  bool pause_ = false;
  bool holding_ = false;
  Stop stop_ = Stop::kNone;
  bool estop_sent_ = false;
  std::function<void()> stopper_;
};

// The operator commands of a running session on the bus: PAUSE, RESUME, ABORT and STOP (both a
// controlled stop that leaves the session resumable), ESTOP, TURNED. Answers through reply and returns
// true for those; false (not answered) for every other action.
bool AnswerSessionCommand(SessionControl& control, const cib::station_command& c, const bus::Bridge::Reply& reply);

}  // namespace cib::station

#endif
