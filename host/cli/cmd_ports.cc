// `cib ports [--config station.toml] [--vid V --pid P --serial S --port PATH]`: the serial ports of
// this machine with their USB facts, read from sysfs without opening any (link/port_list.h), and
// which one the station would use with this configuration (link/open_port.h's ChooseStationPort,
// the same choice cibd and `cib run` make). Exit 0 when a station port is chosen, 1 when none or
// several match (the line says why), 2 for a bad config. Then the cameras libgphoto2 and Aravis see,
// each with the [camera] source that names it (`--no-cameras` skips them: GigE discovery takes about
// a second); the cameras do not change the exit code.
#include <iostream>

#include "capture/aravis_source.h"
#include "capture/gphoto2_session.h"
#include "commands.h"
#include "link/open_port.h"
#include "link/port_list.h"
#include "station/station_config.h"

namespace {

// The cameras beside the serial ports: what to write in [camera] source for each.
void ListCameras(bool with_fake) {
  const auto tethered = cib::capture::DetectGphoto2Cameras();
  const auto genicam = cib::capture::ListAravisCameras(with_fake);
  if (tethered.empty() && genicam.empty()) {
    std::cout << "cameras: none (no camera libgphoto2 or Aravis sees: is it on, in PC/PTP mode, its cable in, "
                 "and not held by the desktop's file manager?)\n";
    return;
  }
  std::cout << "cameras ([camera] source):\n";
  for (const auto& c : tethered) std::cout << "  gphoto2:" << c.port << "  " << c.model << " (or \"gphoto2:" << c.model << "\")\n";
  for (const auto& c : genicam) {
    std::cout << "  aravis:" << c.id << "  " << c.vendor << " " << c.model << ", " << c.protocol;
    if (!c.serial.empty()) std::cout << ", serial " << c.serial;
    if (!c.address.empty()) std::cout << ", " << c.address;
    std::cout << "\n";
  }
}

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
  auto no_cameras = std::make_shared<bool>(false);
  auto aravis_fake = std::make_shared<bool>(false);
  cmd->add_flag("--no-cameras", *no_cameras, "list the serial ports only (GigE camera discovery takes about a second)");
  cmd->add_flag("--aravis-fake", *aravis_fake, "also list Aravis's in-process fake camera (tests)");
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
    if (!chosen.empty()) std::cout << "station: " << chosen << "\n";
    else std::cout << "station: none: " << why << "\n";
    if (!*no_cameras) ListCameras(*aravis_fake);
    return chosen.empty() ? cib::cli::kExitNotConverged : cib::cli::kExitOk;
  };
});

}  // namespace
