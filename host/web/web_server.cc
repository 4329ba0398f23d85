// The operator's page: see web_server.h for the interface, web_auth.h for who may do what.
#include "web_server.h"

#include <httplib.h>
#include <lcm/lcm-cpp.hpp>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <future>
#include <sstream>

#include "bus/bus_socket.h"
#include "bus/channels.h"
#include "bus/command_auth.h"
#include "bus/command_check.h"
#include "bus/link_status.h"
#include "cib/block_solution.hpp"
#include "cib/fault_event.hpp"
#include "cib/frame_meta.hpp"
#include "cib/link_status.hpp"
#include "cib/status.hpp"
#include "cib/trigger_event.hpp"
#include "session_files.h"
#include "station/session_model.h"
#include "web_auth.h"

extern "C" {
#include "cib/codes.h"
extern char** environ;
}

namespace cib::web {

using nlohmann::json;

namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return "";
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void Json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(body.dump(), "application/json");
}

void Refuse(httplib::Response& res, int status, const std::string& why) { Json(res, status, {{"ok", false}, {"error", why}}); }

// HTTP status of a command's answer code.
int HttpStatus(int code) {
  if (code == CIB_OK) return 200;
  if (code == CIB_ERR_BAD_ARGUMENT || code == CIB_ERR_UNKNOWN_TYPE) return 400;
  if (code == CIB_ERR_NOT_AUTHORIZED) return 403;
  return 409;
}

template <typename T>
bool Decode(const lcm::ReceiveBuffer* rbuf, T* m) {
  return m->decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) >= 0;
}

// The station_command of a page command and its JSON body; "" or the refusal (field: message).
std::string MakeCommand(const std::string& name, const json& body, int stops_per_block, cib::station_command* c) {
  using C = cib::station_command;
  *c = C{};
  c->mask = -1;
  c->client = "web page";
  auto number = [&](const char* key, double* out) -> std::string {
    if (!body.contains(key)) return std::string(key) + ": missing";
    if (!body[key].is_number()) return std::string(key) + ": must be a number";
    *out = body[key].get<double>();
    return "";
  };
  if (name == "pause") c->action = C::PAUSE;
  else if (name == "continue") c->action = C::RESUME;
  else if (name == "abort") c->action = C::ABORT;
  else if (name == "stop") c->action = C::STOP;
  else if (name == "estop") c->action = C::ESTOP;
  else if (name == "home") c->action = C::HOME;
  else if (name == "turned") c->action = C::TURNED;
  else if (name == "jog") {
    c->action = C::JOG;
    if (std::string e = number("angle_deg", &c->angle_deg); !e.empty()) return e;
    if (body.contains("relative") && !body["relative"].is_boolean()) return "relative: must be true or false";
    c->relative = body.value("relative", false) ? 1 : 0;
  } else if (name == "start") {
    c->action = C::RUN_BLOCK;
    c->n_stops = static_cast<int16_t>(stops_per_block);
    if (body.contains("operator_turn") && !body["operator_turn"].is_boolean()) return "operator_turn: must be true or false";
    c->operator_turn = body.value("operator_turn", true) ? 1 : 0;
  } else if (name == "resume") {
    c->action = C::RESUME_SESSION;
    if (!body.contains("session") || !body["session"].is_string()) return "session: the id of the session to resume";
    c->session = body["session"].get<std::string>();
    c->operator_turn = 1;
  } else {
    return "";  // the caller answers 404
  }
  for (const auto& [k, v] : body.items()) {
    static const char* known[] = {"angle_deg", "relative", "operator_turn", "session"};
    bool ok = false;
    for (const char* n : known) ok = ok || k == n;
    if (!ok) return k + ": not a field of any command";
  }
  return "";
}

bool KnownCommand(const std::string& n) {
  for (const char* k : {"pause", "continue", "abort", "resume", "stop", "estop", "home", "jog", "turned", "start"})
    if (n == k) return true;
  return false;
}

}  // namespace

WebServer::WebServer(WebOptions options, WebBackend backend)
    : o_(std::move(options)), backend_(std::move(backend)), hub_(static_cast<size_t>(std::max(1, o_.max_viewers))) {
  if (o_.assets_dir.empty()) o_.assets_dir = CIB_WEB_ASSETS_DIR;
  if (o_.token.empty()) throw std::runtime_error("web page: no token");
  bus_ = bus::OpenBus(o_.lcm_url);
  for (const char* ch : {bus::kSessionChannel, bus::kSolutionChannel, bus::kFrameChannel, "CIB_TRIGGER", "CIB_FAULT",
                         "CIB_STATUS", bus::kLinkChannel})
    bus_->subscribe(ch, &WebServer::OnBus, this);
  http_ = std::make_unique<httplib::Server>();
  // Each live stream holds a thread: room for every viewer and for the page's other requests.
  const size_t threads = static_cast<size_t>(o_.max_viewers) + 8;
  http_->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  http_->set_payload_max_length(o_.max_body_bytes);
  http_->set_keep_alive_timeout(5);
  Routes();
  port_ = o_.port == 0 ? http_->bind_to_any_port(o_.address) : (http_->bind_to_port(o_.address, o_.port) ? o_.port : -1);
  if (port_ <= 0)
    throw std::runtime_error("web page: cannot listen on " + o_.address + ":" + std::to_string(o_.port) +
                             " (in use? [http] listen in station.toml, or cibd --http ADDRESS:PORT)");
  http_thread_ = std::thread([this] { http_->listen_after_bind(); });
  bus_thread_ = std::thread([this] {
    while (!stop_) {
      bus_->handleTimeout(100);
      while (::waitpid(-1, nullptr, WNOHANG) > 0) {
      }  // notifications that ended
    }
  });
}

WebServer::~WebServer() { Stop(); }

void WebServer::Stop() {
  if (stop_.exchange(true)) return;
  hub_.Close();
  if (http_) http_->stop();
  if (http_thread_.joinable()) http_thread_.join();
  if (bus_thread_.joinable()) bus_thread_.join();
}

std::string WebServer::url() const {
  const std::string host = o_.address == "0.0.0.0" ? "127.0.0.1" : o_.address;
  return "http://" + host + ":" + std::to_string(port_) + "/";
}

WebStats WebServer::stats() const {
  WebStats s;
  s.requests = requests_;
  s.refused = refused_;
  s.viewers = hub_.viewers();
  s.viewers_refused = hub_.refused();
  s.frames_dropped = hub_.dropped();
  s.events = hub_.published();
  return s;
}

json WebServer::Status() const {
  json j;
  j["station"] = backend_.station ? backend_.station() : json::object();
  {
    std::lock_guard<std::mutex> l(mu_);
    j["session"] = have_session_ ? station::SessionStateJson(session_) : json();
  }
  const WebStats s = stats();
  j["web"] = {{"viewers", s.viewers}, {"max_viewers", o_.max_viewers}, {"viewers_refused", s.viewers_refused},
              {"refused", s.refused}, {"frames_dropped", s.frames_dropped}};
  j["plan"] = {{"stops_per_block", backend_.stops_per_block ? backend_.stops_per_block() : 0}};
  return j;
}

void WebServer::OnBus(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const int64_t bus_us = rbuf->recv_utime;
  if (channel == bus::kSessionChannel) {
    cib::session_state s;
    if (!Decode(rbuf, &s)) return;
    bool notify_fault = false;
    {
      std::lock_guard<std::mutex> l(mu_);
      notify_fault = s.state == "fault" && session_.state != "fault";
      session_ = s;
      have_session_ = true;
    }
    json j = station::SessionStateJson(s);
    j["bus_utime"] = bus_us;
    hub_.Publish("session", j.dump());
    if (notify_fault) Notify("CIB Station: session stopped", s.fault + (s.advice.empty() ? "" : " — " + s.advice));
  } else if (channel == "CIB_TRIGGER") {
    cib::trigger_event t;
    if (!Decode(rbuf, &t)) return;
    hub_.Publish("trigger", json{{"block", t.block}, {"stop", t.stop}, {"attempt", t.attempt}, {"result", t.result},
                                 {"bus_utime", bus_us}, {"sent_utime", bus::EpochNowUs()}}
                                .dump());
  } else if (channel == bus::kFrameChannel) {
    cib::frame_meta f;
    if (!Decode(rbuf, &f)) return;
    hub_.Publish("frame", json{{"image", f.image_id}, {"block", f.block}, {"stop", f.stop}, {"attempt", f.attempt},
                               {"path", f.path}, {"bus_utime", bus_us}}
                              .dump());
  } else if (channel == bus::kSolutionChannel) {
    cib::block_solution b;
    if (!Decode(rbuf, &b)) return;
    hub_.Publish("solution", json{{"blocks", b.blocks}, {"converged", b.converged != 0}, {"sigma0", b.sigma0},
                                  {"points", b.n_points}, {"bus_utime", bus_us}}
                                 .dump());
    char body[200];
    std::snprintf(body, sizeof body, "%s: %s, sigma0 %.3f, %d points, mean point sigma %.2f mm", b.blocks.c_str(),
                  b.converged ? "converged" : "NOT converged", b.sigma0, b.n_points, b.mean_point_sigma_m * 1000);
    Notify("CIB Station: block solution", body);
  } else if (channel == "CIB_FAULT") {
    cib::fault_event f;
    if (!Decode(rbuf, &f)) return;
    hub_.Publish("fault", json{{"code", f.code}, {"name", station::CodeName(f.code)}, {"text", station::CodeMessage(f.code)},
                               {"advice", station::FaultAdvice(f.code)}, {"detail", f.detail}, {"bus_utime", bus_us}}
                              .dump());
  } else if (channel == "CIB_STATUS") {
    {
      std::lock_guard<std::mutex> l(mu_);
      if (bus_us - last_station_us_ < 250000) return;  // 4 a second are enough for a page
      last_station_us_ = bus_us;
    }
    hub_.Publish("station", (backend_.station ? backend_.station() : json::object()).dump());
  } else if (channel == bus::kLinkChannel) {
    cib::link_status l;
    if (!Decode(rbuf, &l)) return;
    hub_.Publish("link", json{{"state", l.state}, {"port", l.port}, {"srtt_us", l.srtt_us}}.dump());
  }
}

void WebServer::Notify(const std::string& title, const std::string& body) {
  if (o_.notify_url.empty()) return;
  std::vector<std::string> args = {o_.notify_program, "-t", title, "-b", body, o_.notify_url};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  // Not waited for here (the bus thread reaps it): a slow notification never holds the page.
  if (::posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0)
    std::fprintf(stderr, "cibd: web: notification not sent: cannot start %s\n", o_.notify_program.c_str());
}

void WebServer::Routes() {
  const bool loopback = LoopbackAddress(o_.address);
  // Who may do what (web_auth.h), before any route.
  http_->set_pre_routing_handler([this, loopback](const httplib::Request& req, httplib::Response& res) {
    requests_++;
    auto refuse = [&](int status, const std::string& why) {
      refused_++;
      Refuse(res, status, why);
      return httplib::Server::HandlerResponse::Handled;
    };
    const std::string header = req.get_header_value("X-CIB-Token");
    const bool post = req.method == "POST";
    if (loopback && !LoopbackHost(req.get_header_value("Host")))
      return refuse(403, "Host \"" + req.get_header_value("Host").substr(0, 64) + "\" is not this station (localhost only)");
    if (post || !loopback) {
      const std::string given = !header.empty() || post ? header : req.get_param_value("token");
      if (given.empty())
        return refuse(401, post ? "the X-CIB-Token header is missing (state-changing requests carry the page's token)"
                                : "a token is needed (X-CIB-Token header or ?token=): the page is bound to the network");
      if (!TokenMatches(given, o_.token)) return refuse(403, "wrong token");
    }
    if (HasEncodedSeparator(req.target)) return refuse(400, "encoded slashes, backslashes or NUL in the path");
    return httplib::Server::HandlerResponse::Unhandled;
  });
  http_->set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (res.status == 413) return Refuse(res, 413, "the body is too large");
    if (!res.body.empty()) return;
    if (res.status == 404) return Refuse(res, 404, req.method + " " + req.path.substr(0, 80) + ": not here");
    if (res.status == 400 && req.method == "POST")
      return Refuse(res, 400, "bad request: a POST carries a JSON body ({} for a command without fields)");
    Refuse(res, res.status, "HTTP " + std::to_string(res.status));
  });

  http_->Get("/", [this](const httplib::Request&, httplib::Response& res) {
    std::string page = ReadFile(o_.assets_dir + "/index.html");
    if (page.empty()) return Refuse(res, 500, "the page's assets are missing in " + o_.assets_dir);
    const size_t at = page.find("{{TOKEN}}");
    if (at != std::string::npos) page.replace(at, 9, o_.token);
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Frame-Options", "DENY");
    res.set_content(page, "text/html; charset=utf-8");
  });
  http_->Get(R"(/assets/([A-Za-z0-9_.-]+))", [this](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.matches[1];
    std::string path;
    if (name == "app.js" || name == "style.css") path = o_.assets_dir + "/" + name;
    else if (name == "dygraph.min.js" || name == "dygraph.min.css") path = o_.chart_dir + "/" + name;
    const std::string body = path.empty() ? "" : ReadFile(path);
    if (body.empty()) return Refuse(res, 404, "no asset " + name + (path.empty() ? "" : " (" + path + ")"));
    res.set_header("Cache-Control", "max-age=300");
    res.set_content(body, ContentType(name));
  });
  http_->Get("/api/status", [this](const httplib::Request&, httplib::Response& res) { Json(res, 200, Status()); });
  http_->Get("/api/sessions", [this](const httplib::Request&, httplib::Response& res) {
    Json(res, 200, {{"sessions", ListSessions(o_.sessions_dir)}});
  });
  http_->Get("/events", [this](const httplib::Request&, httplib::Response& res) {
    std::shared_ptr<Viewer> v = hub_.Join(EventHub::Frame("status", 0, Status().dump()));
    if (!v)
      return Refuse(res, 503, "too many live viewers (" + std::to_string(o_.max_viewers) +
                                  "): close another page, or raise [http] max_viewers");
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Accel-Buffering", "no");
    res.set_chunked_content_provider(
        "text/event-stream",
        [v](size_t, httplib::DataSink& sink) {
          const std::optional<std::string> f = v->Next(std::chrono::seconds(10));
          if (!f) {
            sink.done();
            return true;
          }
          const std::string& frame = f->empty() ? std::string(": keep-alive\n\n") : *f;
          return sink.write(frame.data(), frame.size());
        },
        [this, v](bool) { hub_.Leave(v); });
  });
  http_->Post(R"(/api/([a-z_]+))", [this](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.matches[1];
    if (!KnownCommand(name)) return Refuse(res, 404, "no command \"" + name + "\"");
    json body = json::object();
    if (!req.body.empty()) {
      body = json::parse(req.body, nullptr, false);
      if (body.is_discarded() || !body.is_object()) return Refuse(res, 400, "the body must be a JSON object");
    }
    cib::station_command c;
    const std::string bad = MakeCommand(name, body, backend_.stops_per_block ? backend_.stops_per_block() : 0, &c);
    if (!bad.empty()) return Json(res, 400, {{"ok", false}, {"code", "ERR_BAD_ARGUMENT"}, {"message", bad}});
    // The same range check as the bus's, then the daemon's own rules.
    const bus::CommandCheck check = bus::CheckCommand(c);
    if (!check.ok())
      return Json(res, 400, {{"ok", false}, {"code", station::CodeName(check.status)}, {"field", check.field}, {"message", check.message}});
    if (!backend_.command) return Refuse(res, 503, "no station behind this page");
    auto answer = std::make_shared<std::promise<json>>();
    auto fut = answer->get_future();
    auto once = std::make_shared<std::atomic<bool>>(false);
    backend_.command(c, [answer, once](int status, const std::string& field, const std::string& message) {
      if (once->exchange(true)) return;
      answer->set_value({{"ok", status == CIB_OK}, {"code", station::CodeName(status)}, {"status", status},
                         {"field", field}, {"message", message}});
    });
    if (fut.wait_for(std::chrono::milliseconds(o_.command_timeout_ms)) != std::future_status::ready)
      return Refuse(res, 504, name + ": no answer from the station within " + std::to_string(o_.command_timeout_ms / 1000) + " s");
    const json a = fut.get();
    Json(res, HttpStatus(a["status"].get<int>()), a);
  });
  http_->Get(R"(/sessions/([^/]+)/(.+))", [this](const httplib::Request& req, httplib::Response& res) {
    const Resolved r = ResolveSessionFile(o_.sessions_dir, req.matches[1], req.matches[2]);
    if (!r.ok) {
      refused_++;
      return Refuse(res, r.http_status, r.reason);
    }
    res.set_header("Cache-Control", "no-cache");
    res.set_content(ReadFile(r.path), ContentType(r.path));
  });
}

}  // namespace cib::web
