#include "measure/session_meta.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "common/camera_json.h"
#include "common/json_fields.h"
#include "render/coded_marker.h"

namespace cib::measure {

using nlohmann::json;

namespace {

using Fields = json_fields::Reader<MeasureError>;
using json_fields::Indexed;

// A frame file named by the metadata: relative, inside the session folder.
std::string FramePath(Fields& r, const std::string& fallback) {
  const std::string file = r.String("file", fallback);
  const std::filesystem::path p(file);
  bool escapes = p.is_absolute() || file.empty();
  for (const auto& part : p) escapes = escapes || part == "..";
  if (escapes) r.Fail("file", "must be a path inside the session folder (got " + json_fields::Describe(json(file)) + ")");
  return file;
}

BlockMeta ReadBlock(const json& jb, const std::string& f, std::vector<std::string>* warnings,
                    std::map<std::string, std::string>* image_field) {
  Fields r(jb, f, warnings);
  BlockMeta bm;
  bm.id = r.Name("id");
  bm.omega_deg = r.Number("omega", 0.0);
  bm.phi_deg = r.Number("phi", 0.0);
  bm.kappa_deg = r.Number("kappa", 0.0);
  // The camera turns on a bar: on the axis (radius 0) every image has the same centre and no ray
  // intersects another.
  bm.radius_m = r.Number("radius", 0.5, json_fields::Positive());
  bm.height_m = r.Number("height", 0.0);
  const json& images = r.Array("images", true);
  if (images.empty()) r.Fail("images", "must list the block's images (got an empty array)");
  for (size_t i = 0; i < images.size(); ++i) {
    const std::string fi = Indexed(f + ".images", i);
    Fields ri(images[i], fi, warnings);
    ImageMeta im;
    im.id = ri.Name("id");
    const auto [it, fresh] = image_field->emplace(im.id, fi);
    if (!fresh) ri.Fail("id", "\"" + im.id + "\" is also " + it->second + ": every frame needs its own id");
    im.stop = ri.Integer("stop", static_cast<int>(i), 0, 1000000);
    im.alpha_deg = ri.Number("alpha");
    im.file = FramePath(ri, im.id + ".png");
    ri.WarnUnknown();
    bm.images.push_back(im);
  }
  r.WarnUnknown();
  return bm;
}

void ReadTargets(const json& targets, SessionMeta* m) {
  std::map<std::string, std::string> point_field;
  for (size_t t = 0; t < targets.size(); ++t) {
    const std::string f = Indexed("targets", t);
    Fields r(targets[t], f, &m->warnings);
    TargetMeta tm;
    tm.point = r.Name("point");
    const auto [it, fresh] = point_field.emplace(tm.point, f);
    if (!fresh) r.Fail("point", "\"" + tm.point + "\" is also " + it->second);
    tm.kind = r.String("kind");
    if (tm.kind != "coded" && tm.kind != "uncoded" && tm.kind != "retro")
      r.Fail("kind", "must be coded, uncoded or retro (got " + json_fields::Describe(json(tm.kind)) + ")");
    if (tm.kind == "coded") {
      tm.code = r.Integer("code", 0, 999);
      if (!render::IsUsableCode(tm.code))
        r.Fail("code", "ArUco id " + std::to_string(tm.code) +
                           " is not one of the usable codes (DICT_4X4_1000 with a white centre; docs/measure.md)");
      if (m->target_of_code.count(tm.code))
        r.Fail("code", "code " + std::to_string(tm.code) + " is also " + Indexed("targets", m->target_of_code.at(tm.code)));
      m->target_of_code[tm.code] = static_cast<int>(m->targets.size());
    }
    tm.diameter_m = r.Number("diameter", 0.0, json_fields::NonNegative());
    r.WarnUnknown();
    m->targets.push_back(tm);
  }
}

void ReadDistances(const json& distances, SessionMeta* m) {
  std::set<std::string> points;
  for (const TargetMeta& t : m->targets) points.insert(t.point);
  for (size_t i = 0; i < distances.size(); ++i) {
    const std::string f = Indexed("distances", i);
    Fields r(distances[i], f, &m->warnings);
    DistanceMeta d;
    d.from = r.Name("from");
    d.to = r.Name("to");
    if (!points.count(d.from)) r.Fail("from", "\"" + d.from + "\" is not one of the targets");
    if (!points.count(d.to)) r.Fail("to", "\"" + d.to + "\" is not one of the targets");
    if (d.from == d.to) r.Fail("to", "a distance needs two different points (both \"" + d.to + "\")");
    d.d_m = r.Number("d", json_fields::Positive());
    d.sigma_m = r.Number("sigma", 1e-4, json_fields::Positive());
    r.WarnUnknown();
    m->distances.push_back(d);
  }
}

}  // namespace

bool SessionMeta::Find(const std::string& image_id, int* block, int* image) const {
  for (size_t b = 0; b < blocks.size(); ++b)
    for (size_t i = 0; i < blocks[b].images.size(); ++i)
      if (blocks[b].images[i].id == image_id) {
        *block = static_cast<int>(b), *image = static_cast<int>(i);
        return true;
      }
  return false;
}

SessionMeta SessionMetaFromJson(const json& doc) {
  SessionMeta m;
  Fields r(doc, "", &m.warnings);
  const std::string format = r.String("format", "");
  if (format != "cib-session/1")
    r.Fail("format", "must be \"cib-session/1\" (got " + (format.empty() ? std::string("none") : json_fields::Describe(json(format))) + ")");
  r.Has("scene");  // the scene's name (render, station): known, not needed
  m.camera = json_fields::ReadCamera<MeasureError>(r.Raw("camera"), "camera", &m.warnings);
  const json& blocks = r.Array("blocks", true);
  if (blocks.empty()) r.Fail("blocks", "must list at least one block (got an empty array)");
  std::map<std::string, std::string> image_field, block_field;
  for (size_t b = 0; b < blocks.size(); ++b) {
    const std::string f = Indexed("blocks", b);
    BlockMeta bm = ReadBlock(blocks[b], f, &m.warnings, &image_field);
    const auto [it, fresh] = block_field.emplace(bm.id, f);
    if (!fresh) throw MeasureError(f + ".id", "\"" + bm.id + "\" is also " + it->second);
    m.blocks.push_back(std::move(bm));
  }
  ReadTargets(r.Array("targets", false), &m);
  ReadDistances(r.Array("distances", false), &m);
  r.WarnUnknown();
  return m;
}

SessionMeta ReadSessionMeta(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / "session.json").string();
  std::ifstream in(path);
  if (!in) throw MeasureError(path, "cannot open the session metadata");
  std::stringstream text;
  text << in.rdbuf();
  return SessionMetaFromJson(json_fields::Parse<MeasureError>(text.str(), path));
}

adjust::Pose<double> NominalPose(const BlockMeta& b, double alpha_deg) {
  using adjust::DegToRad;
  return adjust::CircularPose<double>(DegToRad(b.omega_deg), DegToRad(b.phi_deg), DegToRad(b.kappa_deg), b.radius_m,
                                      b.height_m, DegToRad(alpha_deg), 0.0, 0.0);
}

}  // namespace cib::measure
