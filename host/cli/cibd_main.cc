// `cibd`: the station daemon. Owns the link to the station (or to an emulator it starts with
// --emulator) and the LCM bus; serves `cib home/jog/status/stop`, scripts (tools/scripts/acquire.py)
// and any LCM client on CIB_COMMAND (see station/daemon.h for what it accepts when), and the
// operator's web page (host/web/web_server.h) on --http ADDRESS:PORT (default [http] listen,
// 127.0.0.1:8080; "off" for none).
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

#include <filesystem>
#include <future>

#include "station/daemon.h"
extern "C" {
#include "cib/codes.h"
}
#include "web/web_auth.h"
#include "web/web_server.h"

namespace {

// The operator's page on listen ("ADDRESS:PORT"; "off": none). Its token is kept in the sessions
// folder and printed once, when it is made. Throws ConfigError for a bad address, runtime_error if
// it cannot listen.
std::unique_ptr<cib::web::WebServer> StartWeb(cib::station::Daemon& daemon, const std::string& listen) {
  if (listen == "off") return nullptr;
  const size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon == 0 || listen.find_first_not_of("0123456789", colon + 1) != std::string::npos ||
      colon + 1 == listen.size())
    throw cib::station::ConfigError("http.listen", "--http: must be ADDRESS:PORT or off (got \"" + listen + "\")");
  const cib::station::StationConfig& config = daemon.config();
  std::filesystem::create_directories(config.output_folder);
  const std::string token_path = (std::filesystem::path(config.output_folder) / "web.token").string();
  bool made = false;
  cib::web::WebOptions wo;
  wo.token = cib::web::LoadOrCreateToken(token_path, &made);
  wo.address = listen.substr(0, colon);
  wo.port = std::stoi(listen.substr(colon + 1));
  wo.sessions_dir = config.output_folder;
  wo.lcm_url = daemon.url();
  wo.max_viewers = config.http_max_viewers;
  wo.notify_url = config.http_notify;
  cib::web::WebBackend wb;
  wb.command = [&daemon](const cib::station_command& c, cib::web::WebBackend::Reply r) { daemon.Command(c, r); };
  wb.station = [&daemon] { return daemon.StationJson(); };
  wb.stops_per_block = [&daemon] { return daemon.config().stops_per_block; };
  auto web = std::make_unique<cib::web::WebServer>(wo, wb);
  if (made)
    std::cout << "cibd: the page's token (printed once; kept in " << token_path << "): " << wo.token << std::endl;
  if (!cib::web::LoopbackAddress(wo.address))
    std::cout << "cibd: the page is on the network: open " << web->url() << "?token=<the token>" << std::endl;
  return web;
}

// --session: one session of the station's plan started at once (no turn step: the simulated camera
// is turned by the plan), watched and steered on the page meanwhile; cibd stops when it ends. A
// signal aborts it (resumable), as in the daemon's own loop.
int RunOneSession(cib::station::Daemon& daemon, cib::web::WebServer* web, sigset_t& signals) {
  cib::station_command c{};
  c.action = cib::station_command::RUN_BLOCK;
  c.n_stops = static_cast<int16_t>(daemon.config().stops_per_block);
  c.mask = -1;
  c.client = "cibd --session";
  std::promise<std::pair<int, std::string>> started;
  daemon.Command(c, [&started](int status, const std::string&, const std::string& message) {
    started.set_value({status, message});
  });
  const auto [status, message] = started.get_future().get();
  if (status != CIB_OK) {
    std::cerr << "cibd: the session did not start: " << message << "\n";
    if (web) web->Stop();
    daemon.Stop();
    return 1;
  }
  std::cout << "cibd: " << message << std::endl;
  const timespec poll{0, 200 * 1000 * 1000};
  bool aborted = false;
  while (daemon.session_running())
    if (sigtimedwait(&signals, nullptr, &poll) > 0 && !aborted) {
      std::cout << "cibd: signal: stopping the session (controlled; resumable)" << std::endl;
      daemon.AbortSession();
      aborted = true;
    }
  const cib::station::DaemonSnapshot s = daemon.Snapshot();
  std::cout << "cibd: session " << s.last_session << std::endl;
  if (!s.session.session.empty()) std::cout << "cibd: report: " << s.session.session << "/report.txt" << std::endl;
  if (web) web->Stop();
  daemon.Stop();
  return s.last_session.rfind("complete", 0) == 0 ? 0 : 1;
}

}  // namespace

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
  std::string http;
  bool one_session = false;
  app.add_flag("--session", one_session,
               "run one session of the station's plan at once, then stop (exit: the session's: 0 complete, 1 stopped)");
  app.add_option("--http", http, "the operator's page on ADDRESS:PORT, or \"off\" (default: [http] listen, 127.0.0.1:8080)");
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

  o.progress = one_session;
  try {
    cib::station::Daemon daemon(o);
    daemon.Start();
    // The station works without its page: a page that cannot be served is said, not fatal.
    std::unique_ptr<cib::web::WebServer> web;
    try {
      web = StartWeb(daemon, http.empty() ? daemon.config().http_listen : http);
    } catch (const cib::station::ConfigError&) {
      throw;
    } catch (const std::exception& e) {
      std::cerr << "cibd: the operator's page is not served: " << e.what() << "\n";
    }
    std::cout << "cibd: ready on " << daemon.url() << " (station " << daemon.config().port << ")" << std::endl;
    if (web) std::cout << "cibd: the operator's page: " << web->url() << std::endl;
    if (one_session) return RunOneSession(daemon, web.get(), signals);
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
    if (web) web->Stop();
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
