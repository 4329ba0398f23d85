// `cib run`: a station session — identify, configure, home, block I, turn, block II — with the
// online adjustment and a report. `--emulator` runs it against the firmware emulator (the README's
// main job); `cib resume SESSION` continues a session that stopped.
#include <iostream>
#include <memory>

#include "commands.h"
#include "station/session_runner.h"

namespace {

int Finish(const cib::station::RunResult& r) {
  std::cout << r.message << "\n";
  if (!r.report_path.empty()) std::cout << "report: " << r.report_path << "\n";
  if (!r.session_dir.empty()) std::cout << "session: " << r.session_dir << "\n";
  return r.exit_code;
}

void AddSessionOptions(CLI::App* cmd, cib::station::RunOptions* o) {
  cmd->add_flag("--emulator", o->emulator, "start the firmware emulator cibfw-sim and connect to it");
  cmd->add_option("--emulator-program", o->emulator_program, "path of cibfw-sim (default: the one built with cib)");
  cmd->add_option("--emulator-arg", o->emulator_args, "an emulator setting, --emulator-arg=--speed=4 (repeatable)");
  cmd->add_flag("--qemu", [o](int64_t) { o->emulator = o->qemu = true; },
                "run the firmware's mps2-an385 image under qemu-system-arm instead of cibfw-sim (real time)");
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
  cmd->add_option("--session", o->session_id, "session id (default: the date and time)");
  cmd->add_option("--output,-o", o->output, "folder of the sessions (overrides [output] folder)");
  AddSessionOptions(cmd, o.get());
  return [o]() { return Finish(cib::station::RunSession(*o)); };
});

cib::cli::CommandRegistrar resume_reg("resume", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("resume", "continue a session that stopped, at the first stop without a good frame");
  auto o = std::make_shared<cib::station::RunOptions>();
  cmd->add_option("session", o->resume_dir, "the session folder")->required()->check(CLI::ExistingDirectory);
  AddSessionOptions(cmd, o.get());
  return [o]() { return Finish(cib::station::RunSession(*o)); };
});

}  // namespace
