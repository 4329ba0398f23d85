#include "camera_facts.h"

#include <cmath>
#include <sstream>

namespace cib::capture {
namespace {

using json = nlohmann::json;

std::string FmtMm(double mm) {
  std::ostringstream o;
  o << std::round(mm * 10.0) / 10.0 << " mm";
  return o.str();
}

void Put(json& j, const char* key, const std::string& v) {
  if (!v.empty()) j[key] = v;
}
void Put(json& j, const char* key, const std::optional<double>& v) {
  if (v && std::isfinite(*v)) j[key] = *v;
}
void Get(const json& j, const char* key, std::string* v) {
  auto it = j.find(key);
  if (it != j.end() && it->is_string()) *v = it->get<std::string>();
}
void Get(const json& j, const char* key, std::optional<double>* v) {
  auto it = j.find(key);
  if (it != j.end() && it->is_number()) *v = it->get<double>();
}

}  // namespace

bool CameraFacts::empty() const {
  return make.empty() && model.empty() && serial.empty() && lens.empty() && !focal_length_mm && !exposure_s &&
         !f_number && !iso && !gain && time.empty();
}

json CameraFactsToJson(const CameraFacts& f) {
  json j = json::object();
  Put(j, "make", f.make);
  Put(j, "model", f.model);
  Put(j, "serial", f.serial);
  Put(j, "lens", f.lens);
  Put(j, "focal_length_mm", f.focal_length_mm);
  Put(j, "exposure_s", f.exposure_s);
  Put(j, "f_number", f.f_number);
  Put(j, "iso", f.iso);
  Put(j, "gain", f.gain);
  Put(j, "time", f.time);
  Put(j, "source", f.source);
  return j;
}

CameraFacts CameraFactsFromJson(const json& j) {
  CameraFacts f;
  if (!j.is_object()) return f;
  Get(j, "make", &f.make);
  Get(j, "model", &f.model);
  Get(j, "serial", &f.serial);
  Get(j, "lens", &f.lens);
  Get(j, "focal_length_mm", &f.focal_length_mm);
  Get(j, "exposure_s", &f.exposure_s);
  Get(j, "f_number", &f.f_number);
  Get(j, "iso", &f.iso);
  Get(j, "gain", &f.gain);
  Get(j, "time", &f.time);
  Get(j, "source", &f.source);
  return f;
}

std::string CalibrationKey::Text() const {
  std::string t = "body " + (serial.empty() ? std::string("(no serial)") : serial);
  t += ", lens " + (lens.empty() ? std::string("(not said)") : lens);
  t += ", " + (focal_length_mm > 0 ? FmtMm(focal_length_mm) : std::string("focal length not said"));
  return t;
}

bool CalibrationKey::operator==(const CalibrationKey& o) const {
  return serial == o.serial && lens == o.lens && std::round(focal_length_mm * 10) == std::round(o.focal_length_mm * 10);
}

CalibrationKey KeyOf(const CameraFacts& f) {
  CalibrationKey k;
  k.serial = f.serial.empty() ? std::string() : (f.model.empty() ? f.serial : f.model + " " + f.serial);
  k.lens = f.lens;
  k.focal_length_mm = f.focal_length_mm.value_or(0.0);
  return k;
}

std::string CameraChange::Text() const {
  std::string what;
  if (before.serial != after.serial) what = "the body";
  else if (before.lens != after.lens) what = "the lens";
  else what = "the focal length";
  return "camera changed at " + image + ": " + what + " (" + before.Text() + " -> " + after.Text() +
         "): the calibration no longer holds from there on";
}

std::vector<CameraChange> CameraChanges(const std::vector<std::pair<std::string, json>>& frames) {
  std::vector<CameraChange> changes;
  std::optional<CalibrationKey> last;
  for (const auto& [image, metadata] : frames) {
    if (!metadata.is_object() || !metadata.contains("camera")) continue;
    const CalibrationKey k = KeyOf(CameraFactsFromJson(metadata.at("camera")));
    if (last && k != *last) changes.push_back({image, *last, k});
    last = k;
  }
  return changes;
}

}  // namespace cib::capture
