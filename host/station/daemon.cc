// cibd's logic: see daemon.h for the state rules.
#include "station/daemon.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>

extern "C" {
#include "cib/codes.h"
}
#include "cib/clear_fault.hpp"
#include "cib/controlled_stop.hpp"
#include "cib/emergency_stop.hpp"
#include "cib/home.hpp"
#include "cib/move.hpp"
#include "cib/session_state.hpp"
#include "link/open_port.h"
#include "station/configure_message.h"

namespace cib::station {

namespace {

int64_t EpochNowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

const char* FirmwareStateName(int s) {
  switch (s) {
    case cib::status::STATE_IDLE: return "idle";
    case cib::status::STATE_HOMING: return "homing";
    case cib::status::STATE_MOVING: return "moving";
    case cib::status::STATE_BLOCK: return "block";
    case cib::status::STATE_PAUSED: return "paused";
    case cib::status::STATE_STOPPING: return "stopping";
    case cib::status::STATE_FAULT: return "fault";
    default: return "unknown";
  }
}

}  // namespace

Daemon::Daemon(DaemonOptions options) : options_(std::move(options)) {
  if (!options_.config_path.empty()) config_ = LoadStationConfig(options_.config_path);
  if (!options_.output.empty()) config_.output_folder = options_.output;
  url_ = options_.lcm_url.empty() ? config_.lcm_url : options_.lcm_url;
}

Daemon::~Daemon() { Stop(); }

void Daemon::Start() {
  // Under QEMU the image's virtual time skips idle periods: host heartbeats cannot keep pace with it.
  if (options_.qemu) config_.heartbeat_timeout_ms = 0;
  if (options_.emulator) {
    std::vector<std::string> args = {"--microsteps-per-rev=" + std::to_string(config_.drive.microsteps_per_rev),
                                     "--gear-ratio=" + std::to_string(config_.drive.gear_ratio)};
    args.insert(args.end(), options_.emulator_args.begin(), options_.emulator_args.end());
    const std::string link_path =
        (std::filesystem::temp_directory_path() / ("cibd-emulator-" + std::to_string(::getpid()))).string();
    if (options_.qemu)
      emulator_ = EmulatorProcess::Qemu(options_.qemu_program.empty() ? EmulatorProcess::DefaultQemu() : options_.qemu_program,
                                        options_.qemu_image.empty() ? EmulatorProcess::DefaultQemuImage() : options_.qemu_image,
                                        args, link_path);
    else
      emulator_ = std::make_unique<EmulatorProcess>(
          options_.emulator_program.empty() ? EmulatorProcess::DefaultProgram() : options_.emulator_program, args,
          link_path);
    emulator_->Start();
    config_.port = emulator_->link_path();
  }
  bus::BridgeOptions bo;
  bo.key = LoadStationKey(config_);
  bridge_ = std::make_unique<bus::Bridge>(
      url_, [this](const cib::station_command& c, bus::Bridge::Reply reply) { OnCommand(c, std::move(reply)); },
      [](const std::string& e) { std::fprintf(stderr, "cibd: bus: %s\n", e.c_str()); }, bo);
  StartLink();
  bridge_->Start();
}

void Daemon::Stop() {
  if (stopping_.exchange(true)) return;
  if (bridge_) bridge_->Stop();
  if (session_thread_.joinable()) session_thread_.join();  // cibd_main aborts it first (AbortSession)
  StopLink();
  emulator_.reset();
  bridge_.reset();
}

bool Daemon::AbortSession() {
  if (!session_running_ || !session_control_) return false;
  session_control_->Abort();
  return true;
}

void Daemon::StartLink() {
  link::PortSelector sel;
  sel.path = config_.port;
  sel.usb_vid = config_.usb_vid;
  sel.usb_pid = config_.usb_pid;
  sel.serial = config_.usb_serial;
  link::LinkOptions lo;
  if (config_.heartbeat_timeout_ms > 0)
    lo.heartbeat_period_ms = std::max(10, static_cast<int>(config_.heartbeat_timeout_ms / 10.0));
  link::Link::Callbacks cb;
  cb.on_message = [this](const link::Incoming& m) {
    if (bridge_) bridge_->RepublishFirmware(m);
    cib::status st;
    if (m.Decode(&st)) {
      std::lock_guard<std::mutex> l(mu_);
      status_ = st;
      have_status_ = true;
    }
  };
  // After each handshake (first connection, firmware reset, reopen) the firmware needs its
  // configuration again. Sent from the callback (Send only queues: link.h allows it); the answer
  // comes on the link's thread, which Stop() joins before the daemon goes away.
  cb.on_identified = [this](const link::IdentifyResult& r) {
    if (r.status != CIB_OK) {
      std::fprintf(stderr, "cibd: link: %s\n", r.message.c_str());
      return;
    }
    configured_ = false;
    Configure();
  };
  cb.on_state = [](link::LinkState s, const std::string& why) {
    std::fprintf(stderr, "cibd: link %s%s%s\n", link::LinkStateName(s), why.empty() ? "" : ": ", why.c_str());
  };
  std::lock_guard<std::mutex> l(mu_);
  configured_ = false;
  have_status_ = false;
  // The opener keeps why the port could not be opened (the link only says "closed"), for STATUS
  // and refusals; a new reason is logged once.
  auto opener = [this, sel]() -> std::unique_ptr<link::SerialPort> {
    try {
      auto port = link::OpenStationPort(sel);
      std::lock_guard<std::mutex> l(reason_mu_);
      open_error_.clear();
      return port;
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> l(reason_mu_);
      if (open_error_ != e.what()) std::fprintf(stderr, "cibd: station port: %s\n", e.what());
      open_error_ = e.what();
      throw;
    }
  };
  link_ = std::make_unique<link::Link>(opener, lo, cb);
  link_->Start();
}

void Daemon::StopLink() {
  std::unique_ptr<link::Link> l;
  {
    std::lock_guard<std::mutex> g(mu_);
    l = std::move(link_);
  }
  if (l) l->Stop();
}

void Daemon::Configure() {
  std::lock_guard<std::mutex> l(mu_);
  if (!link_) return;  // being stopped or released to a session
  link_->Send(ConfigureMessage(config_), [this](const link::CommandResult& r) {
    if (r.ok())
      configured_ = true;
    else
      std::fprintf(stderr, "cibd: configure refused: %s\n", r.message.c_str());
  });
}

template <typename T>
void Daemon::Forward(const T& msg, const std::string& what, bus::Bridge::Reply reply) {
  std::lock_guard<std::mutex> l(mu_);
  if (!link_) {
    reply(CIB_ERR_BUSY, "action", what + " refused: the link is released while a session runs");
    return;
  }
  if (link_->state() != link::LinkState::kReady) {
    reply(CIB_LINK_CLOSED, "action",
          what + " refused: the link to the station is " + link::LinkStateName(link_->state()) + OpenError());
    return;
  }
  link_->Send(msg, [what, reply](const link::CommandResult& r) {
    if (r.ok())
      reply(CIB_OK, "", what + " acknowledged by the firmware");
    else
      reply(r.status, "", what + ": " + r.message);
  });
}

void Daemon::OnCommand(const cib::station_command& c, bus::Bridge::Reply reply) {
  commands_++;
  const bool session = session_running_;
  if (session && session_control_ && AnswerSessionCommand(*session_control_, c, reply)) return;
  auto refuse_in_session = [&](const char* what) {
    if (!session) return false;
    reply(CIB_ERR_BUSY, "action", std::string(what) + " refused: a session is running");
    return true;
  };
  switch (c.action) {
    case cib::station_command::STATUS:
      reply(CIB_OK, "", StatusLine());
      return;
    case cib::station_command::HOME: {
      if (refuse_in_session("home")) return;
      cib::home m{};
      m.host_time_us = link::HostNowUs();
      Forward(m, "home", reply);
      return;
    }
    case cib::station_command::JOG: {
      if (refuse_in_session("jog")) return;
      {
        std::lock_guard<std::mutex> l(mu_);
        if (have_status_ && !status_.homed) {
          reply(CIB_ERR_NOT_HOMED, "action", "jog refused: the axis is not homed (send home first)");
          return;
        }
        if (!have_status_) {
          reply(CIB_ERR_NOT_HOMED, "action", "jog refused: no status from the firmware yet");
          return;
        }
      }
      cib::move m{};
      m.host_time_us = link::HostNowUs();
      m.relative = c.relative ? 1 : 0;
      m.target = static_cast<int32_t>(config_.drive.Microsteps(c.angle_deg));
      char what[96];
      std::snprintf(what, sizeof what, "jog %s %.4f deg", c.relative ? "by" : "to", c.angle_deg);
      Forward(m, what, reply);
      return;
    }
    case cib::station_command::STOP: {
      if (refuse_in_session("stop")) return;
      cib::controlled_stop m{};
      m.host_time_us = link::HostNowUs();
      Forward(m, "stop", reply);
      return;
    }
    case cib::station_command::ESTOP: {
      if (refuse_in_session("estop")) return;  // the session holds the port: see daemon.h
      cib::emergency_stop m{};
      m.host_time_us = link::HostNowUs();
      m.source = 0;
      Forward(m, "estop", reply);
      return;
    }
    case cib::station_command::CLEAR_FAULT: {
      if (refuse_in_session("clear-fault")) return;
      cib::clear_fault m{};
      m.host_time_us = link::HostNowUs();
      m.mask = c.mask;
      Forward(m, "clear-fault", reply);
      return;
    }
    case cib::station_command::RUN_BLOCK:
      if (refuse_in_session("run-block")) return;
      StartSession(c, reply);
      return;
    case cib::station_command::PAUSE:
    case cib::station_command::RESUME:
    case cib::station_command::ABORT:
      reply(CIB_ERR_NOT_RUNNING, "action", bus::ActionName(c.action) + " refused: no session is running");
      return;
    default:
      reply(CIB_ERR_BAD_ARGUMENT, "action",
            bus::ActionName(c.action) + " is not supported by cibd (a session re-shoots its stops by itself)");
      return;
  }
}

void Daemon::StartSession(const cib::station_command& c, bus::Bridge::Reply reply) {
  if (c.block != 0 || c.stop != 0) {
    reply(CIB_ERR_BAD_ARGUMENT, c.block != 0 ? "block" : "stop",
          "run-block starts a whole session from block 0, stop 0 (resume with `cib resume`)");
    return;
  }
  // The block plan comes from the station configuration (RunOptions has no field to override it):
  // a different n_stops is refused rather than silently ignored.
  if (c.n_stops != config_.stops_per_block) {
    reply(CIB_ERR_BAD_ARGUMENT, "n_stops",
          "run-block: n_stops = " + std::to_string(c.n_stops) + " but the station configuration plans " +
              std::to_string(config_.stops_per_block) + " stops per block");
    return;
  }
  if (session_thread_.joinable()) session_thread_.join();  // the previous session's finished thread
  session_running_ = true;
  // The session opens the station port itself: release it (a port is exclusive). With --emulator,
  // RunSession starts its own emulator: the daemon's one idles meanwhile.
  StopLink();
  RunOptions ro;
  ro.config_path = options_.config_path;
  ro.output = config_.output_folder;
  // The session uses the station the daemon has: its port, or its emulator (no second one).
  ro.port = config_.port;
  ro.emulator_args = options_.emulator_args;  // the emulator's --speed scales the heartbeat timeout
  ro.qemu = options_.qemu;                    // no heartbeat under QEMU
  ro.wait_for_operator = false;  // no terminal: the camera is turned between blocks by the block plan
  ro.progress = false;
  ro.bus = true;
  ro.answer_commands = false;  // this daemon answers them
  session_control_ = std::make_unique<SessionControl>();
  ro.control = session_control_.get();
  reply(CIB_OK, "", "session started (its progress is on " + std::string(bus::kSessionChannel) + ")");
  session_thread_ = std::thread([this, ro] {
    const RunResult r = RunSession(ro);
    {
      std::lock_guard<std::mutex> l(mu_);
      last_session_ = (r.exit_code == 0 ? "complete: " : "stopped: ") + r.message +
                      (r.session_dir.empty() ? "" : " (" + r.session_dir + ")");
    }
    // The end of the session on the bus: "ended", with the outcome, for scripts that started it.
    if (bridge_) {
      cib::session_state st{};
      st.utime = EpochNowUs();
      st.session = r.session_dir;
      st.state = "ended";
      st.block = -1;
      st.stops_done = static_cast<int16_t>(r.summary.good_stops);
      st.frames = r.summary.frames_stored;
      st.reshoots = r.summary.reshoots;
      st.message = "exit " + std::to_string(r.exit_code) + ": " + r.message;
      bridge_->Publish(bus::kSessionChannel, st);
    }
    if (!stopping_) StartLink();
    session_running_ = false;
  });
}

std::string Daemon::OpenError() const {
  std::lock_guard<std::mutex> l(reason_mu_);
  return open_error_.empty() ? "" : " (" + open_error_ + ")";
}

DaemonSnapshot Daemon::Snapshot() const {
  DaemonSnapshot s;
  std::lock_guard<std::mutex> l(mu_);
  s.link_state = link_ ? link_->state() : link::LinkState::kStopped;
  s.have_status = have_status_;
  s.status = status_;
  s.session_running = session_running_;
  s.last_session = last_session_;
  s.commands = commands_;
  return s;
}

std::string Daemon::StatusLine() const {
  const DaemonSnapshot s = Snapshot();
  std::ostringstream o;
  o << "link " << (s.session_running ? "released to the session" : link::LinkStateName(s.link_state));
  if (!s.session_running && s.link_state == link::LinkState::kClosed) o << OpenError();
  if (s.have_status) {
    char buf[160];
    std::snprintf(buf, sizeof buf, ", firmware %s, %s, position %.4f deg, faults 0x%x",
                  FirmwareStateName(s.status.state), s.status.homed ? "homed" : "not homed",
                  config_.drive.Degrees(s.status.position), static_cast<unsigned>(s.status.faults));
    o << buf;
  } else {
    o << ", no firmware status yet";
  }
  if (bridge_ && bridge_->stats().unauthorized > 0)
    o << ", " << bridge_->stats().unauthorized << " bus command(s) refused without the station's key";
  const bool paused = s.session_running && session_control_ && session_control_->holding();
  o << (paused ? ", session paused" : s.session_running ? ", session running" : ", no session");
  if (!s.last_session.empty()) o << ", last session " << s.last_session;
  return o.str();
}

}  // namespace cib::station
