#include "drive_model.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "station/session_store.h"  // WriteFileAtomic

namespace cib::station {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr const char* kFormat = "cib-drive-model/1";

double Field(const json& j, const char* name, const std::string& where) {
  if (!j.contains(name) || !j[name].is_number()) throw DriveModelError(where + "." + name + ": must be a number");
  const double v = j[name].get<double>();
  if (!std::isfinite(v)) throw DriveModelError(where + "." + name + ": must be finite");
  return v;
}

}  // namespace

double DriveHarmonic::AmplitudeDeg() const { return std::hypot(cos_deg, sin_deg); }
double DriveHarmonic::PhaseDeg() const { return std::atan2(cos_deg, sin_deg) * 180.0 / kPi; }

double DriveModel::PeriodicDeg(int64_t position) const {
  const double m = drive.microsteps_per_rev;
  const double u = static_cast<double>(position % drive.microsteps_per_rev) / m;
  double e = 0;
  for (const DriveHarmonic& h : harmonics) {
    const double a = 2.0 * kPi * h.k * u;
    e += h.cos_deg * std::cos(a) + h.sin_deg * std::sin(a);
  }
  return e;
}

double DriveModel::ErrorDeg(int64_t position) const { return scale * drive.Degrees(position) + PeriodicDeg(position); }

double DriveModel::AngleDeg(int64_t position, int64_t datum) const {
  return drive.Degrees(position) - drive.Degrees(datum) + ErrorDeg(position) - ErrorDeg(datum);
}

int32_t DriveModel::TargetFor(double angle_deg, int64_t datum) const {
  // theta(p) = deg(p) + (small, slowly varying error): a few fixed-point steps converge, then the
  // nearest of the neighbouring microsteps.
  int64_t p = drive.Microsteps(angle_deg + drive.Degrees(datum));
  for (int i = 0; i < 8; ++i) {
    const int64_t q = drive.Microsteps(angle_deg + drive.Degrees(datum) - (ErrorDeg(p) - ErrorDeg(datum)));
    if (q == p) break;
    p = q;
  }
  int64_t best = p;
  for (int64_t q = p - 2; q <= p + 2; ++q)
    if (std::abs(AngleDeg(q, datum) - angle_deg) < std::abs(AngleDeg(best, datum) - angle_deg)) best = q;
  return static_cast<int32_t>(best);
}

json DriveModel::ToJson() const {
  json h = json::array();
  for (const DriveHarmonic& x : harmonics)
    h.push_back({{"k", x.k}, {"cos", x.cos_deg}, {"sin", x.sin_deg}, {"sigma_cos", x.sigma_cos_deg},
                 {"sigma_sin", x.sigma_sin_deg}, {"amplitude", x.AmplitudeDeg()}, {"phase", x.PhaseDeg()}});
  json off = json::array();
  for (const DriveBlockOffset& o : offsets)
    off.push_back({{"session", o.session}, {"block", o.block}, {"value", o.value_deg}, {"sigma", o.sigma_deg}});
  json backlash = backlash_estimated ? json{{"value", backlash_deg}, {"sigma", sigma_backlash_deg}} : json(nullptr);
  return {{"format", kFormat},
          {"device_id", DeviceIdText(device_id)},
          {"microsteps_per_rev", drive.microsteps_per_rev},
          {"gear_ratio", drive.gear_ratio},
          {"learned", learned_utc},
          {"sessions", sessions},
          {"units", "degrees of the bar; scale dimensionless; the worm's phase from home"},
          {"scale", {{"value", scale}, {"sigma", sigma_scale}}},
          {"harmonics", h},
          {"backlash", backlash},
          {"sigma", sigma_deg},
          {"rms_before", rms_before_deg},
          {"rms_after", rms_after_deg},
          {"mean_alpha_sigma", mean_alpha_sigma_deg},
          {"sigma0", sigma0},
          {"observations", observations},
          {"unknowns", unknowns},
          {"block_offsets", off},
          {"correlation", {{"names", parameter_names}, {"matrix", correlation}}}};
}

DriveModel DriveModel::FromJson(const json& doc, const std::string& origin) {
  if (!doc.is_object() || doc.value("format", "") != kFormat)
    throw DriveModelError(origin + ": format: must be \"" + kFormat + "\"");
  DriveModel m;
  const std::string id = doc.value("device_id", "");
  char* end = nullptr;
  m.device_id = static_cast<int64_t>(std::strtoull(id.c_str(), &end, 16));
  if (id.empty() || (end && *end)) throw DriveModelError(origin + ": device_id: must be a hex number (got \"" + id + "\")");
  m.drive.microsteps_per_rev = static_cast<int32_t>(Field(doc, "microsteps_per_rev", origin));
  m.drive.gear_ratio = static_cast<int32_t>(Field(doc, "gear_ratio", origin));
  if (m.drive.microsteps_per_rev < 1 || m.drive.gear_ratio < 1)
    throw DriveModelError(origin + ": microsteps_per_rev, gear_ratio: must be positive");
  m.learned_utc = doc.value("learned", "");
  if (doc.contains("sessions") && doc["sessions"].is_array())
    for (const json& s : doc["sessions"]) m.sessions.push_back(s.is_string() ? s.get<std::string>() : s.dump());
  if (!doc.contains("scale") || !doc["scale"].is_object()) throw DriveModelError(origin + ": scale: must be an object");
  m.scale = Field(doc["scale"], "value", origin + ".scale");
  m.sigma_scale = Field(doc["scale"], "sigma", origin + ".scale");
  if (!doc.contains("harmonics") || !doc["harmonics"].is_array())
    throw DriveModelError(origin + ": harmonics: must be an array");
  for (size_t i = 0; i < doc["harmonics"].size(); ++i) {
    const json& x = doc["harmonics"][i];
    const std::string where = origin + ": harmonics[" + std::to_string(i) + "]";
    DriveHarmonic h;
    h.k = static_cast<int>(Field(x, "k", where));
    if (h.k < 1) throw DriveModelError(where + ".k: must be >= 1");
    h.cos_deg = Field(x, "cos", where);
    h.sin_deg = Field(x, "sin", where);
    h.sigma_cos_deg = Field(x, "sigma_cos", where);
    h.sigma_sin_deg = Field(x, "sigma_sin", where);
    m.harmonics.push_back(h);
  }
  if (doc.contains("backlash") && doc["backlash"].is_object()) {
    m.backlash_estimated = true;
    m.backlash_deg = Field(doc["backlash"], "value", origin + ".backlash");
    m.sigma_backlash_deg = Field(doc["backlash"], "sigma", origin + ".backlash");
  }
  m.sigma_deg = Field(doc, "sigma", origin);
  if (!(m.sigma_deg > 0)) throw DriveModelError(origin + ": sigma: must be > 0 (the alpha priors' sigma)");
  m.rms_before_deg = doc.value("rms_before", 0.0);
  m.rms_after_deg = doc.value("rms_after", 0.0);
  m.mean_alpha_sigma_deg = doc.value("mean_alpha_sigma", 0.0);
  m.sigma0 = doc.value("sigma0", 0.0);
  m.observations = doc.value("observations", 0);
  m.unknowns = doc.value("unknowns", 0);
  for (const json& o : doc.value("block_offsets", json::array()))
    m.offsets.push_back({o.value("session", ""), o.value("block", ""), o.value("value", 0.0), o.value("sigma", 0.0)});
  if (doc.contains("correlation") && doc["correlation"].is_object()) {
    m.parameter_names = doc["correlation"].value("names", std::vector<std::string>{});
    m.correlation = doc["correlation"].value("matrix", std::vector<std::vector<double>>{});
  }
  return m;
}

std::string DeviceIdText(int64_t device_id) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%016" PRIx64, static_cast<uint64_t>(device_id));
  return buf;
}

std::string DriveModelPath(const std::string& dir, int64_t device_id) {
  return (fs::path(dir) / (DeviceIdText(device_id).substr(2) + ".json")).string();
}

std::optional<DriveModel> LoadDriveModel(const std::string& dir, int64_t device_id) {
  const std::string path = DriveModelPath(dir, device_id);
  std::ifstream f(path);
  if (!f) return std::nullopt;
  std::stringstream ss;
  ss << f.rdbuf();
  json doc;
  try {
    doc = json::parse(ss.str());
  } catch (const json::parse_error& e) {
    throw DriveModelError(path + ": not JSON: " + e.what());
  }
  DriveModel m = DriveModel::FromJson(doc, path);
  if (m.device_id != device_id)
    throw DriveModelError(path + ": device_id: " + DeviceIdText(m.device_id) + " in the file of " + DeviceIdText(device_id));
  return m;
}

std::string SaveDriveModel(const std::string& dir, const DriveModel& model) {
  fs::create_directories(dir);
  const std::string path = DriveModelPath(dir, model.device_id);
  WriteFileAtomic(path, model.ToJson().dump(1) + "\n");
  return path;
}

}  // namespace cib::station
