// cib-result/1 text <-> Result, and the warm start that takes a result's values as initial values.
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "project/json_reader.h"
#include "project/result.h"

namespace cib::project {
namespace {

using nlohmann::json;

json OrNull(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
json PairOrNull(const std::optional<std::array<double, 2>>& v) { return v ? json({(*v)[0], (*v)[1]}) : json(nullptr); }

json CorrelationJson(const Correlation& c) { return {{"names", c.names}, {"matrix", c.matrix}}; }

json CircularBlockJson(const BlockResult& b, BlockModel model) {
  json jb = {{"id", b.id}, {"type", "circular"}, {"images", json::array()}};
  jb["omega"] = b.omega_deg;
  jb["phi"] = b.phi_deg;
  jb["kappa"] = b.kappa_deg;
  jb["radius"] = b.radius_m;
  jb["height"] = b.height_m;
  json sig = {{"omega", b.sigma_omega_deg}, {"phi", b.sigma_phi_deg}, {"kappa", b.sigma_kappa_deg},
              {"radius", b.sigma_radius_m}};
  if (b.sigma_height_m) sig["height"] = *b.sigma_height_m;
  jb["sigma"] = sig;
  jb["correlation"] = CorrelationJson(b.correlation);
  json mcm = json::array();
  for (const auto& row : b.mean_correlation) mcm.push_back(row);
  jb["mean_correlation"] = {{"rows", {"omega", "phi", "kappa", "radius"}},
                            {"cols", {"alpha", "theta", "nu", "X", "Y", "Z"}},
                            {"matrix", mcm}};
  for (const ImageResult& im : b.images) {
    json ji = {{"id", im.id}, {"alpha", im.alpha_deg}, {"sigma_alpha", im.sigma_alpha_deg}, {"theta", im.theta_deg},
               {"nu", im.nu_deg}};
    if (model != BlockModel::kBasic && im.sigma_theta_deg) ji["sigma_theta"] = *im.sigma_theta_deg;
    if (model == BlockModel::kTiltRoll && im.sigma_nu_deg) ji["sigma_nu"] = *im.sigma_nu_deg;
    jb["images"].push_back(ji);
  }
  return jb;
}

json FreeBlockJson(const BlockResult& b) {
  json jb = {{"id", b.id}, {"type", "free"}, {"images", json::array()}};
  for (const ImageResult& im : b.images) {
    json ji = {{"id", im.id}, {"omega", im.omega_deg}, {"phi", im.phi_deg}, {"kappa", im.kappa_deg},
               {"X0", im.x0_m}, {"Y0", im.y0_m}, {"Z0", im.z0_m},
               {"sigma", {{"omega", OrNull(im.sigma_omega_deg)}, {"phi", im.sigma_phi_deg},
                          {"kappa", OrNull(im.sigma_kappa_deg)}, {"X0", im.sigma_x0_m}, {"Y0", im.sigma_y0_m},
                          {"Z0", im.sigma_z0_m}}},
               {"sigma_rotation", im.sigma_rotation_deg}};
    if (im.gimbal_lock) ji["gimbal_lock"] = true;
    jb["images"].push_back(ji);
  }
  return jb;
}

json CameraJson(const CameraResult& c) {
  json cam;
  double values[kCameraParameterCount] = {c.camera.c,  c.camera.cx, c.camera.cy, c.camera.a,  c.camera.b,
                                          c.camera.k1, c.camera.k2, c.camera.k3, c.camera.p1, c.camera.p2};
  for (int k = 0; k < kCameraParameterCount; ++k) cam[CameraParameterNames()[k]] = values[k];
  cam["estimated"] = c.estimated;
  json sig = json::object();
  for (size_t i = 0; i < c.estimated.size(); ++i) sig[c.estimated[i]] = OrNull(i < c.sigma.size() ? c.sigma[i] : std::nullopt);
  cam["sigma"] = sig;
  if (c.correlation) cam["correlation"] = CorrelationJson(*c.correlation);
  return cam;
}

json ObservationJson(const ObservationResult& o) {
  json jo = {{"image", o.image}, {"point", o.point}};
  jo["vx"] = o.v_px ? json((*o.v_px)[0]) : json(nullptr);
  jo["vy"] = o.v_px ? json((*o.v_px)[1]) : json(nullptr);
  jo["r"] = PairOrNull(o.r);
  jo["w"] = PairOrNull(o.w);
  if (o.controllability) jo["controllability"] = {(*o.controllability)[0], (*o.controllability)[1]};
  if (o.sensitivity) jo["sensitivity"] = {(*o.sensitivity)[0], (*o.sensitivity)[1]};
  jo["rejected"] = o.rejected;
  if (!o.reason.empty()) jo["reason"] = o.reason;
  return jo;
}

// --- reading ---

std::optional<double> OptionalNumber(ObjectReader& r, const std::string& key) {
  if (!r.Has(key)) return std::nullopt;
  return r.RequiredNumber(key);
}

std::optional<std::array<double, 2>> OptionalPair(ObjectReader& r, const std::string& key) {
  if (!r.Has(key)) return std::nullopt;
  const json& v = r.Raw(key);
  if (!v.is_array() || v.size() != 2) throw InputError(r.Field(key), "must be [x, y] or null");
  return std::array<double, 2>{ObjectReader::NumberValue(v[0], r.Field(key)), ObjectReader::NumberValue(v[1], r.Field(key))};
}

Correlation ReadCorrelation(const json& j, const std::string& path, std::vector<std::string>* unknown) {
  ObjectReader r(j, path, unknown);
  Correlation c;
  for (const json& n : r.Array("names", true)) {
    if (!n.is_string()) throw InputError(path + ".names", "must be strings");
    c.names.push_back(n.get<std::string>());
  }
  const json& m = r.Array("matrix", true);
  for (size_t i = 0; i < m.size(); ++i) {
    if (!m[i].is_array()) throw InputError(Indexed(path + ".matrix", i), "must be an array");
    std::vector<double> row;
    for (const json& v : m[i]) row.push_back(ObjectReader::NumberValue(v, Indexed(path + ".matrix", i)));
    c.matrix.push_back(row);
  }
  return c;
}

ImageResult ReadImage(const json& j, const std::string& path, bool circular, std::vector<std::string>* unknown) {
  ObjectReader r(j, path, unknown);
  ImageResult im;
  im.id = r.RequiredString("id");
  if (circular) {
    im.alpha_deg = r.RequiredNumber("alpha");
    im.sigma_alpha_deg = r.Number("sigma_alpha", 0.0);
    im.theta_deg = r.Number("theta", 0.0);
    im.nu_deg = r.Number("nu", 0.0);
    im.sigma_theta_deg = OptionalNumber(r, "sigma_theta");
    im.sigma_nu_deg = OptionalNumber(r, "sigma_nu");
    return im;
  }
  im.omega_deg = r.RequiredNumber("omega");
  im.phi_deg = r.RequiredNumber("phi");
  im.kappa_deg = r.RequiredNumber("kappa");
  im.x0_m = r.RequiredNumber("X0");
  im.y0_m = r.RequiredNumber("Y0");
  im.z0_m = r.RequiredNumber("Z0");
  if (r.Has("sigma")) {
    ObjectReader s(r.Raw("sigma"), r.Field("sigma"), unknown);
    im.sigma_omega_deg = OptionalNumber(s, "omega");
    im.sigma_phi_deg = s.Number("phi", 0.0);
    im.sigma_kappa_deg = OptionalNumber(s, "kappa");
    im.sigma_x0_m = s.Number("X0", 0.0);
    im.sigma_y0_m = s.Number("Y0", 0.0);
    im.sigma_z0_m = s.Number("Z0", 0.0);
  }
  const json& rot = r.Array("sigma_rotation", false);
  for (size_t k = 0; k < rot.size() && k < 3; ++k)
    im.sigma_rotation_deg[k] = ObjectReader::NumberValue(rot[k], r.Field("sigma_rotation"));
  im.gimbal_lock = r.Bool("gimbal_lock", false);
  return im;
}

BlockResult ReadBlock(const json& j, const std::string& path, std::vector<std::string>* unknown) {
  ObjectReader r(j, path, unknown);
  BlockResult b;
  b.id = r.RequiredString("id");
  const std::string type = r.String("type", "circular");
  if (type != "circular" && type != "free") throw InputError(r.Field("type"), "must be \"circular\" or \"free\"");
  b.circular = type == "circular";
  if (b.circular) {
    b.omega_deg = r.RequiredNumber("omega");
    b.phi_deg = r.RequiredNumber("phi");
    b.kappa_deg = r.RequiredNumber("kappa");
    b.radius_m = r.RequiredNumber("radius");
    b.height_m = r.Number("height", 0.0);
    if (r.Has("sigma")) {
      ObjectReader s(r.Raw("sigma"), r.Field("sigma"), unknown);
      b.sigma_omega_deg = s.Number("omega", 0.0);
      b.sigma_phi_deg = s.Number("phi", 0.0);
      b.sigma_kappa_deg = s.Number("kappa", 0.0);
      b.sigma_radius_m = s.Number("radius", 0.0);
      b.sigma_height_m = OptionalNumber(s, "height");
    }
    if (r.Has("correlation")) b.correlation = ReadCorrelation(r.Raw("correlation"), r.Field("correlation"), unknown);
    if (r.Has("mean_correlation")) {
      ObjectReader mc(r.Raw("mean_correlation"), r.Field("mean_correlation"), unknown);
      const json& m = mc.Array("matrix", true);
      for (size_t i = 0; i < m.size() && i < 4; ++i)
        for (size_t k = 0; m[i].is_array() && k < m[i].size() && k < 6; ++k)
          b.mean_correlation[i][k] = ObjectReader::NumberValue(m[i][k], mc.Field("matrix"));
    }
  }
  const json& images = r.Array("images", false);
  for (size_t i = 0; i < images.size(); ++i) b.images.push_back(ReadImage(images[i], Indexed(r.Field("images"), i), b.circular, unknown));
  return b;
}

CameraResult ReadCamera(const json& j, const std::string& path, std::vector<std::string>* unknown) {
  ObjectReader r(j, path, unknown);
  CameraResult c;
  double* values[kCameraParameterCount] = {&c.camera.c,  &c.camera.cx, &c.camera.cy, &c.camera.a,  &c.camera.b,
                                           &c.camera.k1, &c.camera.k2, &c.camera.k3, &c.camera.p1, &c.camera.p2};
  for (int k = 0; k < kCameraParameterCount; ++k) *values[k] = r.Number(CameraParameterNames()[k], *values[k]);
  for (const json& n : r.Array("estimated", false)) {
    if (!n.is_string()) throw InputError(r.Field("estimated"), "must be names of camera parameters");
    c.estimated.push_back(n.get<std::string>());
  }
  if (r.Has("sigma")) {
    ObjectReader s(r.Raw("sigma"), r.Field("sigma"), unknown);
    for (const std::string& name : c.estimated) c.sigma.push_back(OptionalNumber(s, name));
  }
  if (r.Has("correlation")) c.correlation = ReadCorrelation(r.Raw("correlation"), r.Field("correlation"), unknown);
  return c;
}

PointResult ReadPoint(const json& j, const std::string& path, std::vector<std::string>* unknown) {
  ObjectReader r(j, path, unknown);
  PointResult p;
  p.id = r.RequiredString("id");
  p.xyz_m[0] = r.RequiredNumber("X");
  p.xyz_m[1] = r.RequiredNumber("Y");
  p.xyz_m[2] = r.RequiredNumber("Z");
  const json& s = r.Array("sigma", false);
  for (size_t k = 0; k < s.size() && k < 3; ++k) p.sigma_m[k] = ObjectReader::NumberValue(s[k], r.Field("sigma"));
  return p;
}

json SetupJson(const SetupResult& s) {
  json js = {{"id", s.id}, {"levelled", s.levelled}, {"datum", s.datum}};
  json sig = json::object();
  for (int k = 0; k < SetupPrior::kSize; ++k) {
    js[SetupPrior::kNames[k]] = s.pose[k];
    if (s.sigma) sig[SetupPrior::kNames[k]] = (*s.sigma)[k];
  }
  js["sigma"] = s.sigma ? sig : json(nullptr);
  return js;
}

json TieJson(const TieResult& t) {
  json jt = {{"setups", {t.a, t.b}}, {"targets", t.targets}, {"sigma_position", OrNull(t.sigma_position_m)},
             {"sigma_rotation", OrNull(t.sigma_rotation_deg)}, {"median_target_sigma", OrNull(t.median_target_sigma_m)},
             {"weak", t.weak}};
  if (!t.reason.empty()) jt["reason"] = t.reason;
  return jt;
}

SetupResult ReadSetup(const json& j, const std::string& path, std::vector<std::string>* unknown) {
  ObjectReader r(j, path, unknown);
  SetupResult s;
  s.id = r.RequiredString("id");
  for (int k = 0; k < SetupPrior::kSize; ++k) s.pose[k] = r.RequiredNumber(SetupPrior::kNames[k]);
  s.levelled = r.Bool("levelled", false);
  s.datum = r.Bool("datum", false);
  if (r.Has("sigma") && !r.Raw("sigma").is_null()) {
    ObjectReader sr(r.Raw("sigma"), r.Field("sigma"), unknown);
    std::array<double, SetupPrior::kSize> sig{};
    for (int k = 0; k < SetupPrior::kSize; ++k) sig[k] = sr.RequiredNumber(SetupPrior::kNames[k]);
    s.sigma = sig;
  }
  return s;
}

TieResult ReadTie(const json& j, const std::string& path, std::vector<std::string>* unknown) {
  ObjectReader r(j, path, unknown);
  TieResult t;
  const json& ids = r.Array("setups", true);
  if (ids.size() != 2 || !ids[0].is_string() || !ids[1].is_string())
    throw InputError(r.Field("setups"), "must be [\"A\", \"B\"] (two set-up ids)");
  t.a = ids[0].get<std::string>();
  t.b = ids[1].get<std::string>();
  t.targets = static_cast<int>(r.RequiredNumber("targets"));
  t.sigma_position_m = OptionalNumber(r, "sigma_position");
  t.sigma_rotation_deg = OptionalNumber(r, "sigma_rotation");
  t.median_target_sigma_m = OptionalNumber(r, "median_target_sigma");
  t.weak = r.Bool("weak", false);
  t.reason = r.String("reason", "");
  return t;
}

ObservationResult ReadObservation(const json& j, const std::string& path, std::vector<std::string>* unknown) {
  ObjectReader r(j, path, unknown);
  ObservationResult o;
  o.image = r.RequiredString("image");
  o.point = r.RequiredString("point");
  if (r.Has("vx") || r.Has("vy")) o.v_px = std::array<double, 2>{r.RequiredNumber("vx"), r.RequiredNumber("vy")};
  o.r = OptionalPair(r, "r");
  o.w = OptionalPair(r, "w");
  o.controllability = OptionalPair(r, "controllability");
  o.sensitivity = OptionalPair(r, "sensitivity");
  o.rejected = r.Bool("rejected", false);
  o.reason = r.String("reason", "");
  return o;
}

Result ReadResult(const json& doc, const std::string& what) {
  std::vector<std::string> unknown;  // unknown fields of a result are not reported
  ObjectReader r(doc, what, &unknown);
  if (r.String("format", "") != "cib-result/1") throw InputError(r.Field("format"), "must be \"cib-result/1\"");
  Result res;
  res.converged = r.Bool("converged", false);
  res.failure = r.String("failure", "");
  res.iterations = static_cast<int>(r.Number("iterations", 0));
  res.sigma0 = r.Number("sigma0", 0.0);
  res.redundancy = static_cast<int>(r.Number("redundancy", 0));
  res.staged = r.Bool("staged", false);
  const std::string model = r.String("model", "basic");
  res.model = model == "tilt" ? BlockModel::kTilt : model == "tilt-roll" ? BlockModel::kTiltRoll : BlockModel::kBasic;
  const json& setups = r.Array("setups", false);
  for (size_t i = 0; i < setups.size(); ++i) res.setups.push_back(ReadSetup(setups[i], Indexed(r.Field("setups"), i), &unknown));
  const json& ties = r.Array("ties", false);
  for (size_t i = 0; i < ties.size(); ++i) res.ties.push_back(ReadTie(ties[i], Indexed(r.Field("ties"), i), &unknown));
  const json& datum = r.Array("datum", false);
  for (size_t i = 0; i < datum.size(); ++i) {
    ObjectReader h(datum[i], Indexed(r.Field("datum"), i), &unknown);
    res.datum.push_back({h.RequiredString("parameter"), h.Number("value", 0.0), h.String("reason", "")});
  }
  const json& blocks = r.Array("blocks", false);
  for (size_t i = 0; i < blocks.size(); ++i) res.blocks.push_back(ReadBlock(blocks[i], Indexed(r.Field("blocks"), i), &unknown));
  if (r.Has("camera")) res.camera = ReadCamera(r.Raw("camera"), r.Field("camera"), &unknown);
  const json& points = r.Array("points", false);
  for (size_t i = 0; i < points.size(); ++i) res.points.push_back(ReadPoint(points[i], Indexed(r.Field("points"), i), &unknown));
  const json& obs = r.Array("observations", false);
  for (size_t i = 0; i < obs.size(); ++i)
    res.observations.push_back(ReadObservation(obs[i], Indexed(r.Field("observations"), i), &unknown));
  if (r.Has("interface")) res.interface = r.Raw("interface");
  if (r.Has("housing")) res.housing = r.Raw("housing");
  for (const json& w : r.Array("warnings", false))
    if (w.is_string()) res.warnings.push_back(w.get<std::string>());
  res.seconds = r.Number("seconds", 0.0);
  return res;
}

}  // namespace

json ResultDocument(const Result& res) {
  json doc;
  doc["format"] = "cib-result/1";
  doc["converged"] = res.converged;
  doc["iterations"] = res.iterations;
  doc["sigma0"] = res.sigma0;
  doc["redundancy"] = res.redundancy;
  doc["staged"] = res.staged;
  doc["model"] = ModelName(res.model);
  if (!res.setups.empty()) {
    doc["setups"] = json::array();
    for (const SetupResult& s : res.setups) doc["setups"].push_back(SetupJson(s));
    doc["ties"] = json::array();
    for (const TieResult& t : res.ties) doc["ties"].push_back(TieJson(t));
  }
  if (!res.failure.empty()) doc["failure"] = res.failure;
  doc["datum"] = json::array();
  for (const DatumHold& h : res.datum)
    doc["datum"].push_back({{"parameter", h.parameter}, {"value", h.value}, {"reason", h.reason}});
  doc["blocks"] = json::array();
  for (const BlockResult& b : res.blocks) doc["blocks"].push_back(b.circular ? CircularBlockJson(b, res.model) : FreeBlockJson(b));
  if (res.camera) doc["camera"] = CameraJson(*res.camera);
  doc["points"] = json::array();
  for (const PointResult& p : res.points)
    doc["points"].push_back({{"id", p.id}, {"X", p.xyz_m[0]}, {"Y", p.xyz_m[1]}, {"Z", p.xyz_m[2]},
                             {"sigma", {p.sigma_m[0], p.sigma_m[1], p.sigma_m[2]}}});
  doc["observations"] = json::array();
  for (const ObservationResult& o : res.observations) doc["observations"].push_back(ObservationJson(o));
  doc["interface"] = res.interface;
  if (!res.housing.is_null()) doc["housing"] = res.housing;
  doc["warnings"] = res.warnings;
  doc["seconds"] = res.seconds;
  return doc;
}

std::string ResultToJson(const Result& result) { return ResultDocument(result).dump(); }

void SaveResult(const Result& result, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path, "cannot be written");
  out << ResultToJson(result) << "\n";
}

Result ParseResult(const std::string& json_text, const std::string& what) {
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::parse_error& e) {
    throw InputError(what, std::string("not valid JSON: ") + e.what());
  }
  return ReadResult(doc, what);
}

Result LoadResult(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw InputError(what, "cannot read " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseResult(ss.str(), what);
}

void ApplyWarmStart(const Result& result, Project* project) {
  std::unordered_map<std::string, const BlockResult*> blocks;
  std::unordered_map<std::string, std::pair<const ImageResult*, bool>> images;  // image, of a circular block
  for (const BlockResult& b : result.blocks) {
    blocks[b.id] = &b;
    for (const ImageResult& im : b.images) images[im.id] = {&im, b.circular};
  }
  std::unordered_map<std::string, const PointResult*> points;
  for (const PointResult& p : result.points) points[p.id] = &p;
  for (BlockSpec& b : project->blocks) {
    auto bit = blocks.find(b.id);
    if (bit != blocks.end() && bit->second->circular && b.circular) {
      const BlockResult& r = *bit->second;
      b.omega_deg = r.omega_deg, b.phi_deg = r.phi_deg, b.kappa_deg = r.kappa_deg;
      b.radius_m = r.radius_m, b.height_m = r.height_m;
    }
    for (ImageSpec& im : b.images) {
      auto it = images.find(im.id);
      if (it == images.end() || it->second.second != b.circular) continue;
      const ImageResult& r = *it->second.first;
      if (b.circular) {
        im.alpha_deg = r.alpha_deg, im.theta_deg = r.theta_deg, im.nu_deg = r.nu_deg;
      } else {
        im.omega_deg = r.omega_deg, im.phi_deg = r.phi_deg, im.kappa_deg = r.kappa_deg;
        im.x0_m = r.x0_m, im.y0_m = r.y0_m, im.z0_m = r.z0_m;
      }
    }
  }
  for (SetupSpec& su : project->setups)
    for (const SetupResult& r : result.setups)
      if (r.id == su.id) {
        su.omega_deg = r.pose[0], su.phi_deg = r.pose[1], su.kappa_deg = r.pose[2];
        su.x0_m = r.pose[3], su.y0_m = r.pose[4], su.z0_m = r.pose[5];
      }
  for (PointSpec& pt : project->points) {
    auto it = points.find(pt.id);
    if (it == points.end() || pt.control) continue;
    for (int k = 0; k < 3; ++k) pt.xyz_m[k] = it->second->xyz_m[k];
    pt.has_xyz = true;
  }
}

}  // namespace cib::project
