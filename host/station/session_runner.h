// Everything a session needs, put together: the station configuration, the emulator (for a
// simulated session), the serial link, the camera, the LCM bus, the session directory and the
// acquisition flow; terminal progress and the final report. `cib run`, `cib resume` and `cibd`
// call this; they only parse their options.
#ifndef CIB_STATION_SESSION_RUNNER_H
#define CIB_STATION_SESSION_RUNNER_H

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cib/session_state.hpp"

#include "station/acquisition.h"
#include "station/session_control.h"
#include "station/station_config.h"

namespace cib::station {

struct RunOptions {
  std::string config_path;               // station.toml ("" = defaults)
  std::string session_id;                // "" = from the date and time
  std::string output;                    // overrides [output] folder
  std::string resume_dir;                // resume this session instead of starting one
  std::string port;                      // overrides [station] port ("" = the config's)
  bool emulator = false;                 // start cibfw-sim and connect to it
  std::string emulator_program;          // "" = EmulatorProcess::DefaultProgram()
  std::vector<std::string> emulator_args;  // extra --name=value settings for it
  bool qemu = false;                     // the station is the mps2-an385 image under QEMU (no heartbeat);
                                         // with emulator: start it instead of cibfw-sim
  std::string qemu_program;              // "" = EmulatorProcess::DefaultQemu()
  std::string qemu_image;                // "" = EmulatorProcess::DefaultQemuImage()
  bool wait_for_operator = true;         // prompt before block II (false: the camera is turned already)
  double camera_drop_rate = 0.0;         // synthetic camera: share of exposures without a frame
  bool bus = true;                       // publish on the LCM bus (a bus that cannot start is a warning)
  bool answer_commands = true;           // answer CIB_COMMAND with "busy" (false when cibd, which runs
                                         // the session, answers them itself)
  bool progress = true;                  // terminal progress bars
  bool turn_by_command = false;          // before block II hold in phase "turn" until control->Turned()
                                         // (the operator's page or TURNED on the bus), not the terminal
  bool thumbnails = true;                // SESSION/thumbs/<image>.jpg with the targets drawn (the page's)
  std::function<void(const cib::session_state&)> on_state;  // every change of the session's state
                                                           // (from the session's thread)
  SessionControl* control = nullptr;     // pause / resume / abort / e-stop from another thread (cibd);
                                         // without it the session's own bus answers those commands
  // Wraps the camera the configuration opened (tests: the virtual camera's shutter line); null: none.
  std::function<std::unique_ptr<capture::CameraSource>(std::unique_ptr<capture::CameraSource>)> wrap_camera;
};

struct RunResult {
  int exit_code = 0;           // 0 complete, 1 stopped (fault, abort) or not converged, 2 bad input
  bool aborted = false;        // stopped by the operator's abort: resumable
  std::string session_dir;
  std::string report_path;     // SESSION/report.txt
  AcquisitionSummary summary;
  cib::session_state state{};  // the session's last state (session_model.h)
  std::string message;         // one line: what happened
};

// Runs (or resumes) a session; never throws for user or station problems: they become the exit
// code and the message, which is also printed.
RunResult RunSession(const RunOptions& options);

}  // namespace cib::station

#endif
