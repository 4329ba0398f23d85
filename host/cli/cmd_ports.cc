// `cib ports [--config station.toml] [--vid V --pid P --serial S --port PATH]`: the serial ports of
// this machine with their USB facts, read from sysfs without opening any (link/port_list.h), and
// which one the station would use with this configuration (link/open_port.h's ChooseStationPort,
// the same choice cibd and `cib run` make). Exit 0 when a station port is chosen, 1 when none or
// several match (the line says why), 2 for a bad config.
#include <iostream>

#include "commands.h"
#include "link/open_port.h"
#include "link/port_list.h"
#include "station/station_config.h"

namespace {

cib::cli::CommandRegistrar reg("ports", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("ports", cib::cli::Summary("ports"));
  auto config = std::make_shared<std::string>();
  auto sel = std::make_shared<cib::link::PortSelector>();
  auto vid = std::make_shared<std::string>();
  auto pid = std::make_shared<std::string>();
  auto serial = std::make_shared<std::string>();
  auto port = std::make_shared<std::string>();
  cmd->add_option("--config", *config, "station.toml: its [station] port and USB ids choose the station");
  cmd->add_option("--vid", *vid, "USB vendor id to match (hex, overrides the config)");
  cmd->add_option("--pid", *pid, "USB product id to match (hex, overrides the config)");
  cmd->add_option("--serial", *serial, "USB serial number to match (overrides the config)");
  cmd->add_option("--port", *port, "explicit port path (overrides the config)");
  cmd->add_option("--sys-class-tty", sel->sys_class_tty, "where the tty facts are read (tests)");
  cmd->add_option("--dev-dir", sel->dev_dir, "where the device nodes are (tests)");
  return [=]() -> int {
    cib::link::PortSelector s = *sel;
    try {
      if (!config->empty()) {
        const cib::station::StationConfig c = cib::station::LoadStationConfig(*config);
        s.path = c.port;
        s.usb_vid = c.usb_vid;
        s.usb_pid = c.usb_pid;
        s.serial = c.usb_serial;
      }
      auto hex = [](const std::string& v, const char* field) {
        try {
          size_t used = 0;
          const int x = std::stoi(v, &used, 16);
          if (used != v.size() || x < 0 || x > 0xffff) throw std::invalid_argument(v);
          return x;
        } catch (const std::exception&) {
          throw cib::station::ConfigError(field, std::string(field) + ": must be a hex number 0..ffff (got " + v + ")");
        }
      };
      if (!vid->empty()) s.usb_vid = hex(*vid, "--vid");
      if (!pid->empty()) s.usb_pid = hex(*pid, "--pid");
      if (!serial->empty()) s.serial = *serial;
      if (!port->empty()) s.path = *port;
    } catch (const cib::station::ConfigError& e) {
      std::cerr << "cib ports: " << e.what() << "\n";
      return cib::cli::kExitInvalidInput;
    }
    std::string chosen, why;
    try {
      chosen = cib::link::ChooseStationPort(s);
    } catch (const std::exception& e) {
      why = e.what();
    }
    const auto ports = cib::link::ListPorts(s.sys_class_tty, s.dev_dir);
    if (ports.empty()) std::cout << "no serial ports with a device behind them\n";
    for (const cib::link::PortInfo& p : ports) {
      std::cout << (p.path == chosen ? "* " : "  ") << p.path << "  "
                << (p.usb ? cib::link::Describe(p) : "(no USB: " + p.description + ")") << "\n";
    }
    if (!chosen.empty()) {
      std::cout << "station: " << chosen << "\n";
      return cib::cli::kExitOk;
    }
    std::cout << "station: none: " << why << "\n";
    return cib::cli::kExitNotConverged;
  };
});

}  // namespace
