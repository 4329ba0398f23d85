#include "render/scene_io.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "common/camera_json.h"
#include "common/json_fields.h"

#include "render/default_scene.h"

namespace cib::render {
namespace {

using nlohmann::json;
using Fields = json_fields::Reader<SceneError>;
using json_fields::Indexed;

void Vec3(Fields& r, const std::string& key, double out[3]) {
  const std::vector<double> v = r.Numbers(key, 3);
  for (int i = 0; i < 3; ++i) out[i] = v[i];
}

void ReadImaging(const json& j, Imaging* im, std::vector<std::string>* warnings) {
  Fields r(j, "imaging", warnings);
  im->noise_grey = r.Number("noise_grey", im->noise_grey);
  im->blur_px = r.Number("blur_px", im->blur_px);
  im->motion_blur_px = r.Number("motion_blur_px", im->motion_blur_px);
  im->exposure_sigma = r.Number("exposure_sigma", im->exposure_sigma);
  im->background = r.Number("background", im->background);
  im->white_grey = r.Number("white_grey", im->white_grey);
  r.WarnUnknown();
}

BlockPlan ReadBlock(const json& j, const std::string& f, std::vector<std::string>* warnings) {
  Fields r(j, f, warnings);
  BlockPlan p;
  p.id = r.String("id");
  p.omega_deg = r.Number("omega", 0.0);
  p.phi_deg = r.Number("phi", 0.0);
  p.kappa_deg = r.Number("kappa", 0.0);
  p.radius_m = r.Number("radius", 0.5);
  p.height_m = r.Number("height", 0.0);
  p.stops = r.Integer("stops", 30, 1, kMaxStops);
  p.start_deg = r.Number("start", 0.0);
  p.step_deg = r.Number("step", 360.0 / p.stops);
  p.alpha_jitter_deg = r.Number("alpha_jitter", 0.0);
  p.nominal.omega_deg = std::round(p.omega_deg);
  p.nominal.phi_deg = std::round(p.phi_deg);
  p.nominal.kappa_deg = std::round(p.kappa_deg);
  p.nominal.radius_m = std::round(p.radius_m * 100) / 100;
  if (r.Has("nominal")) {
    Fields n(r.Object("nominal"), f + ".nominal", warnings);
    p.nominal.omega_deg = n.Number("omega", p.nominal.omega_deg);
    p.nominal.phi_deg = n.Number("phi", p.nominal.phi_deg);
    p.nominal.kappa_deg = n.Number("kappa", p.nominal.kappa_deg);
    p.nominal.radius_m = n.Number("radius", p.nominal.radius_m);
    n.WarnUnknown();
  }
  r.WarnUnknown();
  return p;
}

Target ReadTarget(const json& j, const std::string& f, std::vector<std::string>* warnings) {
  Fields r(j, f, warnings);
  Target tg;
  tg.id = r.String("id");
  const std::string kind = r.String("kind");
  if (kind == "coded") {
    tg.kind = TargetKind::kCoded;
    tg.code = r.Integer("code", -1000000, 1000000);
  } else if (kind == "uncoded") {
    tg.kind = TargetKind::kUncoded;
  } else if (kind == "retro") {
    tg.kind = TargetKind::kRetro;
  } else {
    r.Fail("kind", "must be coded, uncoded or retro (got " + json_fields::Describe(json(kind)) + ")");
  }
  Vec3(r, "center", tg.center);
  Vec3(r, "normal", tg.normal);
  const double n = std::sqrt(tg.normal[0] * tg.normal[0] + tg.normal[1] * tg.normal[1] + tg.normal[2] * tg.normal[2]);
  if (!(n > 1e-9)) r.Fail("normal", "must not be the zero vector");
  for (double& x : tg.normal) x /= n;
  tg.diameter_m = r.Number("diameter");
  r.WarnUnknown();
  return tg;
}

Pole ReadPole(const json& j, const std::string& f, std::vector<std::string>* warnings) {
  Fields r(j, f, warnings);
  Pole pole;
  pole.x = r.Number("x");
  pole.z = r.Number("z");
  pole.radius_m = r.Number("radius", pole.radius_m);
  pole.y_bottom = r.Number("bottom", pole.y_bottom);
  pole.y_top = r.Number("top", pole.y_top);
  r.WarnUnknown();
  return pole;
}

Distance ReadDistance(const json& j, const std::string& f, std::vector<std::string>* warnings) {
  Fields r(j, f, warnings);
  Distance d;
  d.from = r.String("from");
  d.to = r.String("to");
  d.d_m = r.Number("d");
  d.sigma_m = r.Number("sigma", d.sigma_m);
  r.WarnUnknown();
  return d;
}

}  // namespace

json CameraToJson(const adjust::CameraIntrinsics& c) {
  return json{{"width", c.width}, {"height", c.height}, {"c", c.c},   {"cx", c.cx}, {"cy", c.cy},
              {"a", c.a},         {"b", c.b},           {"k1", c.k1}, {"k2", c.k2}, {"k3", c.k3},
              {"p1", c.p1},       {"p2", c.p2}};
}

adjust::CameraIntrinsics CameraFromJson(const json& j, const std::string& f, std::vector<std::string>* warnings) {
  return json_fields::ReadCamera<SceneError>(j, f, warnings);
}

Scene SceneFromJson(const json& doc, std::vector<std::string>* warnings) {
  Fields r(doc, "", warnings);
  const std::string format = r.String("format", "");
  if (format != "cib-scene/1")
    r.Fail("format", "must be \"cib-scene/1\" (got " + (format.empty() ? std::string("none") : json_fields::Describe(json(format))) + ")");
  Scene s;
  s.name = r.String("name", "unnamed");
  s.camera = CameraFromJson(r.Raw("camera"), "camera", warnings);
  if (r.Has("imaging")) ReadImaging(r.Object("imaging"), &s.imaging, warnings);
  if (!r.Has("blocks")) {
    // No block plan: the thesis's two blocks of 30 stops of 12 deg, block II turned 180 deg.
    s.blocks = DefaultScene().blocks;
  } else {
    const json& blocks = r.Array("blocks", true);
    for (size_t i = 0; i < blocks.size(); ++i) s.blocks.push_back(ReadBlock(blocks[i], Indexed("blocks", i), warnings));
  }
  const json& targets = r.Array("targets", true);
  for (size_t i = 0; i < targets.size(); ++i) s.targets.push_back(ReadTarget(targets[i], Indexed("targets", i), warnings));
  const json& poles = r.Array("poles", false);
  for (size_t i = 0; i < poles.size(); ++i) s.poles.push_back(ReadPole(poles[i], Indexed("poles", i), warnings));
  const json& distances = r.Array("distances", false);
  for (size_t i = 0; i < distances.size(); ++i)
    s.distances.push_back(ReadDistance(distances[i], Indexed("distances", i), warnings));
  r.WarnUnknown();
  CheckScene(s);
  if (warnings)
    for (const std::string& w : SceneWarnings(s)) warnings->push_back(w);
  return s;
}

Scene ReadSceneFile(const std::string& path, std::vector<std::string>* warnings) {
  std::ifstream in(path);
  if (!in) throw SceneError(path, "cannot open the scene file");
  std::stringstream text;
  text << in.rdbuf();
  return SceneFromJson(json_fields::Parse<SceneError>(text.str(), path), warnings);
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
  for (const auto& t : s.targets) {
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
  for (const auto& d : s.distances)
    doc["distances"].push_back({{"from", d.from}, {"to", d.to}, {"d", d.d_m}, {"sigma", d.sigma_m}});
  return doc;
}

}  // namespace cib::render
