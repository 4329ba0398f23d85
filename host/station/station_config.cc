// Station configuration from TOML (toml++). Every key is optional (the defaults of StationConfig
// apply) but every key given must be known and valid: a misspelt key is an error, because a field
// station silently running with a default it was told to override is worse than a refusal.
#include "station_config.h"

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "capture/gphoto2_spec.h"

namespace cib::station {
namespace {

class Reader {
 public:
  Reader(const toml::table& root, std::string origin) : root_(root), origin_(std::move(origin)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw ConfigError(key, origin_ + ": " + key + ": " + what);
  }

  const toml::node* Find(const std::string& section, const std::string& name) {
    used_[section].insert(name);
    const toml::node* s = root_.get(section);
    if (!s) return nullptr;
    if (!s->is_table()) Fail(section, "must be a table ([" + section + "])");
    return s->as_table()->get(name);
  }

  void Number(const std::string& section, const std::string& name, double lo, double hi, double* out) {
    const toml::node* n = Find(section, name);
    if (!n) return;
    const std::string key = section + "." + name;
    double v;
    if (auto i = n->value_exact<int64_t>()) v = static_cast<double>(*i);
    else if (auto d = n->value_exact<double>()) v = *d;
    else Fail(key, "must be a number");
    if (!std::isfinite(v) || v < lo || v > hi) Fail(key, "must be in " + Fmt(lo) + " .. " + Fmt(hi) + " (got " + Fmt(v) + ")");
    *out = v;
  }

  void Integer(const std::string& section, const std::string& name, int64_t lo, int64_t hi, int* out) {
    const toml::node* n = Find(section, name);
    if (!n) return;
    const std::string key = section + "." + name;
    auto i = n->value_exact<int64_t>();
    if (!i) Fail(key, "must be an integer");
    if (*i < lo || *i > hi) Fail(key, "must be an integer in " + std::to_string(lo) + " .. " + std::to_string(hi) + " (got " + std::to_string(*i) + ")");
    *out = static_cast<int>(*i);
  }

  void Direction(const std::string& section, const std::string& name, int* out) {
    int v = *out;
    Integer(section, name, -1, 1, &v);
    if (v == 0) Fail(section + "." + name, "must be +1 or -1 (got 0)");
    *out = v;
  }

  void Bool(const std::string& section, const std::string& name, bool* out) {
    const toml::node* n = Find(section, name);
    if (!n) return;
    auto b = n->value_exact<bool>();
    if (!b) Fail(section + "." + name, "must be true or false");
    *out = *b;
  }

  void String(const std::string& section, const std::string& name, std::string* out) {
    const toml::node* n = Find(section, name);
    if (!n) return;
    auto s = n->value_exact<std::string>();
    if (!s) Fail(section + "." + name, "must be a string");
    *out = *s;
  }

  void NumberList(const std::string& section, const std::string& name, std::vector<double>* out) {
    const toml::node* n = Find(section, name);
    if (!n) return;
    const std::string key = section + "." + name;
    const toml::array* a = n->as_array();
    if (!a) Fail(key, "must be an array of numbers");
    out->clear();
    for (size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      if (auto v = e.value<double>()) out->push_back(*v);
      else Fail(key + "[" + std::to_string(i) + "]", "must be a number");
    }
  }

  // Every key in the document must have been asked for.
  void RejectUnknown() const {
    for (const auto& [section, node] : root_) {
      const std::string s(section.str());
      auto it = used_.find(s);
      if (it == used_.end()) Fail(s, "unknown section");
      if (!node.is_table()) Fail(s, "must be a table ([" + s + "])");
      for (const auto& [name, value] : *node.as_table()) {
        (void)value;
        if (!it->second.count(std::string(name.str()))) Fail(s + "." + std::string(name.str()), "unknown key");
      }
    }
  }

 private:
  static std::string Fmt(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  }

  const toml::table& root_;
  std::string origin_;
  std::map<std::string, std::set<std::string>> used_;
};

}  // namespace

StationConfig ParseStationConfig(const std::string& toml_text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw ConfigError("", origin + ":" + std::to_string(where.line) + ":" + std::to_string(where.column) + ": " +
                              std::string(e.description()));
  }
  StationConfig c;
  Reader r(root, origin);

  r.String("station", "port", &c.port);
  r.Integer("station", "usb_vid", -1, 0xFFFF, &c.usb_vid);
  r.Integer("station", "usb_pid", -1, 0xFFFF, &c.usb_pid);
  r.String("station", "usb_serial", &c.usb_serial);
  if (c.port.empty()) r.Fail("station.port", "must be \"auto\" or a device path");
  if (c.port.rfind("/dev/ttyS", 0) == 0)
    r.Fail("station.port", "refusing " + c.port + ": on-board UARTs are consoles here, not the station");

  r.Integer("mechanics", "microsteps_per_rev", 1, 1 << 20, &c.drive.microsteps_per_rev);
  r.Integer("mechanics", "gear_ratio", 1, 10000, &c.drive.gear_ratio);
  if (c.drive.MicrostepsPerBarRev() > INT32_MAX / 2)
    r.Fail("mechanics.gear_ratio", "microsteps_per_rev * gear_ratio must stay below 2^30 (positions are int32 microsteps)");
  r.Number("mechanics", "max_speed_deg_s", 1e-3, 3600.0, &c.max_speed_deg_s);
  r.Number("mechanics", "acceleration_deg_s2", 1e-3, 1e5, &c.acceleration_deg_s2);
  r.Number("mechanics", "jerk_deg_s3", 0.0, 1e7, &c.jerk_deg_s3);
  r.Number("mechanics", "step_pulse_us", 0.1, 1000.0, &c.step_pulse_us);
  r.Number("mechanics", "backlash_takeup_deg", 0.0, 30.0, &c.backlash_takeup_deg);
  r.Direction("mechanics", "approach_direction", &c.approach_direction);

  r.Direction("homing", "direction", &c.homing_direction);
  r.Number("homing", "fast_speed_deg_s", 1e-3, 3600.0, &c.homing_fast_deg_s);
  r.Number("homing", "slow_speed_deg_s", 1e-4, 3600.0, &c.homing_slow_deg_s);
  r.Number("homing", "backoff_deg", 0.0, 90.0, &c.homing_backoff_deg);
  r.Number("homing", "offset_deg", -360.0, 360.0, &c.home_offset_deg);
  r.Number("homing", "debounce_ms", 0.0, 1000.0, &c.home_debounce_ms);
  r.Number("homing", "lost_steps_threshold_deg", 0.0, 90.0, &c.lost_steps_threshold_deg);
  if (c.homing_slow_deg_s > c.homing_fast_deg_s)
    r.Fail("homing.slow_speed_deg_s", "must not exceed homing.fast_speed_deg_s");

  std::string mode = "cable";
  r.String("trigger", "mode", &mode);
  if (mode != "cable" && mode != "usb")
    r.Fail("trigger.mode", "must be \"cable\" (the firmware's shutter line) or \"usb\" (the host triggers a gphoto2 camera) (got \"" + mode + "\")");
  c.trigger_usb = mode == "usb";
  r.Number("trigger", "pulse_ms", 0.01, 10000.0, &c.trigger_pulse_ms);
  r.Number("trigger", "focus_lead_ms", 0.0, 10000.0, &c.focus_lead_ms);
  r.Number("trigger", "min_interval_ms", 0.0, 600000.0, &c.min_trigger_interval_ms);
  r.Number("trigger", "settle_ms", 0.0, 600000.0, &c.settle_ms);
  r.Number("trigger", "exposure_timeout_ms", 0.0, 600000.0, &c.exposure_timeout_ms);
  r.Integer("trigger", "retries", 0, 10, &c.trigger_retries);

  r.Number("safety", "heartbeat_timeout_ms", 0.0, 600000.0, &c.heartbeat_timeout_ms);
  r.Number("safety", "motor_idle_timeout_s", 0.0, 86400.0, &c.motor_idle_timeout_s);

  r.String("camera", "source", &c.camera_source);
  r.String("camera", "scene", &c.scene);
  r.Number("camera", "frame_timeout_ms", 1.0, 600000.0, &c.frame_timeout_ms);
  r.Integer("camera", "max_reshoots", 0, 20, &c.max_reshoots);
  r.Bool("camera", "keep_on_card", &c.keep_on_card);
  r.Number("camera", "busy_timeout_s", 0.5, 3600.0, &c.busy_timeout_s);
  {
    const std::string& s = c.camera_source;
    const bool gphoto2 = s.rfind("gphoto2:", 0) == 0;
    const bool ok = s == "synthetic" || gphoto2 || s.rfind("v4l2:", 0) == 0 || s.rfind("gstreamer:", 0) == 0 ||
                    s.rfind("files:", 0) == 0;
    if (!ok)
      r.Fail("camera.source", "must be \"synthetic\", \"gphoto2:\" (or gphoto2:MODEL, gphoto2:usb:BUS,DEV), "
                              "\"v4l2:/dev/videoN\", \"gstreamer:PIPELINE\" or \"files:DIR\" (got \"" + s + "\")");
    capture::Gphoto2Spec spec;
    const std::string problem = gphoto2 ? capture::ParseGphoto2Spec(s, &spec) : "";
    if (!problem.empty()) r.Fail("camera.source", problem + " (got \"" + s + "\")");
    if (c.trigger_usb && !gphoto2)
      r.Fail("trigger.mode", "\"usb\" needs a gphoto2: camera ([camera] source), the only kind the host can trigger (got \"" + s + "\")");
  }

  r.Integer("blocks", "stops", 2, 3600, &c.stops_per_block);
  r.Integer("blocks", "count", 1, 2, &c.blocks);
  r.Direction("blocks", "direction", &c.block_direction);
  r.NumberList("blocks", "positions_deg", &c.positions_deg);
  if (!c.positions_deg.empty()) {
    if (c.positions_deg.size() < 2) r.Fail("blocks.positions_deg", "needs at least 2 positions");
    c.stops_per_block = static_cast<int>(c.positions_deg.size());
    for (size_t i = 0; i < c.positions_deg.size(); ++i)
      if (!(c.positions_deg[i] >= 0.0 && c.positions_deg[i] < 360.0))
        r.Fail("blocks.positions_deg[" + std::to_string(i) + "]", "must be in 0 .. 360 (degrees)");
  }

  r.String("output", "folder", &c.output_folder);
  if (c.output_folder.empty()) r.Fail("output.folder", "must not be empty");
  r.String("bus", "url", &c.lcm_url);
  r.String("bus", "key_file", &c.bus_key_file);
  if (!c.bus_key_file.empty() && c.bus_key_file[0] != '/' && c.bus_key_file.rfind("~/", 0) != 0)
    r.Fail("bus.key_file", "must be an absolute path or start with ~/ (a session's copy of station.toml lives "
                           "elsewhere; got \"" + c.bus_key_file + "\")");

  r.RejectUnknown();
  return c;
}

bus::BusKey LoadStationKey(const StationConfig& config) {
  try {
    return bus::LoadOrCreateBusKey(config.bus_key_file);
  } catch (const bus::BusKeyError& e) {
    throw ConfigError("bus.key_file", e.what());
  }
}

StationConfig LoadStationConfig(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ConfigError("", path + ": cannot read the station configuration");
  std::stringstream ss;
  ss << f.rdbuf();
  return ParseStationConfig(ss.str(), path);
}

}  // namespace cib::station
