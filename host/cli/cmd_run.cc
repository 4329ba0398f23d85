// `cib run`: a station session — identify, configure, home, block I, turn, block II — with the
// online adjustment and a report. `--emulator` runs it against the firmware emulator (the README's
// main job); `cib resume SESSION` continues a session that stopped.
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <thread>

#include "commands.h"
#include "station/session_runner.h"

namespace {

// Runs the session with Ctrl-C (SIGINT) and SIGTERM as the operator's abort: the first stops the
// session in a controlled way (frames in flight stored, resumable with `cib resume`), a second one
// leaves at once (exit 130). The signals are taken by a thread with sigwait; children (the emulator)
// unblock them again after fork.
cib::station::RunResult RunWithSignals(cib::station::RunOptions o) {
  cib::station::SessionControl control;
  o.control = &control;
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);  // children unblock them (station/child_process.h)
  std::atomic<bool> done{false};
  std::thread watcher([&] {
    int taken = 0;
    const timespec poll{0, 200 * 1000 * 1000};
    while (!done) {
      if (sigtimedwait(&signals, nullptr, &poll) <= 0) continue;
      if (++taken == 1) {
        std::cerr << "\ncib: stopping the session (controlled; `cib resume SESSION` continues it); "
                     "signal again to leave at once\n";
        control.Abort();
      } else {
        std::cerr << "cib: second signal: leaving the session unfinished\n";
        std::_Exit(130);
      }
    }
  });
  cib::station::RunResult r = cib::station::RunSession(o);
  done = true;
  watcher.join();
  pthread_sigmask(SIG_UNBLOCK, &signals, nullptr);
  return r;
}

// The outcome on stdout when the session completed, on stderr (as every error) when it did not; the
// report and the session folder on stdout in both cases.
int Finish(const std::string& command, const cib::station::RunResult& r) {
  if (r.exit_code == 0)
    std::cout << r.message << "\n";
  else
    std::cerr << "cib " << command << ": " << r.message << "\n";
  if (!r.report_path.empty()) std::cout << "report: " << r.report_path << "\n";
  if (!r.session_dir.empty()) std::cout << "session: " << r.session_dir << "\n";
  return r.exit_code;
}

void AddSessionOptions(CLI::App* cmd, cib::station::RunOptions* o) {
  cmd->add_flag("--emulator", o->emulator, "start the firmware emulator cibfw-sim and connect to it");
  cmd->add_option("--emulator-program", o->emulator_program, "path of cibfw-sim (default: the one built with cib)");
  cmd->add_option("--emulator-arg", o->emulator_args, "an emulator setting, --emulator-arg=--speed=4 (repeatable)");
  cmd->add_flag("--qemu", [o](int64_t) { o->emulator = o->qemu = true; },
                "run the firmware's mps2-an385 image under qemu-system-arm instead of cibfw-sim (deterministic virtual time, no host heartbeat)");
  cmd->add_option("--qemu-image", o->qemu_image, "the mps2-an385 image (default: the arm build's cibfw-mps2.elf)");
  cmd->add_option("--qemu-program", o->qemu_program, "qemu-system-arm to use (default: from PATH, or $CIB_QEMU)");
  cmd->add_flag("--yes,-y", [o](int64_t) { o->wait_for_operator = false; },
                "do not wait for the operator before block II (the camera is turned already, or simulated)");
  cmd->add_option("--camera-drop-rate", o->camera_drop_rate, "synthetic camera: share of exposures that give no frame")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--no-bus", [o](int64_t) { o->bus = false; }, "do not publish on the LCM bus");
  cmd->add_flag("--no-progress", [o](int64_t) { o->progress = false; }, "no progress output");
}

cib::cli::CommandRegistrar run_reg("run", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "run a station session: home, block I, turn, block II, adjustment, report");
  auto o = std::make_shared<cib::station::RunOptions>();
  cmd->add_option("--config,-c", o->config_path, "station configuration (TOML; see docs/station.md)")->check(CLI::ExistingFile);
  cmd->add_option("--session", o->session_id, "session id, a plain name inside the sessions folder (default: the date and time)");
  cmd->add_option("--port", o->port, "serial port of the station (overrides [station] port; `cib ports` lists them)");
  cmd->add_option("--output,-o", o->output, "folder of the sessions (overrides [output] folder)");
  AddSessionOptions(cmd, o.get());
  return [o]() { return Finish("run", RunWithSignals(*o)); };
});

cib::cli::CommandRegistrar resume_reg("resume", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("resume", "continue a session that stopped, at the first stop without a good frame");
  auto o = std::make_shared<cib::station::RunOptions>();
  cmd->add_option("session", o->resume_dir, "the session folder")->required()->check(CLI::ExistingDirectory);
  AddSessionOptions(cmd, o.get());
  return [o]() { return Finish("resume", RunWithSignals(*o)); };
});

}  // namespace
