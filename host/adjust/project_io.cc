// cib-project/1 <-> Project. Every error names the JSON path of the field; unknown fields become
// warnings (the spec: "unknown fields are ignored with a warning, never an error").
#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "project.h"

namespace cib::adjust {
namespace {

using nlohmann::json;

// Reads the fields of one JSON object, remembering which keys were used so that the rest can be
// reported as unknown.
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string path, std::vector<std::string>* warnings)
      : j_(j), path_(std::move(path)), warnings_(warnings) {
    if (!j_.is_object()) throw InputError(path_.empty() ? "(document)" : path_, "must be an object");
  }
  ~ObjectReader() = default;

  std::string Field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool Has(const std::string& key) {
    used_.insert(key);
    return j_.contains(key) && !j_.at(key).is_null();
  }
  const json& Raw(const std::string& key) {
    used_.insert(key);
    return j_.at(key);
  }
  double Number(const std::string& key, double fallback) {
    if (!Has(key)) return fallback;
    return RequiredNumber(key);
  }
  double RequiredNumber(const std::string& key) {
    used_.insert(key);
    if (!j_.contains(key)) throw InputError(Field(key), "missing");
    const json& v = j_.at(key);
    if (!v.is_number()) throw InputError(Field(key), "must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) throw InputError(Field(key), "must be finite");
    return d;
  }
  std::string String(const std::string& key, const std::string& fallback) {
    if (!Has(key)) return fallback;
    return RequiredString(key);
  }
  std::string RequiredString(const std::string& key) {
    used_.insert(key);
    if (!j_.contains(key)) throw InputError(Field(key), "missing");
    const json& v = j_.at(key);
    if (!v.is_string()) throw InputError(Field(key), "must be a string");
    return v.get<std::string>();
  }
  const json& Array(const std::string& key, bool required) {
    static const json kEmpty = json::array();
    used_.insert(key);
    if (!j_.contains(key) || j_.at(key).is_null()) {
      if (required) throw InputError(Field(key), "missing");
      return kEmpty;
    }
    if (!j_.at(key).is_array()) throw InputError(Field(key), "must be an array");
    return j_.at(key);
  }
  // Warn about every key that no Has/Number/... call asked for.
  void WarnUnknown() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) warnings_->push_back(Field(it.key()) + ": unknown field ignored");
  }

 private:
  const json& j_;
  std::string path_;
  std::vector<std::string>* warnings_;
  std::set<std::string> used_;
};

std::string Indexed(const std::string& base, size_t i) { return base + "[" + std::to_string(i) + "]"; }

void RequirePositive(double v, const std::string& field) {
  if (!(v > 0.0)) throw InputError(field, "must be > 0");
}
void RequireNonNegative(double v, const std::string& field) {
  if (!(v >= 0.0)) throw InputError(field, "must be >= 0");
}

void ParseCamera(const json& j, Project* p) {
  ObjectReader r(j, "camera", &p->warnings);
  CameraIntrinsics& c = p->camera;
  c.width = static_cast<int>(r.RequiredNumber("width"));
  c.height = static_cast<int>(r.RequiredNumber("height"));
  RequirePositive(c.width, "camera.width");
  RequirePositive(c.height, "camera.height");
  c.c = r.RequiredNumber("c");
  RequirePositive(c.c, "camera.c");
  c.cx = r.Number("cx", 0.5 * (c.width - 1));
  c.cy = r.Number("cy", 0.5 * (c.height - 1));
  c.a = r.Number("a", 1.0);
  if (!(c.a != 0.0)) throw InputError("camera.a", "must not be 0");
  c.b = r.Number("b", 0.0);
  c.k1 = r.Number("k1", 0.0);
  c.k2 = r.Number("k2", 0.0);
  c.k3 = r.Number("k3", 0.0);
  c.p1 = r.Number("p1", 0.0);
  c.p2 = r.Number("p2", 0.0);
  const json& est = r.Array("estimate", false);
  for (size_t i = 0; i < est.size(); ++i) {
    if (!est[i].is_string() || CameraParameterIndex(est[i].get<std::string>().c_str()) < 0)
      throw InputError(Indexed("camera.estimate", i), "must be one of c, cx, cy, a, b, k1, k2, k3, p1, p2");
    const std::string name = est[i].get<std::string>();
    if (std::find(p->camera_estimate.begin(), p->camera_estimate.end(), name) != p->camera_estimate.end())
      throw InputError(Indexed("camera.estimate", i), "\"" + name + "\" listed twice");
    p->camera_estimate.push_back(name);
  }
  r.WarnUnknown();
}

void ParseImage(const json& j, const std::string& path, bool circular, Project* p, ImageSpec* im) {
  ObjectReader r(j, path, &p->warnings);
  im->id = r.RequiredString("id");
  if (im->id.empty()) throw InputError(r.Field("id"), "must not be empty");
  if (circular) {
    im->alpha_deg = r.RequiredNumber("alpha");
    im->theta_deg = r.Number("theta", 0.0);
    im->nu_deg = r.Number("nu", 0.0);
  } else {
    im->omega_deg = r.RequiredNumber("omega");
    im->phi_deg = r.RequiredNumber("phi");
    im->kappa_deg = r.RequiredNumber("kappa");
    im->x0_m = r.RequiredNumber("X0");
    im->y0_m = r.RequiredNumber("Y0");
    im->z0_m = r.RequiredNumber("Z0");
  }
  r.WarnUnknown();
}

void ParseBlock(const json& j, const std::string& path, Project* p, BlockSpec* b) {
  ObjectReader r(j, path, &p->warnings);
  b->id = r.RequiredString("id");
  const std::string type = r.String("type", "circular");
  if (type != "circular" && type != "free") throw InputError(r.Field("type"), "must be \"circular\" or \"free\"");
  b->circular = type == "circular";
  if (b->circular) {
    b->omega_deg = r.Number("omega", 0.0);
    b->phi_deg = r.Number("phi", 0.0);
    b->kappa_deg = r.Number("kappa", 0.0);
    b->radius_m = r.RequiredNumber("radius");
    RequirePositive(b->radius_m, r.Field("radius"));
    b->height_m = r.Number("height", 0.0);
    const json& est = r.Array("estimate", false);
    for (size_t i = 0; i < est.size(); ++i) {
      if (!est[i].is_string() || est[i].get<std::string>() != "height")
        throw InputError(Indexed(r.Field("estimate"), i), "only \"height\" can be estimated");
      b->estimate_height = true;
    }
    if (r.Has("prior")) {
      ObjectReader pr(r.Raw("prior"), r.Field("prior"), &p->warnings);
      auto opt = [&](const char* key, std::optional<double>* out) {
        if (pr.Has(key)) {
          *out = pr.RequiredNumber(key);
          RequirePositive(**out, pr.Field(key));
        }
      };
      opt("omega", &b->prior.omega_deg);
      opt("phi", &b->prior.phi_deg);
      opt("kappa", &b->prior.kappa_deg);
      opt("radius", &b->prior.radius_m);
      opt("alpha", &b->prior.alpha_deg);
      opt("height", &b->prior.height_m);
      pr.WarnUnknown();
    }
  }
  const json& images = r.Array("images", true);
  if (images.empty()) throw InputError(r.Field("images"), "must not be empty");
  for (size_t i = 0; i < images.size(); ++i) {
    b->images.emplace_back();
    ParseImage(images[i], Indexed(r.Field("images"), i), b->circular, p, &b->images.back());
  }
  r.WarnUnknown();
}

void ParsePoint(const json& j, const std::string& path, Project* p, PointSpec* pt) {
  ObjectReader r(j, path, &p->warnings);
  pt->id = r.RequiredString("id");
  const bool hx = r.Has("X"), hy = r.Has("Y"), hz = r.Has("Z");
  if (hx != hy || hy != hz) throw InputError(r.Field("X"), "give all of X, Y, Z or none");
  if (hx) {
    pt->has_xyz = true;
    pt->xyz_m[0] = r.RequiredNumber("X");
    pt->xyz_m[1] = r.RequiredNumber("Y");
    pt->xyz_m[2] = r.RequiredNumber("Z");
  }
  if (r.Has("sigma")) {
    if (!hx) throw InputError(r.Field("sigma"), "a control point needs X, Y, Z");
    const json& s = r.Raw("sigma");
    pt->control = true;
    if (s.is_number()) {
      for (double& v : pt->sigma_m) v = s.get<double>();
    } else if (s.is_array() && s.size() == 3 && s[0].is_number() && s[1].is_number() && s[2].is_number()) {
      for (int k = 0; k < 3; ++k) pt->sigma_m[k] = s[k].get<double>();
    } else {
      throw InputError(r.Field("sigma"), "must be a number or [sX, sY, sZ]");
    }
    for (double v : pt->sigma_m) RequireNonNegative(v, r.Field("sigma"));
  }
  pt->medium = r.String("medium", "air");
  if (pt->medium != "air" && pt->medium != "water") throw InputError(r.Field("medium"), "must be \"air\" or \"water\"");
  r.WarnUnknown();
}

// Extension `housing` (docs/refraction.md, "Flat-port housing in the engine"): type "flat-port",
// normal (camera frame, default [0, 0, -1]), distance, thickness, n_glass (required), n_water
// (default 1.333), estimate (any of "distance", "n_water").
void ParseHousing(const json& j, Project* p) {
  ObjectReader r(j, "housing", &p->warnings);
  HousingSpec& h = p->housing;
  const std::string type = r.RequiredString("type");
  if (type != "flat-port") throw InputError("housing.type", "unknown type \"" + type + "\" (only \"flat-port\")");
  refraction::FlatPort& port = h.port;
  if (r.Has("normal")) {
    const json& n = r.Raw("normal");
    if (!n.is_array() || n.size() != 3 || !n[0].is_number() || !n[1].is_number() || !n[2].is_number())
      throw InputError("housing.normal", "must be an array of 3 numbers (camera frame)");
    port.normal_cam = Eigen::Vector3d(n[0].get<double>(), n[1].get<double>(), n[2].get<double>());
  } else {
    port.normal_cam = Eigen::Vector3d(0.0, 0.0, -1.0);  // along the viewing direction
  }
  port.distance_m = r.RequiredNumber("distance");
  port.glass_thickness_m = r.RequiredNumber("thickness");
  port.n_glass = r.RequiredNumber("n_glass");
  port.n_water = r.Number("n_water", 1.333);
  try {
    refraction::ValidateFlatPort(&port);  // messages read "housing.<field>: <problem>"
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    const size_t colon = msg.find(": ");
    throw InputError(msg.substr(0, colon), colon == std::string::npos ? msg : msg.substr(colon + 2));
  }
  if (port.normal_cam.z() > -0.5)
    throw InputError("housing.normal", "must point towards the scene (the camera looks along -z): z < -0.5");
  const json& est = r.Array("estimate", false);
  for (size_t i = 0; i < est.size(); ++i) {
    const std::string name = est[i].is_string() ? est[i].get<std::string>() : "";
    if (name == "distance") h.estimate_distance = true;
    else if (name == "n_water") h.estimate_n_water = true;
    else if (name == "thickness" || name == "n_glass")
      throw InputError(Indexed("housing.estimate", i), "\"" + name + "\" cannot be estimated (not separable from "
                       "distance and n_water for a thin window: give its value); estimable: distance, n_water");
    else throw InputError(Indexed("housing.estimate", i), "must be \"distance\" or \"n_water\"");
  }
  r.WarnUnknown();
  h.present = true;
}

}  // namespace

const char* ModelName(BlockModel model) {
  switch (model) {
    case BlockModel::kBasic: return "basic";
    case BlockModel::kTilt: return "tilt";
    case BlockModel::kTiltRoll: return "tilt-roll";
  }
  return "basic";
}

Project ParseProject(const std::string& json_text) {
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::parse_error& e) {
    throw InputError("(document)", std::string("not valid JSON: ") + e.what());
  }
  Project p;
  ObjectReader r(doc, "", &p.warnings);
  const std::string format = r.RequiredString("format");
  if (format != "cib-project/1") throw InputError("format", "must be \"cib-project/1\", got \"" + format + "\"");
  if (!r.Has("camera")) throw InputError("camera", "missing");
  ParseCamera(r.Raw("camera"), &p);
  const std::string model = r.String("model", "basic");
  if (model == "basic") p.model = BlockModel::kBasic;
  else if (model == "tilt") p.model = BlockModel::kTilt;
  else if (model == "tilt-roll") p.model = BlockModel::kTiltRoll;
  else throw InputError("model", "must be \"basic\", \"tilt\" or \"tilt-roll\"");
  const std::string order = r.String("rotation_order", "eq28");
  if (order == "eq28") p.rotation_order = RotationOrder::kBlockThenImage;
  else if (order == "eq30") p.rotation_order = RotationOrder::kImageThenBlock;
  else throw InputError("rotation_order", "must be \"eq28\" or \"eq30\"");
  p.sigma_px = r.Number("sigma_px", 1.0);
  RequirePositive(p.sigma_px, "sigma_px");

  const json& blocks = r.Array("blocks", true);
  if (blocks.empty()) throw InputError("blocks", "must not be empty");
  std::unordered_set<std::string> block_ids, image_ids, point_ids;
  for (size_t i = 0; i < blocks.size(); ++i) {
    p.blocks.emplace_back();
    ParseBlock(blocks[i], Indexed("blocks", i), &p, &p.blocks.back());
    if (!block_ids.insert(p.blocks.back().id).second)
      throw InputError(Indexed("blocks", i) + ".id", "duplicate block id \"" + p.blocks.back().id + "\"");
    for (size_t k = 0; k < p.blocks.back().images.size(); ++k)
      if (!image_ids.insert(p.blocks.back().images[k].id).second)
        throw InputError(Indexed(Indexed("blocks", i) + ".images", k) + ".id",
                         "duplicate image id \"" + p.blocks.back().images[k].id + "\"");
  }
  const json& points = r.Array("points", false);
  for (size_t i = 0; i < points.size(); ++i) {
    p.points.emplace_back();
    ParsePoint(points[i], Indexed("points", i), &p, &p.points.back());
    if (!point_ids.insert(p.points.back().id).second)
      throw InputError(Indexed("points", i) + ".id", "duplicate point id \"" + p.points.back().id + "\"");
  }
  const json& obs = r.Array("observations", true);
  for (size_t i = 0; i < obs.size(); ++i) {
    const std::string path = Indexed("observations", i);
    ObjectReader o(obs[i], path, &p.warnings);
    ObservationSpec s;
    s.image = o.RequiredString("image");
    if (!image_ids.count(s.image)) throw InputError(path + ".image", "unknown image \"" + s.image + "\"");
    s.point = o.RequiredString("point");
    if (!point_ids.count(s.point)) {
      // A point that is only observed is created without coordinates (the engine intersects it).
      PointSpec pt;
      pt.id = s.point;
      p.points.push_back(pt);
      point_ids.insert(s.point);
    }
    s.u_px = o.RequiredNumber("u");
    s.v_px = o.RequiredNumber("v");
    s.sigma_px = o.Number("sigma", p.sigma_px);
    RequirePositive(s.sigma_px, path + ".sigma");
    o.WarnUnknown();
    p.observations.push_back(s);
  }
  const json& dist = r.Array("distances", false);
  for (size_t i = 0; i < dist.size(); ++i) {
    const std::string path = Indexed("distances", i);
    ObjectReader o(dist[i], path, &p.warnings);
    DistanceSpec d;
    d.from = o.RequiredString("from");
    if (!point_ids.count(d.from)) throw InputError(path + ".from", "unknown point \"" + d.from + "\"");
    d.to = o.RequiredString("to");
    if (!point_ids.count(d.to)) throw InputError(path + ".to", "unknown point \"" + d.to + "\"");
    if (d.to == d.from) throw InputError(path + ".to", "must differ from \"from\"");
    d.d_m = o.RequiredNumber("d");
    RequirePositive(d.d_m, path + ".d");
    d.sigma_m = o.Number("sigma", 0.0);
    RequireNonNegative(d.sigma_m, path + ".sigma");
    o.WarnUnknown();
    p.distances.push_back(d);
  }
  if (r.Has("interface")) {
    p.interface_json = r.Raw("interface").dump();
    try {
      p.interface = refraction::ParseInterface(r.Raw("interface"), &p.warnings);
    } catch (const std::invalid_argument& e) {
      // The parser's messages read "interface.<field>: <problem>".
      const std::string msg = e.what();
      const size_t colon = msg.find(": ");
      if (colon == std::string::npos) throw InputError("interface", msg);
      throw InputError(msg.substr(0, colon), msg.substr(colon + 2));
    }
  }
  if (r.Has("housing")) {
    p.housing_json = r.Raw("housing").dump();
    ParseHousing(r.Raw("housing"), &p);
    if (p.interface.type != refraction::InterfaceType::kNone)
      throw InputError("housing", "a housing together with a water-surface \"interface\" is not supported (a camera "
                                  "in a housing sees every point through its port; give one or the other)");
  }
  r.WarnUnknown();
  return p;
}

Project LoadProject(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseProject(ss.str());
}

std::string ProjectToJson(const Project& p) {
  json doc;
  doc["format"] = "cib-project/1";
  const CameraIntrinsics& c = p.camera;
  doc["camera"] = {{"width", c.width}, {"height", c.height}, {"c", c.c}, {"cx", c.cx}, {"cy", c.cy},
                   {"a", c.a}, {"b", c.b}, {"k1", c.k1}, {"k2", c.k2}, {"k3", c.k3}, {"p1", c.p1}, {"p2", c.p2}};
  if (!p.camera_estimate.empty()) doc["camera"]["estimate"] = p.camera_estimate;
  doc["model"] = ModelName(p.model);
  if (p.rotation_order == RotationOrder::kImageThenBlock) doc["rotation_order"] = "eq30";
  doc["sigma_px"] = p.sigma_px;
  doc["blocks"] = json::array();
  for (const BlockSpec& b : p.blocks) {
    json jb;
    jb["id"] = b.id;
    jb["type"] = b.circular ? "circular" : "free";
    if (b.circular) {
      jb["omega"] = b.omega_deg;
      jb["phi"] = b.phi_deg;
      jb["kappa"] = b.kappa_deg;
      jb["radius"] = b.radius_m;
      jb["height"] = b.height_m;
      if (b.estimate_height) jb["estimate"] = {"height"};
      json pr = json::object();
      if (b.prior.omega_deg) pr["omega"] = *b.prior.omega_deg;
      if (b.prior.phi_deg) pr["phi"] = *b.prior.phi_deg;
      if (b.prior.kappa_deg) pr["kappa"] = *b.prior.kappa_deg;
      if (b.prior.radius_m) pr["radius"] = *b.prior.radius_m;
      if (b.prior.alpha_deg) pr["alpha"] = *b.prior.alpha_deg;
      if (b.prior.height_m) pr["height"] = *b.prior.height_m;
      if (!pr.empty()) jb["prior"] = pr;
    }
    jb["images"] = json::array();
    for (const ImageSpec& im : b.images) {
      if (b.circular)
        jb["images"].push_back({{"id", im.id}, {"alpha", im.alpha_deg}, {"theta", im.theta_deg}, {"nu", im.nu_deg}});
      else
        jb["images"].push_back({{"id", im.id}, {"omega", im.omega_deg}, {"phi", im.phi_deg}, {"kappa", im.kappa_deg},
                                {"X0", im.x0_m}, {"Y0", im.y0_m}, {"Z0", im.z0_m}});
    }
    doc["blocks"].push_back(jb);
  }
  doc["points"] = json::array();
  for (const PointSpec& pt : p.points) {
    json jp = {{"id", pt.id}};
    if (pt.has_xyz) {
      jp["X"] = pt.xyz_m[0];
      jp["Y"] = pt.xyz_m[1];
      jp["Z"] = pt.xyz_m[2];
    }
    if (pt.control) jp["sigma"] = {pt.sigma_m[0], pt.sigma_m[1], pt.sigma_m[2]};
    if (pt.medium != "air") jp["medium"] = pt.medium;
    doc["points"].push_back(jp);
  }
  doc["observations"] = json::array();
  for (const ObservationSpec& o : p.observations)
    doc["observations"].push_back({{"image", o.image}, {"point", o.point}, {"u", o.u_px}, {"v", o.v_px}, {"sigma", o.sigma_px}});
  doc["distances"] = json::array();
  for (const DistanceSpec& d : p.distances)
    doc["distances"].push_back({{"from", d.from}, {"to", d.to}, {"d", d.d_m}, {"sigma", d.sigma_m}});
  doc["interface"] = json::parse(p.interface_json);
  if (p.housing_json != "null") doc["housing"] = json::parse(p.housing_json);
  return doc.dump(1);
}

void SaveProject(const Project& project, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path, "cannot be written");
  out << ProjectToJson(project) << "\n";
}

}  // namespace cib::adjust
