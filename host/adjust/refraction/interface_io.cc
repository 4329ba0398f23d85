// Reading and writing the spec's `interface` object.
#include "interface_io.h"

#include <stdexcept>

namespace cib::adjust::refraction {
namespace {

using nlohmann::json;

[[noreturn]] void Fail(const std::string& field, const std::string& problem) {
  throw std::invalid_argument("interface." + field + ": " + problem);
}

double Number(const json& j, const std::string& key, const std::string& field) {
  if (!j.contains(key)) Fail(field, "missing");
  if (!j.at(key).is_number()) Fail(field, "must be a number");
  return j.at(key).get<double>();
}

Eigen::Vector3d Vector(const json& j, const std::string& key) {
  if (!j.contains(key)) Fail(key, "missing");
  const json& v = j.at(key);
  if (!v.is_array() || v.size() != 3) Fail(key, "must be an array of 3 numbers");
  Eigen::Vector3d r;
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_number()) Fail(key, "must be an array of 3 numbers");
    r[i] = v[i].get<double>();
  }
  return r;
}

}  // namespace

InterfaceModel ParseInterface(const json& j, std::vector<std::string>* warnings) {
  InterfaceModel m;
  if (j.is_null()) return m;
  if (!j.is_object()) throw std::invalid_argument("interface: must be an object or null");
  if (!j.contains("type") || !j.at("type").is_string()) Fail("type", "missing (\"plane\" or \"wave\")");
  const std::string type = j.at("type").get<std::string>();
  if (type != "plane" && type != "wave") Fail("type", "unknown type \"" + type + "\" (\"plane\" or \"wave\")");
  const Eigen::Vector3d normal = Vector(j, "normal");
  const double offset = Number(j, "offset", "offset");
  const double n = j.contains("n") ? Number(j, "n", "n") : 1.333;
  std::vector<std::string> known = {"type", "normal", "offset", "n", "estimate"};
  if (type == "plane") {
    m.type = InterfaceType::kPlane;
    m.plane = PlaneSurface{normal, offset, n};
    ValidatePlane(&m.plane);
  } else if (type == "wave") {
    m.type = InterfaceType::kWave;
    known.insert(known.end(), {"direction", "waves", "per_image", "images", "amplitude_sigma"});
    m.wave.normal = normal;
    m.wave.offset_m = offset;
    m.wave.n = n;
    m.wave.direction = Vector(j, "direction");
    if (!j.contains("waves") || !j.at("waves").is_array()) Fail("waves", "missing (array of {k, a, b})");
    const json& waves = j.at("waves");
    if (waves.size() > static_cast<size_t>(kMaxWaves)) Fail("waves", "at most " + std::to_string(kMaxWaves) + " components");
    m.wave.count = static_cast<int>(waves.size());
    for (int i = 0; i < m.wave.count; ++i) {
      const std::string f = "waves[" + std::to_string(i) + "]";
      if (!waves[i].is_object()) Fail(f, "must be an object {k, a, b}");
      m.wave.waves[i] = {Number(waves[i], "k", f + ".k"), Number(waves[i], "a", f + ".a"), Number(waves[i], "b", f + ".b")};
    }
    if (j.contains("per_image")) {
      if (!j.at("per_image").is_boolean()) Fail("per_image", "must be true or false");
      m.per_image = j.at("per_image").get<bool>();
    }
    ValidateWave(&m.wave);
    if (j.contains("amplitude_sigma")) {
      m.amplitude_sigma_m = Number(j, "amplitude_sigma", "amplitude_sigma");
      if (!(m.amplitude_sigma_m >= 0.0)) Fail("amplitude_sigma", "must be >= 0 (0: hard constraint)");
    }
    if (j.contains("images")) {
      const json& ims = j.at("images");
      if (!ims.is_array()) Fail("images", "must be an array of {id, waves}");
      for (size_t i = 0; i < ims.size(); ++i) {
        const std::string f = "images[" + std::to_string(i) + "]";
        if (!ims[i].is_object() || !ims[i].contains("id") || !ims[i].at("id").is_string())
          Fail(f + ".id", "missing (the image's id)");
        if (!ims[i].contains("waves") || !ims[i].at("waves").is_array() ||
            ims[i].at("waves").size() != static_cast<size_t>(m.wave.count))
          Fail(f + ".waves", "must be an array of " + std::to_string(m.wave.count) + " {a, b} (one per wave)");
        ImageWaves iw;
        iw.id = ims[i].at("id").get<std::string>();
        for (int w = 0; w < m.wave.count; ++w) {
          const json& c = ims[i].at("waves")[w];
          const std::string fw = f + ".waves[" + std::to_string(w) + "]";
          if (!c.is_object()) Fail(fw, "must be an object {a, b}");
          iw.a_m[w] = Number(c, "a", fw + ".a");
          iw.b_m[w] = Number(c, "b", fw + ".b");
        }
        m.images.push_back(iw);
      }
    }
  } else {
    Fail("type", "unknown type \"" + type + "\" (\"plane\" or \"wave\")");
  }
  if (j.contains("estimate")) {
    const json& e = j.at("estimate");
    if (!e.is_array()) Fail("estimate", "must be an array of names");
    for (const json& name : e) {
      const std::string s = name.is_string() ? name.get<std::string>() : "";
      if (s == "offset") m.estimate_offset = true;
      else if (s == "n") m.estimate_n = true;
      else if (s == "normal" && m.type == InterfaceType::kPlane) m.estimate_normal = true;
      else if (s == "a" && m.type == InterfaceType::kWave) m.estimate_a = true;
      else if (s == "b" && m.type == InterfaceType::kWave) m.estimate_b = true;
      else Fail("estimate", "unknown parameter " + name.dump() + (m.type == InterfaceType::kWave ? " (offset, n, a, b)" : " (offset, n, normal)"));
    }
  }
  if (warnings) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool ok = false;
      for (const std::string& k : known) ok |= (k == it.key());
      if (!ok) warnings->push_back("interface." + it.key() + ": unknown field, ignored");
    }
  }
  return m;
}

json InterfaceToJson(const InterfaceModel& m) {
  if (m.type == InterfaceType::kNone) return nullptr;
  json j;
  json estimate = json::array();
  if (m.estimate_offset) estimate.push_back("offset");
  if (m.estimate_n) estimate.push_back("n");
  if (m.type == InterfaceType::kPlane) {
    if (m.estimate_normal) estimate.push_back("normal");
    j["type"] = "plane";
    j["normal"] = {m.plane.normal.x(), m.plane.normal.y(), m.plane.normal.z()};
    j["offset"] = m.plane.offset_m;
    j["n"] = m.plane.n;
  } else {
    if (m.estimate_a) estimate.push_back("a");
    if (m.estimate_b) estimate.push_back("b");
    j["type"] = "wave";
    j["normal"] = {m.wave.normal.x(), m.wave.normal.y(), m.wave.normal.z()};
    j["offset"] = m.wave.offset_m;
    j["n"] = m.wave.n;
    j["direction"] = {m.wave.direction.x(), m.wave.direction.y(), m.wave.direction.z()};
    j["waves"] = json::array();
    for (int i = 0; i < m.wave.count; ++i)
      j["waves"].push_back({{"k", m.wave.waves[i].k_rad_per_m}, {"a", m.wave.waves[i].a_m}, {"b", m.wave.waves[i].b_m}});
    j["per_image"] = m.per_image;
    if (m.per_image) j["amplitude_sigma"] = m.amplitude_sigma_m;
    if (!m.images.empty()) {
      j["images"] = json::array();
      for (const ImageWaves& iw : m.images) {
        json w = json::array();
        for (int i = 0; i < m.wave.count; ++i) w.push_back({{"a", iw.a_m[i]}, {"b", iw.b_m[i]}});
        j["images"].push_back({{"id", iw.id}, {"waves", w}});
      }
    }
  }
  j["estimate"] = estimate;
  return j;
}

std::vector<double> InterfaceBlock(const InterfaceModel& m) {
  if (m.type == InterfaceType::kPlane) return {m.plane.offset_m, m.plane.n};
  if (m.type == InterfaceType::kNone) return {};
  std::vector<double> b = {m.wave.offset_m, m.wave.n};
  const std::vector<double> ab = InterfaceWaveBlock(m);
  b.insert(b.end(), ab.begin(), ab.end());
  return b;
}

std::vector<int> InterfaceBlockConstantIndices(const InterfaceModel& m) {
  std::vector<int> fixed;
  if (m.type == InterfaceType::kNone) return fixed;
  if (!m.estimate_offset) fixed.push_back(0);
  if (!m.estimate_n) fixed.push_back(1);
  if (m.type == InterfaceType::kWave) {
    for (int i = 0; i < m.wave.count; ++i)
      if (!m.estimate_a) fixed.push_back(2 + i);
    for (int i = 0; i < m.wave.count; ++i)
      if (!m.estimate_b) fixed.push_back(2 + m.wave.count + i);
  }
  return fixed;
}

std::vector<double> InterfaceWaveBlock(const InterfaceModel& m) {
  std::vector<double> b;
  if (m.type != InterfaceType::kWave) return b;
  for (int i = 0; i < m.wave.count; ++i) b.push_back(m.wave.waves[i].a_m);
  for (int i = 0; i < m.wave.count; ++i) b.push_back(m.wave.waves[i].b_m);
  return b;
}

std::vector<double> InterfaceWaveBlock(const InterfaceModel& m, const std::string& image_id) {
  for (const ImageWaves& iw : m.images) {
    if (iw.id != image_id) continue;
    std::vector<double> b(iw.a_m, iw.a_m + m.wave.count);
    b.insert(b.end(), iw.b_m, iw.b_m + m.wave.count);
    return b;
  }
  return InterfaceWaveBlock(m);
}

}  // namespace cib::adjust::refraction
