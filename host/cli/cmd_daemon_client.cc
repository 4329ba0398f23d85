// `cib home`, `cib jog ANGLE [--relative]`, `cib status`, `cib stop [--estop]`, and for a running
// session `cib pause`, `cib continue`, `cib abort`: clients of cibd (or of the session `cib run` runs,
// which answers pause, continue, abort, stop and estop itself). Each
// publishes one station_command on CIB_COMMAND, signed with the station's key (bus/command_auth.h;
// the key file of --config's [bus] key_file, else bus::DefaultBusKeyPath(); an e-stop goes out
// unsigned when there is no key), and waits for the command_result with its request_id on
// CIB_COMMAND_RESULT. Output: the daemon's one-line message. Exit codes: 0 accepted; 1 refused by
// the daemon's state or the firmware, or no answer (is cibd running?); 2 invalid input (a field out
// of range, named in the message; no usable key; refused for want of the key).
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <iostream>
#include <memory>
#include <optional>
#include <random>

#include "bus/bus_key.h"
#include "bus/bus_socket.h"
#include "bus/channels.h"
#include "bus/command_auth.h"
#include "cib/command_result.hpp"
#include "cib/station_command.hpp"
#include "commands.h"
#include "station/station_config.h"
extern "C" {
#include "cib/codes.h"
}

namespace {

struct ClientOptions {
  std::string url;         // "" = the config's [bus] url, else bus::kDefaultUrl
  std::string config;      // station.toml: its [bus] url and key_file
  double timeout_s = 5.0;  // wait for the answer (s)
};

// The station's key and URL from the options; false (message printed) if the key cannot be used.
// An e-stop needs no key: a missing one leaves it unsigned.
bool Credentials(const std::string& name, const ClientOptions& o, bool estop, std::string* url,
                 std::optional<cib::bus::BusKey>* key) {
  cib::station::StationConfig config;
  try {
    if (!o.config.empty()) config = cib::station::LoadStationConfig(o.config);
    *url = !o.url.empty() ? o.url : !o.config.empty() ? config.lcm_url : cib::bus::kDefaultUrl;
    *key = cib::bus::LoadBusKey(config.bus_key_file);
    return true;
  } catch (const cib::station::ConfigError& e) {
    std::cerr << "cib " << name << ": " << e.what() << "\n";
  } catch (const cib::bus::BusKeyError& e) {
    if (estop) return true;  // the one command a local process may always send
    std::cerr << "cib " << name << ": " << e.what() << "\n";
  }
  return false;
}

// Sends c and waits for its answer; returns the exit code and prints the message.
int Ask(const std::string& name, const ClientOptions& o, cib::station_command c) {
  std::string url;
  std::optional<cib::bus::BusKey> key;
  if (!Credentials(name, o, c.action == cib::station_command::ESTOP, &url, &key)) return cib::cli::kExitInvalidInput;
  std::unique_ptr<lcm::LCM> bus;
  try {
    bus = cib::bus::OpenBus(url);
  } catch (const std::exception& e) {
    std::cerr << "cib " << name << ": " << e.what() << "\n";
    return cib::cli::kExitNotConverged;
  }
  lcm::LCM& lcm = *bus;
  std::random_device rd;
  c.request_id = static_cast<int64_t>((static_cast<uint64_t>(rd()) << 31) ^ rd()) & 0x7fffffffffffLL;
  c.utime = cib::bus::EpochNowUs();
  c.client = "cib " + name;
  if (key) cib::bus::SignCommand(&c, *key);
  // While a session started by cibd runs, the session's own bus bridge answers every command too
  // ("a session is running: commands go to cibd"). Such an answer is kept only if cibd's does not
  // follow within a second.
  bool answered = false, stand_in = false;
  cib::command_result result;
  struct Handler {
    int64_t id;
    bool* answered;
    bool* stand_in;
    cib::command_result* result;
    void On(const lcm::ReceiveBuffer*, const std::string&, const cib::command_result* r) {
      if (r->request_id != id || *answered) return;
      const bool from_session = r->message.find("commands go to cibd") != std::string::npos;
      if (from_session) {
        if (!*stand_in) *result = *r;
        *stand_in = true;
        return;
      }
      *result = *r;
      *answered = true;
    }
  } handler{c.request_id, &answered, &stand_in, &result};
  lcm.subscribe(cib::bus::kCommandResultChannel, &Handler::On, &handler);
  if (lcm.publish(cib::bus::kCommandChannel, &c) != 0) {
    std::cerr << "cib " << name << ": cannot publish on " << url << "\n";
    return cib::cli::kExitNotConverged;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(o.timeout_s * 1000));
  auto stand_in_since = std::chrono::steady_clock::time_point::max();
  while (!answered) {
    const auto now = std::chrono::steady_clock::now();
    if (stand_in && stand_in_since == std::chrono::steady_clock::time_point::max()) stand_in_since = now;
    if (stand_in && now - stand_in_since > std::chrono::seconds(1)) {
      answered = true;  // only the session answered: take its refusal
      break;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now);
    if (left.count() <= 0) break;
    lcm.handleTimeout(static_cast<int>(std::min<int64_t>(left.count(), 100)));
  }
  if (!answered && stand_in) answered = true;
  if (!answered) {
    std::cerr << "cib " << name << ": no answer from cibd on " << url << " within " << o.timeout_s
              << " s (is cibd running?)\n";
    return cib::cli::kExitNotConverged;
  }
  if (result.status == CIB_OK) {
    std::cout << result.message << "\n";
    return cib::cli::kExitOk;
  }
  std::cerr << "cib " << name << ": " << (result.field.empty() ? "" : result.field + ": ") << result.message << " ("
            << cib_code_name(result.status) << ")\n";
  // A field out of range (the bus's range checks name it) is invalid input; a refusal by state is not.
  const bool bad_input = result.status == CIB_ERR_BAD_ARGUMENT || result.status == CIB_ERR_UNKNOWN_TYPE ||
                         result.status == CIB_ERR_NOT_AUTHORIZED;
  return bad_input ? cib::cli::kExitInvalidInput : cib::cli::kExitNotConverged;
}

void AddCommon(CLI::App* cmd, ClientOptions* o) {
  cmd->add_option("--url", o->url, "LCM URL of cibd's bus (default: --config's [bus] url, else " +
                                       std::string(cib::bus::kDefaultUrl) + ")");
  cmd->add_option("--config", o->config, "the station's station.toml: its [bus] url and key_file");
  cmd->add_option("--timeout", o->timeout_s, "seconds to wait for cibd's answer")->check(CLI::PositiveNumber);
}

cib::station_command Blank(int8_t action) {
  cib::station_command c{};
  c.action = action;
  c.mask = -1;
  return c;
}

cib::cli::CommandRegistrar reg_home("home", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("home", "home the station's axis (through cibd)");
  auto o = std::make_shared<ClientOptions>();
  AddCommon(cmd, o.get());
  return [=]() -> int { return Ask("home", *o, Blank(cib::station_command::HOME)); };
});

cib::cli::CommandRegistrar reg_jog("jog", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("jog", "move the bar to an angle, or by an angle with --relative (through cibd)");
  auto o = std::make_shared<ClientOptions>();
  auto angle = std::make_shared<double>(0.0);
  auto relative = std::make_shared<bool>(false);
  AddCommon(cmd, o.get());
  cmd->add_option("angle", *angle, "target angle of the bar (degrees)")->required();
  cmd->add_flag("--relative", *relative, "the angle is a distance from the current position");
  return [=]() -> int {
    cib::station_command c = Blank(cib::station_command::JOG);
    c.angle_deg = *angle;
    c.relative = *relative ? 1 : 0;
    return Ask("jog", *o, c);
  };
});

cib::cli::CommandRegistrar reg_status("status", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("status", "one line of the station's state (from cibd)");
  auto o = std::make_shared<ClientOptions>();
  AddCommon(cmd, o.get());
  return [=]() -> int { return Ask("status", *o, Blank(cib::station_command::STATUS)); };
});

// Pause, continue and abort a running session (started by cibd's RUN_BLOCK, or by `cib run`).
void SessionClient(const char* name, const char* help, int8_t action) {
  cib::cli::CommandRegistrar(name, [=](CLI::App& app) {
    auto* cmd = app.add_subcommand(name, help);
    auto o = std::make_shared<ClientOptions>();
    AddCommon(cmd, o.get());
    return [=]() -> int { return Ask(name, *o, Blank(action)); };
  });
}

const bool session_clients = [] {
  SessionClient("pause", "pause the running session after its current stop", cib::station_command::PAUSE);
  SessionClient("continue", "continue a paused session", cib::station_command::RESUME);
  SessionClient("abort", "stop the running session in a controlled way; `cib resume SESSION` continues it later",
                cib::station_command::ABORT);
  return true;
}();

cib::cli::CommandRegistrar reg_stop("stop", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("stop",
                                 "stop the motion (controlled; a running session is aborted, resumable), or --estop");
  auto o = std::make_shared<ClientOptions>();
  auto estop = std::make_shared<bool>(false);
  AddCommon(cmd, o.get());
  cmd->add_flag("--estop", *estop, "emergency stop: motor disabled at once, fault latched");
  return [=]() -> int {
    return Ask("stop", *o, Blank(*estop ? cib::station_command::ESTOP : cib::station_command::STOP));
  };
});

}  // namespace
