// The logic of `cibd`, the station daemon: it owns the serial Link to the station (or to an emulator
// it starts) and the LCM Bridge, republishes every firmware message on the bus, and serves the
// station_command channel: each command is checked against its ranges (bus/command_check.h, in the
// Bridge) and against the daemon's state here, then sent to the firmware; the answer goes back on
// CIB_COMMAND_RESULT once the firmware acknowledged it (or refused it, with its code).
//
// State rules (the firmware checks again, this is the operator-facing first line):
//   * HOME, JOG, CLEAR_FAULT, RUN_BLOCK need the link ready and no session running;
//   * JOG also needs the axis homed (from the last status);
//   * STOP and ESTOP are always forwarded while the daemon holds the link;
//   * STATUS is answered by the daemon itself (link state, firmware state, position, faults, session).
//   * RUN_BLOCK starts a whole session (station/session_runner.h) in a worker thread (with
//     operator_turn it holds before block II until TURNED); RESUME_SESSION continues an aborted
//     one of the sessions folder the same way. RunSession
//     opens its own link, on the daemon's station port (or the daemon's emulator's pty), so the
//     daemon releases its link for the session and takes it back after; while it runs, motion
//     commands are refused;
//   * during a session PAUSE, RESUME, ABORT, STOP (= abort: controlled, resumable), ESTOP and TURNED
//     go to the session (station/session_control.h); without one PAUSE, RESUME, ABORT, TURNED are
//     refused;
//   * SHOOT is refused: the session re-shoots by itself.
#ifndef CIB_STATION_DAEMON_H
#define CIB_STATION_DAEMON_H

#include <nlohmann/json.hpp>

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "bus/bridge.h"
#include "cib/session_state.hpp"
#include "cib/status.hpp"
#include "link/link.h"
#include "station/emulator_process.h"
#include "station/session_runner.h"
#include "station/station_config.h"

namespace cib::station {

struct DaemonOptions {
  std::string config_path;                 // station.toml ("" = defaults)
  std::string lcm_url;                     // "" = the config's [bus] url
  bool emulator = false;                   // start cibfw-sim and connect to it instead of [station] port
  std::string emulator_program;            // "" = EmulatorProcess::DefaultProgram()
  std::vector<std::string> emulator_args;  // extra --name=value settings for it
  bool qemu = false;                       // with emulator: the mps2-an385 image under QEMU instead
  std::string qemu_program;                // "" = EmulatorProcess::DefaultQemu()
  std::string qemu_image;                  // "" = EmulatorProcess::DefaultQemuImage()
  std::string output;                      // sessions folder override ("" = the config's)
  bool progress = false;                   // the sessions' progress lines on stderr (cibd --session)
};

// What STATUS reports (also for tests).
struct DaemonSnapshot {
  link::LinkState link_state = link::LinkState::kStopped;
  bool have_status = false;
  cib::status status{};        // last status message of the firmware
  bool session_running = false;
  std::string last_session;    // message of the last finished session
  uint64_t commands = 0;       // commands handled (after the range checks)
  cib::session_state session{};  // the running (or last) session's state (session_model.h)
};

class Daemon {
 public:
  // Throws ConfigError (naming the key) for a bad config, EmulatorError if the emulator does not start,
  // std::runtime_error if the bus cannot be set up.
  explicit Daemon(DaemonOptions options);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Starts the emulator (if asked), the link and the bus; returns once the bus thread runs.
  void Start();
  // Stops the bus, waits for a running session to end, stops the link and the emulator.
  void Stop();
  // Aborts a running session (controlled stop; it stays resumable); false if none runs.
  bool AbortSession();

  // A command from another front end (the operator's page), after its own checks: the same state
  // rules and answers as a command from the bus.
  void Command(const cib::station_command& c, bus::Bridge::Reply reply) { OnCommand(c, std::move(reply)); }
  // The station for the page: link, firmware state, homed, position (deg), faults, session, counts.
  nlohmann::json StationJson() const;

  DaemonSnapshot Snapshot() const;
  bool session_running() const { return session_running_; }
  // One line: "link ready, firmware idle, homed, position 12.000 deg, faults 0x0, no session".
  std::string StatusLine() const;
  const StationConfig& config() const { return config_; }
  std::string url() const { return bridge_ ? bridge_->url() : url_; }

 private:
  void OnCommand(const cib::station_command& c, bus::Bridge::Reply reply);
  void StartLink();
  void StopLink();
  void Configure();  // queues the configure message after each handshake (from the link's callback)
  template <typename T>
  void Forward(const T& msg, const std::string& what, bus::Bridge::Reply reply);
  void StartSession(const cib::station_command& c, bus::Bridge::Reply reply);
  std::string OpenError() const;  // " (why the port did not open)" or ""

  DaemonOptions options_;
  StationConfig config_;
  std::string url_;
  std::unique_ptr<EmulatorProcess> emulator_;
  std::unique_ptr<bus::Bridge> bridge_;

  mutable std::mutex mu_;  // guards link_, status_, session fields
  std::unique_ptr<link::Link> link_;
  bool have_status_ = false;
  cib::status status_{};
  std::atomic<bool> session_running_{false};
  std::string last_session_;
  cib::session_state session_state_{};  // from the session's model (RunOptions::on_state)
  std::thread session_thread_;
  std::unique_ptr<SessionControl> session_control_;  // of the running (or last) session
  std::atomic<bool> configured_{false};
  double heartbeat_speed_ = 1.0;  // the emulator's --speed: the firmware's heartbeat timeout scales with it
  std::atomic<uint64_t> commands_{0};
  std::atomic<bool> stopping_{false};
  mutable std::mutex reason_mu_;  // guards open_error_ (written on the link's thread)
  std::string open_error_;        // last reason the station port could not be opened
};

}  // namespace cib::station

#endif
