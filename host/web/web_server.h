// The operator's page, served by cibd itself (cpp-httplib): the station watched and driven from a
// phone or a laptop in the field, with no internet (every asset, the charting library included, is
// served from this host). The interface under the page, for scripts too (docs/daemon.md):
//
//   GET  /                      the page (host/web/assets/index.html, app.js, style.css)
//   GET  /assets/<file>         its assets and Debian's dygraphs (libjs-dygraphs)
//   GET  /api/status            the station and the session's state as JSON (station, session, web)
//   GET  /api/sessions          the sessions of the sessions folder with their files to download
//   GET  /events                the live stream (text/event-stream): events "status" (first),
//                               "session" (the session model at every change), "trigger" (each
//                               exposure: block, stop, bus_utime), "frame", "solution", "fault",
//                               "station" (the firmware's status, at most 4 a second), "link"
//   POST /api/<command>         pause, continue, abort, resume, stop, estop, home, jog, turned,
//                               start; the token in the X-CIB-Token header; a JSON body of at most
//                               max_body_bytes (jog: {"angle_deg": 10, "relative": true}; resume:
//                               {"session": "<id>"}); the command goes through the same range check
//                               as the bus's (bus/command_check.h) and the daemon's state rules; the
//                               answer: {"ok", "code", "field", "message"} with 200, 400 (bad
//                               field), 403 (not authorized), 409 (refused by state or firmware)
//   GET  /sessions/<id>/<file>  a session's report, plots, results, project, logs (session_files.h)
//
// Who may do what: web_auth.h. The live stream is fed from the LCM bus (its own bus::OpenBus
// instance) through EventHub (event_hub.h): at most max_viewers streams at once, a viewer beyond
// that gets 503 and a one-line reason. Optional notification (apprise) when a block's solution
// arrives or the session stops with a fault.
#ifndef CIB_WEB_WEB_SERVER_H
#define CIB_WEB_WEB_SERVER_H

#include <nlohmann/json.hpp>

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "cib/session_state.hpp"
#include "cib/station_command.hpp"
#include "event_hub.h"

namespace httplib {
class Server;
}
namespace lcm {
class LCM;
class ReceiveBuffer;
}

namespace cib::web {

struct WebOptions {
  std::string address = "127.0.0.1";  // listen address; not loopback => every request needs the token
  int port = 8080;                     // 0 = any free port (tests)
  std::string token;                   // the page's token (web_auth.h)
  std::string sessions_dir;            // the sessions folder (downloads, the session list)
  std::string assets_dir;              // index.html, app.js, style.css ("" = the source tree's)
  std::string chart_dir = "/usr/share/javascript/dygraphs";  // Debian's libjs-dygraphs
  std::string lcm_url;                 // the bus the live stream is fed from
  int max_viewers = 64;                // live streams at once
  size_t max_body_bytes = 4096;        // POST bodies
  int command_timeout_ms = 10000;      // wait for the daemon's (the firmware's) answer
  std::string notify_url;              // apprise URL(s) to notify ("" = none)
  std::string notify_program = "apprise";
};

// What the server asks of the daemon.
struct WebBackend {
  using Reply = std::function<void(int status, const std::string& field, const std::string& message)>;
  std::function<void(const cib::station_command&, Reply)> command;  // the daemon's command handler
  std::function<nlohmann::json()> station;                          // link, firmware, position, counts
  std::function<int()> stops_per_block;                             // what "start" asks for
};

struct WebStats {
  uint64_t requests = 0, refused = 0;  // refused: no or wrong token, foreign Host, bad path
  size_t viewers = 0;
  uint64_t viewers_refused = 0, frames_dropped = 0, events = 0;
};

class WebServer {
 public:
  // Throws std::runtime_error naming the address if it cannot listen, or the bus if it cannot open.
  WebServer(WebOptions options, WebBackend backend);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  int port() const { return port_; }
  std::string url() const;  // http://ADDRESS:PORT/
  WebStats stats() const;
  void Stop();

 private:
  void Routes();
  void OnBus(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  nlohmann::json Status() const;
  void Notify(const std::string& title, const std::string& body);

  WebOptions o_;
  WebBackend backend_;
  std::unique_ptr<httplib::Server> http_;
  std::unique_ptr<lcm::LCM> bus_;
  EventHub hub_;
  int port_ = 0;
  std::thread http_thread_, bus_thread_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mu_;            // session_, last_station_us_
  cib::session_state session_{};     // the last session state heard
  bool have_session_ = false;
  int64_t last_station_us_ = 0;
  std::atomic<uint64_t> requests_{0}, refused_{0};
};

}  // namespace cib::web

#endif
