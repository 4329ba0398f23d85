#include "render/scene_io.h"

#include <cmath>
#include <fstream>

#include "render/default_scene.h"

namespace cib::render {
namespace {

using nlohmann::json;

double Num(const json& j, const std::string& key, const std::string& field, double fallback, bool required = false) {
  if (!j.contains(key)) {
    if (required) throw SceneError(field + "." + key, "missing");
    return fallback;
  }
  if (!j.at(key).is_number()) throw SceneError(field + "." + key, "must be a number");
  return j.at(key).get<double>();
}

void Vec3(const json& j, const std::string& key, const std::string& field, double out[3]) {
  if (!j.contains(key)) throw SceneError(field + "." + key, "missing");
  const json& a = j.at(key);
  if (!a.is_array() || a.size() != 3) throw SceneError(field + "." + key, "must be an array of 3 numbers");
  for (int i = 0; i < 3; ++i) {
    if (!a[i].is_number()) throw SceneError(field + "." + key, "must be an array of 3 numbers");
    out[i] = a[i].get<double>();
  }
}

std::string Str(const json& j, const std::string& key, const std::string& field) {
  if (!j.contains(key) || !j.at(key).is_string()) throw SceneError(field + "." + key, "missing or not a string");
  return j.at(key).get<std::string>();
}

}  // namespace

json CameraToJson(const adjust::CameraIntrinsics& c) {
  return json{{"width", c.width}, {"height", c.height}, {"c", c.c},   {"cx", c.cx}, {"cy", c.cy},
              {"a", c.a},         {"b", c.b},           {"k1", c.k1}, {"k2", c.k2}, {"k3", c.k3},
              {"p1", c.p1},       {"p2", c.p2}};
}

adjust::CameraIntrinsics CameraFromJson(const json& j, const std::string& f) {
  if (!j.is_object()) throw SceneError(f, "must be an object");
  adjust::CameraIntrinsics c;
  c.width = static_cast<int>(Num(j, "width", f, 0, true));
  c.height = static_cast<int>(Num(j, "height", f, 0, true));
  c.c = Num(j, "c", f, 0, true);
  c.cx = Num(j, "cx", f, 0.5 * (c.width - 1));
  c.cy = Num(j, "cy", f, 0.5 * (c.height - 1));
  c.a = Num(j, "a", f, 1.0);
  c.b = Num(j, "b", f, 0.0);
  c.k1 = Num(j, "k1", f, 0.0);
  c.k2 = Num(j, "k2", f, 0.0);
  c.k3 = Num(j, "k3", f, 0.0);
  c.p1 = Num(j, "p1", f, 0.0);
  c.p2 = Num(j, "p2", f, 0.0);
  return c;
}

Scene SceneFromJson(const json& doc) {
  if (!doc.is_object()) throw SceneError("(document)", "must be a JSON object");
  if (doc.value("format", std::string()) != "cib-scene/1") throw SceneError("format", "must be \"cib-scene/1\"");
  Scene s;
  s.name = doc.value("name", std::string("unnamed"));
  if (!doc.contains("camera")) throw SceneError("camera", "missing");
  s.camera = CameraFromJson(doc.at("camera"), "camera");
  if (doc.contains("imaging")) {
    const json& im = doc.at("imaging");
    const std::string f = "imaging";
    s.imaging.noise_grey = Num(im, "noise_grey", f, s.imaging.noise_grey);
    s.imaging.blur_px = Num(im, "blur_px", f, s.imaging.blur_px);
    s.imaging.motion_blur_px = Num(im, "motion_blur_px", f, s.imaging.motion_blur_px);
    s.imaging.exposure_sigma = Num(im, "exposure_sigma", f, s.imaging.exposure_sigma);
    s.imaging.background = Num(im, "background", f, s.imaging.background);
    s.imaging.white_grey = Num(im, "white_grey", f, s.imaging.white_grey);
  }
  if (!doc.contains("blocks")) {
    // No block plan: the thesis's two blocks of 30 stops of 12 deg, block II turned 180 deg.
    s.blocks = DefaultScene().blocks;
  } else if (!doc.at("blocks").is_array()) {
    throw SceneError("blocks", "must be an array");
  }
  for (size_t i = 0; doc.contains("blocks") && i < doc.at("blocks").size(); ++i) {
    const json& b = doc.at("blocks")[i];
    const std::string f = "blocks[" + std::to_string(i) + "]";
    BlockPlan p;
    p.id = Str(b, "id", f);
    p.omega_deg = Num(b, "omega", f, 0);
    p.phi_deg = Num(b, "phi", f, 0);
    p.kappa_deg = Num(b, "kappa", f, 0);
    p.radius_m = Num(b, "radius", f, 0.5);
    p.height_m = Num(b, "height", f, 0);
    p.stops = static_cast<int>(Num(b, "stops", f, 30));
    p.start_deg = Num(b, "start", f, 0);
    p.step_deg = Num(b, "step", f, 360.0 / p.stops);
    p.alpha_jitter_deg = Num(b, "alpha_jitter", f, 0);
    p.nominal.omega_deg = std::round(p.omega_deg);
    p.nominal.phi_deg = std::round(p.phi_deg);
    p.nominal.kappa_deg = std::round(p.kappa_deg);
    p.nominal.radius_m = std::round(p.radius_m * 100) / 100;
    if (b.contains("nominal")) {
      const json& n = b.at("nominal");
      p.nominal.omega_deg = Num(n, "omega", f + ".nominal", p.nominal.omega_deg);
      p.nominal.phi_deg = Num(n, "phi", f + ".nominal", p.nominal.phi_deg);
      p.nominal.kappa_deg = Num(n, "kappa", f + ".nominal", p.nominal.kappa_deg);
      p.nominal.radius_m = Num(n, "radius", f + ".nominal", p.nominal.radius_m);
    }
    s.blocks.push_back(p);
  }
  if (!doc.contains("targets") || !doc.at("targets").is_array()) throw SceneError("targets", "missing or not an array");
  for (size_t i = 0; i < doc.at("targets").size(); ++i) {
    const json& t = doc.at("targets")[i];
    const std::string f = "targets[" + std::to_string(i) + "]";
    Target tg;
    tg.id = Str(t, "id", f);
    const std::string kind = Str(t, "kind", f);
    if (kind == "coded") {
      tg.kind = TargetKind::kCoded;
      tg.code = static_cast<int>(Num(t, "code", f, -1, true));
    } else if (kind == "uncoded") {
      tg.kind = TargetKind::kUncoded;
    } else if (kind == "retro") {
      tg.kind = TargetKind::kRetro;
    } else {
      throw SceneError(f + ".kind", "must be coded, uncoded or retro, not \"" + kind + "\"");
    }
    Vec3(t, "center", f, tg.center);
    Vec3(t, "normal", f, tg.normal);
    const double n = std::sqrt(tg.normal[0] * tg.normal[0] + tg.normal[1] * tg.normal[1] + tg.normal[2] * tg.normal[2]);
    if (!(n > 1e-9)) throw SceneError(f + ".normal", "must not be zero");
    for (double& x : tg.normal) x /= n;
    tg.diameter_m = Num(t, "diameter", f, 0, true);
    s.field.targets.push_back(tg);
  }
  if (doc.contains("poles")) {
    for (size_t i = 0; i < doc.at("poles").size(); ++i) {
      const json& p = doc.at("poles")[i];
      const std::string f = "poles[" + std::to_string(i) + "]";
      Pole pole;
      pole.x = Num(p, "x", f, 0, true);
      pole.z = Num(p, "z", f, 0, true);
      pole.radius_m = Num(p, "radius", f, pole.radius_m);
      pole.y_bottom = Num(p, "bottom", f, pole.y_bottom);
      pole.y_top = Num(p, "top", f, pole.y_top);
      if (!(pole.y_top > pole.y_bottom)) throw SceneError(f + ".top", "must be above bottom");
      s.poles.push_back(pole);
    }
  }
  if (doc.contains("distances")) {
    for (size_t i = 0; i < doc.at("distances").size(); ++i) {
      const json& d = doc.at("distances")[i];
      const std::string f = "distances[" + std::to_string(i) + "]";
      project::DistanceSpec dd;
      dd.from = Str(d, "from", f);
      dd.to = Str(d, "to", f);
      dd.d_m = Num(d, "d", f, 0, true);
      dd.sigma_m = Num(d, "sigma", f, kDefaultDistanceSigmaM);
      s.field.distances.push_back(dd);
    }
  }
  CheckScene(s);
  return s;
}

Scene ReadSceneFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SceneError(path, "cannot open scene file");
  json doc;
  try {
    in >> doc;
  } catch (const json::exception& e) {
    throw SceneError(path, std::string("not valid JSON: ") + e.what());
  }
  return SceneFromJson(doc);
}

json SceneToJson(const Scene& s) {
  json doc;
  doc["format"] = "cib-scene/1";
  doc["name"] = s.name;
  doc["camera"] = CameraToJson(s.camera);
  doc["imaging"] = {{"noise_grey", s.imaging.noise_grey}, {"blur_px", s.imaging.blur_px},
                    {"motion_blur_px", s.imaging.motion_blur_px}, {"exposure_sigma", s.imaging.exposure_sigma},
                    {"background", s.imaging.background}, {"white_grey", s.imaging.white_grey}};
  doc["blocks"] = json::array();
  for (const auto& b : s.blocks)
    doc["blocks"].push_back({{"id", b.id}, {"omega", b.omega_deg}, {"phi", b.phi_deg}, {"kappa", b.kappa_deg},
                             {"radius", b.radius_m}, {"height", b.height_m}, {"stops", b.stops},
                             {"start", b.start_deg}, {"step", b.step_deg}, {"alpha_jitter", b.alpha_jitter_deg},
                             {"nominal", {{"omega", b.nominal.omega_deg}, {"phi", b.nominal.phi_deg},
                                          {"kappa", b.nominal.kappa_deg}, {"radius", b.nominal.radius_m}}}});
  doc["targets"] = json::array();
  for (const auto& t : s.field.targets) {
    json jt = {{"id", t.id}, {"kind", TargetKindName(t.kind)},
               {"center", {t.center[0], t.center[1], t.center[2]}},
               {"normal", {t.normal[0], t.normal[1], t.normal[2]}}, {"diameter", t.diameter_m}};
    if (t.kind == TargetKind::kCoded) jt["code"] = t.code;
    doc["targets"].push_back(jt);
  }
  doc["poles"] = json::array();
  for (const auto& p : s.poles)
    doc["poles"].push_back({{"x", p.x}, {"z", p.z}, {"radius", p.radius_m}, {"bottom", p.y_bottom}, {"top", p.y_top}});
  doc["distances"] = json::array();
  for (const auto& d : s.field.distances)
    doc["distances"].push_back({{"from", d.from}, {"to", d.to}, {"d", d.d_m}, {"sigma", d.sigma_m}});
  return doc;
}

}  // namespace cib::render
