// Station configuration from TOML (toml++). Every key is optional (the defaults of StationConfig
// apply) but every key given must be known and valid: a misspelt key is an error, because a field
// station silently running with a default it was told to override is worse than a refusal.
#include "station_config.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <cstdio>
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

  // A number in lo .. hi, or the word "auto"; absent: the camera keeps its own.
  void Setting(const std::string& section, const std::string& name, double lo, double hi, capture::CameraSetting* out) {
    const toml::node* n = Find(section, name);
    if (!n) return;
    const std::string key = section + "." + name;
    if (auto s = n->value_exact<std::string>()) {
      if (*s != "auto") Fail(key, "must be a number in " + Fmt(lo) + " .. " + Fmt(hi) + " or \"auto\" (got \"" + *s + "\")");
      out->kind = capture::CameraSetting::Kind::kAuto;
      return;
    }
    double v = 0;
    Number(section, name, lo, hi, &v);
    out->kind = capture::CameraSetting::Kind::kValue;
    out->value = v;
  }

  void Bool(const std::string& section, const std::string& name, bool* out) {
    const toml::node* n = Find(section, name);
    if (!n) return;
    auto b = n->value_exact<bool>();
    if (!b) Fail(section + "." + name, "must be true or false");
    *out = *b;
  }

  // [trigger] mode: "cable" (the firmware's shutter line) or the host triggering the camera, "usb"
  // (a gphoto2: camera) or "software" (an aravis: camera); CheckStationConfig matches it to the source.
  void TriggerMode(const std::string& section, const std::string& name, bool* host) {
    std::string mode = "cable";
    String(section, name, &mode);
    if (mode != "cable" && mode != "usb" && mode != "software")
      Fail(section + "." + name, "must be \"cable\" (the firmware's shutter line), \"usb\" (the host triggers a gphoto2 camera) "
                                 "or \"software\" (the host triggers a GenICam camera) (got \"" + mode + "\")");
    *host = mode != "cable";
    mode_ = mode;
  }
  const std::string& trigger_mode() const { return mode_; }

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
  std::string mode_ = "cable";
  std::map<std::string, std::set<std::string>> used_;
};

// Writes the keys it is shown, each with its value, in the order shown, a [section] before the first
// key of each: a document ParseStationConfig reads back to the same configuration.
class Writer {
 public:
  void Number(const std::string& section, const std::string& name, double, double, const double* v) { Put(section, name, Fmt(*v)); }
  void Integer(const std::string& section, const std::string& name, int64_t, int64_t, const int* v) {
    Put(section, name, std::to_string(*v));
  }
  void Direction(const std::string& section, const std::string& name, const int* v) { Put(section, name, std::to_string(*v)); }
  void String(const std::string& section, const std::string& name, const std::string* v) { Put(section, name, Quote(*v)); }
  void Bool(const std::string& section, const std::string& name, const bool* v) { Put(section, name, *v ? "true" : "false"); }
  void TriggerMode(const std::string& section, const std::string& name, const bool* host) {
    Put(section, name, !*host ? "\"cable\"" : source_.rfind("aravis:", 0) == 0 ? "\"software\"" : "\"usb\"");
  }
  explicit Writer(std::string camera_source) : source_(std::move(camera_source)) {}
  void Setting(const std::string& section, const std::string& name, double, double, const capture::CameraSetting* v) {
    if (v->kind == capture::CameraSetting::Kind::kAuto) Put(section, name, "\"auto\"");
    else if (v->kind == capture::CameraSetting::Kind::kValue) Put(section, name, Fmt(v->value));
    // not given: the camera keeps its own setting, and the key stays out
  }
  void NumberList(const std::string& section, const std::string& name, const std::vector<double>* v) {
    if (v->empty()) return;  // equal spacing
    std::string list;
    for (double d : *v) list += (list.empty() ? "" : ", ") + Fmt(d);
    Put(section, name, "[" + list + "]");
  }
  std::string text() const { return out_.str(); }

 private:
  void Put(const std::string& section, const std::string& name, const std::string& value) {
    if (section != section_) out_ << (section_.empty() ? "" : "\n") << "[" << section << "]\n";
    section_ = section;
    out_ << name << " = " << value << "\n";
  }
  // The shortest text that reads back to the same double.
  static std::string Fmt(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
  }
  static std::string Quote(const std::string& s) {
    std::string q = "\"";
    for (unsigned char c : s) {
      if (c == '"' || c == '\\') q += '\\', q += static_cast<char>(c);
      else if (c < 0x20 || c == 0x7f) {
        char esc[8];
        std::snprintf(esc, sizeof esc, "\\u%04x", c);
        q += esc;
      } else {
        q += static_cast<char>(c);
      }
    }
    return q + "\"";
  }
  std::ostringstream out_;
  std::string section_;
  std::string source_;  // the host-trigger word depends on the camera
};

// Every key of station.toml with its range, in the order docs/station.md lists them: the one list
// that reading (Reader) and writing (Writer) go through. C is StationConfig or const StationConfig.
template <typename Fields, typename C>
void StationFields(Fields& f, C& c) {
  f.String("station", "port", &c.port);
  f.Integer("station", "usb_vid", -1, 0xFFFF, &c.usb_vid);
  f.Integer("station", "usb_pid", -1, 0xFFFF, &c.usb_pid);
  f.String("station", "usb_serial", &c.usb_serial);

  f.Integer("mechanics", "microsteps_per_rev", 1, 1 << 20, &c.drive.microsteps_per_rev);
  f.Integer("mechanics", "gear_ratio", 1, 10000, &c.drive.gear_ratio);
  f.Number("mechanics", "max_speed_deg_s", 1e-3, 3600.0, &c.max_speed_deg_s);
  f.Number("mechanics", "acceleration_deg_s2", 1e-3, 1e5, &c.acceleration_deg_s2);
  f.Number("mechanics", "jerk_deg_s3", 0.0, 1e7, &c.jerk_deg_s3);
  f.Number("mechanics", "step_pulse_us", 0.1, 1000.0, &c.step_pulse_us);
  f.Number("mechanics", "backlash_takeup_deg", 0.0, 30.0, &c.backlash_takeup_deg);
  f.Direction("mechanics", "approach_direction", &c.approach_direction);

  f.Direction("homing", "direction", &c.homing_direction);
  f.Number("homing", "fast_speed_deg_s", 1e-3, 3600.0, &c.homing_fast_deg_s);
  f.Number("homing", "slow_speed_deg_s", 1e-4, 3600.0, &c.homing_slow_deg_s);
  f.Number("homing", "backoff_deg", 0.0, 90.0, &c.homing_backoff_deg);
  f.Number("homing", "offset_deg", -360.0, 360.0, &c.home_offset_deg);
  f.Number("homing", "debounce_ms", 0.0, 1000.0, &c.home_debounce_ms);
  f.Number("homing", "lost_steps_threshold_deg", 0.0, 90.0, &c.lost_steps_threshold_deg);

  f.TriggerMode("trigger", "mode", &c.trigger_usb);
  f.Number("trigger", "pulse_ms", 0.01, 10000.0, &c.trigger_pulse_ms);
  f.Number("trigger", "focus_lead_ms", 0.0, 10000.0, &c.focus_lead_ms);
  f.Number("trigger", "min_interval_ms", 0.0, 600000.0, &c.min_trigger_interval_ms);
  f.Number("trigger", "settle_ms", 0.0, 600000.0, &c.settle_ms);
  f.Number("trigger", "exposure_timeout_ms", 0.0, 600000.0, &c.exposure_timeout_ms);
  f.Integer("trigger", "retries", 0, 10, &c.trigger_retries);

  f.Number("safety", "heartbeat_timeout_ms", 0.0, 600000.0, &c.heartbeat_timeout_ms);
  f.Number("safety", "motor_idle_timeout_s", 0.0, 86400.0, &c.motor_idle_timeout_s);

  f.String("camera", "source", &c.camera_source);
  f.String("camera", "scene", &c.scene);
  f.Number("camera", "frame_timeout_ms", 1.0, 600000.0, &c.frame_timeout_ms);
  f.Integer("camera", "max_reshoots", 0, 20, &c.max_reshoots);
  f.Bool("camera", "keep_on_card", &c.keep_on_card);
  f.Number("camera", "busy_timeout_s", 0.5, 3600.0, &c.busy_timeout_s);
  f.String("camera", "trigger_line", &c.trigger_line);
  f.Setting("camera", "exposure_us", 0.0, 3.6e9, &c.exposure_us);
  f.Setting("camera", "gain", -1000.0, 1000.0, &c.gain);

  f.Integer("blocks", "stops", 2, 3600, &c.stops_per_block);
  f.Integer("blocks", "count", 1, 2, &c.blocks);
  f.Direction("blocks", "direction", &c.block_direction);
  f.NumberList("blocks", "positions_deg", &c.positions_deg);

  f.String("output", "folder", &c.output_folder);
  f.String("bus", "url", &c.lcm_url);
  f.String("bus", "key_file", &c.bus_key_file);
  f.String("http", "listen", &c.http_listen);
  f.Integer("http", "max_viewers", 1, 1000, &c.http_max_viewers);
  f.String("http", "notify", &c.http_notify);

  f.String("drive", "models", &c.drive_models);
  f.Number("drive", "alpha_prior_deg", -1.0, 10.0, &c.alpha_prior_deg);
  f.Bool("drive", "correct_stops", &c.correct_stops);
}

// What no single key's range says.
void CheckStationConfig(const Reader& r, StationConfig& c) {
  if (c.port.empty()) r.Fail("station.port", "must be \"auto\" or a device path");
  if (c.port.rfind("/dev/ttyS", 0) == 0)
    r.Fail("station.port", "refusing " + c.port + ": on-board UARTs are consoles here, not the station");
  if (c.drive.MicrostepsPerBarRev() > INT32_MAX / 2)
    r.Fail("mechanics.gear_ratio", "microsteps_per_rev * gear_ratio must stay below 2^30 (positions are int32 microsteps)");
  if (c.homing_slow_deg_s > c.homing_fast_deg_s)
    r.Fail("homing.slow_speed_deg_s", "must not exceed homing.fast_speed_deg_s");
  {
    const std::string& s = c.camera_source;
    const bool gphoto2 = s.rfind("gphoto2:", 0) == 0, aravis = s.rfind("aravis:", 0) == 0;
    const bool ok = s == "synthetic" || gphoto2 || aravis || s.rfind("v4l2:", 0) == 0 || s.rfind("gstreamer:", 0) == 0 ||
                    s.rfind("files:", 0) == 0;
    if (!ok)
      r.Fail("camera.source", "must be \"synthetic\", \"gphoto2:\" (or gphoto2:MODEL, gphoto2:usb:BUS,DEV), \"aravis:\" (or "
                              "aravis:DEVICE-ID), \"v4l2:/dev/videoN\", \"gstreamer:PIPELINE\" or \"files:DIR\" (got \"" + s + "\")");
    capture::Gphoto2Spec spec;
    const std::string problem = gphoto2 ? capture::ParseGphoto2Spec(s, &spec) : "";
    if (!problem.empty()) r.Fail("camera.source", problem + " (got \"" + s + "\")");
    if (r.trigger_mode() == "usb" && !gphoto2)
      r.Fail("trigger.mode", "\"usb\" needs a gphoto2: camera ([camera] source)" +
                                 std::string(aravis ? "; an aravis: camera is triggered with \"software\"" : "") + " (got \"" + s + "\")");
    if (r.trigger_mode() == "software" && !aravis)
      r.Fail("trigger.mode", "\"software\" needs an aravis: camera ([camera] source)" +
                                 std::string(gphoto2 ? "; a gphoto2: camera is triggered with \"usb\"" : "") + " (got \"" + s + "\")");
  }
  if (c.trigger_line.empty()) r.Fail("camera.trigger_line", "must name the camera's trigger input (e.g. \"Line0\")");
  if (!c.positions_deg.empty()) {
    if (c.positions_deg.size() < 2) r.Fail("blocks.positions_deg", "needs at least 2 positions");
    c.stops_per_block = static_cast<int>(c.positions_deg.size());
    for (size_t i = 0; i < c.positions_deg.size(); ++i)
      if (!(c.positions_deg[i] >= 0.0 && c.positions_deg[i] < 360.0))
        r.Fail("blocks.positions_deg[" + std::to_string(i) + "]", "must be in 0 .. 360 (degrees)");
  }
  if (c.output_folder.empty()) r.Fail("output.folder", "must not be empty");
  if (!c.bus_key_file.empty() && c.bus_key_file[0] != '/' && c.bus_key_file.rfind("~/", 0) != 0)
    r.Fail("bus.key_file", "must be an absolute path or start with ~/ (a session's copy of station.toml lives "
                           "elsewhere; got \"" + c.bus_key_file + "\")");
  if (c.http_listen != "off") {
    const size_t colon = c.http_listen.rfind(':');
    const std::string port = colon == std::string::npos ? "" : c.http_listen.substr(colon + 1);
    const bool digits = !port.empty() && port.size() <= 5 && port.find_first_not_of("0123456789") == std::string::npos;
    if (colon == 0 || !digits || std::stoi(port) < 1 || std::stoi(port) > 65535)
      r.Fail("http.listen", "must be ADDRESS:PORT (e.g. \"127.0.0.1:8080\") or \"off\" (got \"" + c.http_listen + "\")");
  }
  if (c.drive_models.empty()) r.Fail("drive.models", "must not be empty");
  if (c.alpha_prior_deg < 0 && c.alpha_prior_deg != -1)
    r.Fail("drive.alpha_prior_deg", "must be -1 (the model's sigma), 0 (no priors) or a sigma in 0 .. 10 deg (got " +
                                        std::to_string(c.alpha_prior_deg) + ")");
}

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
  StationFields(r, c);
  CheckStationConfig(r, c);
  r.RejectUnknown();
  return c;
}

std::string StationConfigToml(const StationConfig& config) {
  Writer w(config.camera_source);
  StationFields(w, config);
  return w.text();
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
  StationConfig c = ParseStationConfig(ss.str(), path);
  c.config_dir = std::filesystem::absolute(path).parent_path().string();
  return c;
}

std::string DriveModelsDir(const StationConfig& config) {
  const std::filesystem::path p(config.drive_models);
  if (p.is_absolute()) return p.string();
  if (config.config_dir.empty()) return "";
  return (std::filesystem::path(config.config_dir) / p).string();
}

}  // namespace cib::station
