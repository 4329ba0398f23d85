// `cibd`: the station daemon. Owns the link to the station (or to an emulator it starts with
// --emulator) and the LCM bus; serves `cib home/jog/status/stop`, scripts (tools/scripts/acquire.py)
// and any LCM client on CIB_COMMAND (see station/daemon.h for what it accepts when).
//
// Shutdown: SIGINT and SIGTERM are blocked in every thread and taken by sigwait() in main, so the
// daemon stops its bus, link and emulator in order instead of dying in a signal handler.
#include <CLI/CLI.hpp>

#include <pthread.h>

#include <csignal>
#include <cstdlib>
#include <ctime>
#include <cstdio>
#include <iostream>

#include "station/daemon.h"

int main(int argc, char** argv) {
  CLI::App app{"cibd: CIB Station daemon (link to the station, LCM bus, commands)"};
  cib::station::DaemonOptions o;
  app.add_option("--config", o.config_path, "station.toml");
  app.add_option("--url", o.lcm_url, "LCM URL (default: the config's [bus] url)");
  app.add_flag("--emulator", o.emulator, "start the firmware emulator cibfw-sim and use it as the station");
  app.add_option("--emulator-program", o.emulator_program, "path of cibfw-sim");
  app.add_option("--emulator-arg", o.emulator_args, "extra --name=value setting for the emulator (repeatable)");
  app.add_flag("--qemu", [&o](int64_t) { o.emulator = o.qemu = true; },
               "run the firmware's mps2-an385 image under qemu-system-arm instead of cibfw-sim (real time)");
  app.add_option("--qemu-image", o.qemu_image, "the mps2-an385 image (default: the arm build's cibfw-mps2.elf)");
  app.add_option("--qemu-program", o.qemu_program, "qemu-system-arm to use (default: from PATH, or $CIB_QEMU)");
  app.add_option("--output", o.output, "sessions folder (overrides [output] folder)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  // Before any thread starts: they inherit the mask. Children unblock them (station/child_process.h).
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  try {
    cib::station::Daemon daemon(o);
    daemon.Start();
    std::cout << "cibd: ready on " << daemon.url() << " (station " << daemon.config().port << ")" << std::endl;
    int sig = 0;
    sigwait(&signals, &sig);
    std::cout << "cibd: " << (sig == SIGINT ? "SIGINT" : "SIGTERM") << ", stopping" << std::endl;
    // A running session is aborted (a controlled stop: the frames in flight are stored, the
    // session stays resumable with `cib resume SESSION`) and waited for, unless a second signal
    // comes. Leaving then is safe for the data too: the session directory is written atomically;
    // the emulators get SIGTERM as their parent goes away.
    if (daemon.AbortSession()) {
      std::cout << "cibd: stopping the running session (controlled; `cib resume SESSION` continues it); "
                   "signal again to leave at once"
                << std::endl;
      const timespec poll{0, 200 * 1000 * 1000};
      while (daemon.session_running()) {
        if (sigtimedwait(&signals, nullptr, &poll) > 0) {
          std::cout << "cibd: second signal: leaving the session unfinished" << std::endl;
          std::_Exit(1);
        }
      }
    }
    daemon.Stop();
    std::cout << "cibd: stopped" << std::endl;
    return 0;
  } catch (const cib::station::ConfigError& e) {
    std::cerr << "cibd: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "cibd: " << e.what() << "\n";
    return 1;
  }
}
