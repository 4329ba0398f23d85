// cib-project/1 text <-> Project. The parser reads the shape of the document (types, required
// fields, defaults); what the values must satisfy is ValidateProject's (validate.cc), so projects
// built in code are held to the same rules. Unknown fields become warnings.
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <unordered_set>

#include "project/json_reader.h"
#include "project/json_stream.h"
#include "project/project.h"

namespace cib::project {
namespace {

using nlohmann::json;

void ParseCamera(const json& j, Project* p) {
  ObjectReader r(j, "camera", &p->warnings);
  CameraIntrinsics& c = p->camera;
  c.width = static_cast<int>(r.RequiredNumber("width"));
  c.height = static_cast<int>(r.RequiredNumber("height"));
  c.c = r.RequiredNumber("c");
  c.cx = r.Number("cx", 0.5 * (c.width - 1));
  c.cy = r.Number("cy", 0.5 * (c.height - 1));
  c.a = r.Number("a", 1.0);
  c.b = r.Number("b", 0.0);
  c.k1 = r.Number("k1", 0.0);
  c.k2 = r.Number("k2", 0.0);
  c.k3 = r.Number("k3", 0.0);
  c.p1 = r.Number("p1", 0.0);
  c.p2 = r.Number("p2", 0.0);
  const json& est = r.Array("estimate", false);
  for (size_t i = 0; i < est.size(); ++i) {
    if (!est[i].is_string()) throw InputError(Indexed("camera.estimate", i), "must be one of c, cx, cy, a, b, k1, k2, k3, p1, p2");
    p->camera_estimate.push_back(est[i].get<std::string>());
  }
  r.WarnUnknown();
}

void ParseImage(const json& j, const std::string& path, bool circular, Project* p, ImageSpec* im) {
  ObjectReader r(j, path, &p->warnings);
  im->id = r.RequiredString("id");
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

void ParseBlockPrior(ObjectReader& block, Project* p, BlockPrior* prior) {
  ObjectReader pr(block.Raw("prior"), block.Field("prior"), &p->warnings);
  auto opt = [&](const char* key, std::optional<double>* out) {
    if (pr.Has(key)) *out = pr.RequiredNumber(key);
  };
  opt("omega", &prior->omega_deg);
  opt("phi", &prior->phi_deg);
  opt("kappa", &prior->kappa_deg);
  opt("radius", &prior->radius_m);
  opt("alpha", &prior->alpha_deg);
  opt("height", &prior->height_m);
  pr.WarnUnknown();
}

// A circular block's "setup": the id of one of the project's set-ups (default: the first).
int ParseBlockSetup(ObjectReader& r, const Project& p, bool circular) {
  if (!r.Has("setup")) return 0;
  if (!circular) throw InputError(r.Field("setup"), "a free block is in the project frame: it belongs to no set-up");
  const std::string id = r.RequiredString("setup");
  for (size_t s = 0; s < p.setups.size(); ++s)
    if (p.setups[s].id == id) return static_cast<int>(s);
  throw InputError(r.Field("setup"), "unknown set-up \"" + id + "\"" +
                                         (p.setups.empty() ? " (the project has no \"setups\")" : ""));
}

void ParseSetupPrior(ObjectReader& setup, Project* p, SetupPrior* prior) {
  ObjectReader pr(setup.Raw("prior"), setup.Field("prior"), &p->warnings);
  for (int k = 0; k < SetupPrior::kSize; ++k)
    if (pr.Has(SetupPrior::kNames[k])) prior->sigma[k] = pr.RequiredNumber(SetupPrior::kNames[k]);
  pr.WarnUnknown();
}

void ParseSetup(const json& j, const std::string& path, Project* p, SetupSpec* s) {
  ObjectReader r(j, path, &p->warnings);
  s->id = r.RequiredString("id");
  s->omega_deg = r.Number("omega", 0.0);
  s->phi_deg = r.Number("phi", 0.0);
  s->kappa_deg = r.Number("kappa", 0.0);
  s->x0_m = r.Number("X0", 0.0);
  s->y0_m = r.Number("Y0", 0.0);
  s->z0_m = r.Number("Z0", 0.0);
  s->levelled = r.Bool("levelled", false);
  if (r.Has("prior")) ParseSetupPrior(r, p, &s->prior);
  r.WarnUnknown();
}

void ParseBlock(const json& j, const std::string& path, Project* p, BlockSpec* b) {
  ObjectReader r(j, path, &p->warnings);
  b->id = r.RequiredString("id");
  const std::string type = r.String("type", "circular");
  if (type != "circular" && type != "free") throw InputError(r.Field("type"), "must be \"circular\" or \"free\"");
  b->circular = type == "circular";
  b->setup = ParseBlockSetup(r, *p, b->circular);
  if (b->circular) {
    b->omega_deg = r.Number("omega", 0.0);
    b->phi_deg = r.Number("phi", 0.0);
    b->kappa_deg = r.Number("kappa", 0.0);
    b->radius_m = r.RequiredNumber("radius");
    b->height_m = r.Number("height", 0.0);
    const json& est = r.Array("estimate", false);
    for (size_t i = 0; i < est.size(); ++i) {
      if (!est[i].is_string() || est[i].get<std::string>() != "height")
        throw InputError(Indexed(r.Field("estimate"), i), "only \"height\" can be estimated");
      b->estimate_height = true;
    }
    if (r.Has("prior")) ParseBlockPrior(r, p, &b->prior);
  }
  const json& images = r.Array("images", true);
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
    const json& s = r.Raw("sigma");
    pt->control = true;
    if (s.is_number()) {
      for (double& v : pt->sigma_m) v = ObjectReader::NumberValue(s, r.Field("sigma"));
    } else if (s.is_array() && s.size() == 3 && s[0].is_number() && s[1].is_number() && s[2].is_number()) {
      for (int k = 0; k < 3; ++k) pt->sigma_m[k] = ObjectReader::NumberValue(s[k], r.Field("sigma"));
    } else {
      throw InputError(r.Field("sigma"), "must be a number or [sX, sY, sZ]");
    }
  }
  pt->medium = r.String("medium", "air");
  r.WarnUnknown();
}

ObservationSpec ParseObservation(const json& j, const std::string& path, Project* p) {
  ObjectReader o(j, path, &p->warnings);
  ObservationSpec s;
  s.image = o.RequiredString("image");
  s.point = o.RequiredString("point");
  s.u_px = o.RequiredNumber("u");
  s.v_px = o.RequiredNumber("v");
  s.sigma_px = o.Number("sigma", p->sigma_px);
  o.WarnUnknown();
  return s;
}

DistanceSpec ParseDistance(const json& j, const std::string& path, Project* p) {
  ObjectReader o(j, path, &p->warnings);
  DistanceSpec d;
  d.from = o.RequiredString("from");
  d.to = o.RequiredString("to");
  d.d_m = o.RequiredNumber("d");
  d.sigma_m = o.Number("sigma", 0.0);
  o.WarnUnknown();
  return d;
}

// The refraction module's messages read "interface.<field>: <problem>" (housing.<field>: ...).
[[noreturn]] void RethrowNamed(const std::invalid_argument& e, const char* whole) {
  const std::string msg = e.what();
  const size_t colon = msg.find(": ");
  if (colon == std::string::npos) throw InputError(whole, msg);
  throw InputError(msg.substr(0, colon), msg.substr(colon + 2));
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
    RethrowNamed(e, "housing");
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

void ParseTopLevel(ObjectReader& r, Project* p) {
  const std::string format = r.RequiredString("format");
  if (format != "cib-project/1") throw InputError("format", "must be \"cib-project/1\", got \"" + format + "\"");
  if (!r.Has("camera")) throw InputError("camera", "missing");
  ParseCamera(r.Raw("camera"), p);
  const std::string model = r.String("model", "basic");
  if (model == "basic") p->model = BlockModel::kBasic;
  else if (model == "tilt") p->model = BlockModel::kTilt;
  else if (model == "tilt-roll") p->model = BlockModel::kTiltRoll;
  else throw InputError("model", "must be \"basic\", \"tilt\" or \"tilt-roll\"");
  const std::string order = r.String("rotation_order", "eq28");
  if (order == "eq28") p->rotation_order = RotationOrder::kBlockThenImage;
  else if (order == "eq30") p->rotation_order = RotationOrder::kImageThenBlock;
  else throw InputError("rotation_order", "must be \"eq28\" or \"eq30\"");
  p->sigma_px = r.Number("sigma_px", 1.0);
}

void ParseRefraction(ObjectReader& r, Project* p) {
  if (r.Has("interface")) {
    p->interface_json = r.Raw("interface").dump();
    try {
      p->interface = refraction::ParseInterface(r.Raw("interface"), &p->warnings);
    } catch (const std::invalid_argument& e) {
      RethrowNamed(e, "interface");
    }
  }
  if (r.Has("housing")) {
    p->housing_json = r.Raw("housing").dump();
    ParseHousing(r.Raw("housing"), p);
  }
}

json SetupsDocument(const std::vector<SetupSpec>& setups) {
  json out = json::array();
  for (const SetupSpec& s : setups) {
    json js = {{"id", s.id}, {"omega", s.omega_deg}, {"phi", s.phi_deg}, {"kappa", s.kappa_deg},
               {"X0", s.x0_m}, {"Y0", s.y0_m}, {"Z0", s.z0_m}, {"levelled", s.levelled}};
    json pr = json::object();
    for (int k = 0; k < SetupPrior::kSize; ++k)
      if (s.prior.sigma[k]) pr[SetupPrior::kNames[k]] = *s.prior.sigma[k];
    if (!pr.empty()) js["prior"] = pr;
    out.push_back(js);
  }
  return out;
}

}  // namespace

int SetupCount(const Project& project) { return project.setups.empty() ? 1 : static_cast<int>(project.setups.size()); }

std::string SetupId(const Project& project, int s) { return project.setups.empty() ? "" : project.setups.at(s).id; }

const char* ModelName(BlockModel model) {
  switch (model) {
    case BlockModel::kBasic: return "basic";
    case BlockModel::kTilt: return "tilt";
    case BlockModel::kTiltRoll: return "tilt-roll";
  }
  return "basic";
}

namespace {

// The document read by StreamedDocument: everything but the observations as JSON, the observations
// straight into the project (their default sigma, the top-level "sigma_px", is known only at the
// end: NaN until then).
Project ParseStreamed(const std::function<json(const StreamedDocument::ElementFn&)>& parse) {
  Project p;
  std::vector<std::string> observation_warnings;
  const json doc = parse([&](const json& element, size_t, const std::string& path) {
    Project scratch;  // ParseObservation's warnings and default sigma
    scratch.sigma_px = std::numeric_limits<double>::quiet_NaN();
    p.observations.push_back(ParseObservation(element, path, &scratch));
    observation_warnings.insert(observation_warnings.end(), scratch.warnings.begin(), scratch.warnings.end());
  });
  ObjectReader r(doc, "", &p.warnings);
  ParseTopLevel(r, &p);
  const json& setups = r.Array("setups", false);
  for (size_t i = 0; i < setups.size(); ++i) {
    p.setups.emplace_back();
    ParseSetup(setups[i], Indexed("setups", i), &p, &p.setups.back());
  }
  const json& blocks = r.Array("blocks", true);
  for (size_t i = 0; i < blocks.size(); ++i) {
    p.blocks.emplace_back();
    ParseBlock(blocks[i], Indexed("blocks", i), &p, &p.blocks.back());
  }
  const json& points = r.Array("points", false);
  for (size_t i = 0; i < points.size(); ++i) {
    p.points.emplace_back();
    ParsePoint(points[i], Indexed("points", i), &p, &p.points.back());
  }
  r.Array("observations", true);  // present (and an array), read above
  p.warnings.insert(p.warnings.end(), observation_warnings.begin(), observation_warnings.end());
  std::unordered_set<std::string> point_ids;
  for (const PointSpec& pt : p.points) point_ids.insert(pt.id);
  for (ObservationSpec& o : p.observations) {
    if (std::isnan(o.sigma_px)) o.sigma_px = p.sigma_px;
    // A point that is only observed is created without coordinates (the engine intersects it).
    if (point_ids.insert(o.point).second) {
      PointSpec pt;
      pt.id = o.point;
      p.points.push_back(pt);
    }
  }
  const json& dist = r.Array("distances", false);
  for (size_t i = 0; i < dist.size(); ++i) p.distances.push_back(ParseDistance(dist[i], Indexed("distances", i), &p));
  ParseRefraction(r, &p);
  r.WarnUnknown();
  ValidateProject(p);
  return p;
}

}  // namespace

Project ParseProject(const std::string& json_text) {
  return ParseStreamed([&](const StreamedDocument::ElementFn& fn) {
    return StreamedDocument::Parse(json_text, "observations", fn);
  });
}

Project LoadProject(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot be read");
  return ParseStreamed([&](const StreamedDocument::ElementFn& fn) { return StreamedDocument::Parse(in, path, "observations", fn); });
}

nlohmann::json ProjectDocument(const Project& p) {
  json doc;
  doc["format"] = "cib-project/1";
  const CameraIntrinsics& c = p.camera;
  doc["camera"] = {{"width", c.width}, {"height", c.height}, {"c", c.c}, {"cx", c.cx}, {"cy", c.cy},
                   {"a", c.a}, {"b", c.b}, {"k1", c.k1}, {"k2", c.k2}, {"k3", c.k3}, {"p1", c.p1}, {"p2", c.p2}};
  if (!p.camera_estimate.empty()) doc["camera"]["estimate"] = p.camera_estimate;
  doc["model"] = ModelName(p.model);
  if (p.rotation_order == RotationOrder::kImageThenBlock) doc["rotation_order"] = "eq30";
  doc["sigma_px"] = p.sigma_px;
  if (!p.setups.empty()) doc["setups"] = SetupsDocument(p.setups);
  doc["blocks"] = json::array();
  for (const BlockSpec& b : p.blocks) {
    json jb;
    jb["id"] = b.id;
    jb["type"] = b.circular ? "circular" : "free";
    if (b.circular && !p.setups.empty()) jb["setup"] = p.setups.at(b.setup).id;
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
  return doc;
}

std::string ProjectToJson(const Project& p) { return ProjectDocument(p).dump(1); }

void SaveProject(const Project& project, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path, "cannot be written");
  out << ProjectToJson(project) << "\n";
}

}  // namespace cib::project
