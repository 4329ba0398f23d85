#include "measure/session_meta.h"

#include <filesystem>
#include <fstream>

namespace cib::measure {

using nlohmann::json;

namespace {

double Num(const json& j, const std::string& key, const std::string& f, double fallback, bool required = false) {
  if (!j.contains(key)) {
    if (required) throw MeasureError(f + "." + key, "missing");
    return fallback;
  }
  if (!j.at(key).is_number()) throw MeasureError(f + "." + key, "must be a number");
  return j.at(key).get<double>();
}

std::string Str(const json& j, const std::string& key, const std::string& f) {
  if (!j.contains(key) || !j.at(key).is_string()) throw MeasureError(f + "." + key, "missing or not a string");
  return j.at(key).get<std::string>();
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
  if (!doc.is_object() || doc.value("format", std::string()) != "cib-session/1")
    throw MeasureError("format", "must be \"cib-session/1\"");
  SessionMeta m;
  if (!doc.contains("camera")) throw MeasureError("camera", "missing");
  const json& c = doc.at("camera");
  m.camera.width = static_cast<int>(Num(c, "width", "camera", 0, true));
  m.camera.height = static_cast<int>(Num(c, "height", "camera", 0, true));
  m.camera.c = Num(c, "c", "camera", 0, true);
  m.camera.cx = Num(c, "cx", "camera", 0.5 * (m.camera.width - 1));
  m.camera.cy = Num(c, "cy", "camera", 0.5 * (m.camera.height - 1));
  m.camera.a = Num(c, "a", "camera", 1);
  m.camera.b = Num(c, "b", "camera", 0);
  m.camera.k1 = Num(c, "k1", "camera", 0);
  m.camera.k2 = Num(c, "k2", "camera", 0);
  m.camera.k3 = Num(c, "k3", "camera", 0);
  m.camera.p1 = Num(c, "p1", "camera", 0);
  m.camera.p2 = Num(c, "p2", "camera", 0);
  if (!doc.contains("blocks") || !doc.at("blocks").is_array()) throw MeasureError("blocks", "missing");
  for (size_t b = 0; b < doc.at("blocks").size(); ++b) {
    const json& jb = doc.at("blocks")[b];
    const std::string f = "blocks[" + std::to_string(b) + "]";
    BlockMeta bm;
    bm.id = Str(jb, "id", f);
    bm.omega_deg = Num(jb, "omega", f, 0);
    bm.phi_deg = Num(jb, "phi", f, 0);
    bm.kappa_deg = Num(jb, "kappa", f, 0);
    bm.radius_m = Num(jb, "radius", f, 0.5);
    bm.height_m = Num(jb, "height", f, 0);
    if (!jb.contains("images") || !jb.at("images").is_array()) throw MeasureError(f + ".images", "missing");
    for (size_t i = 0; i < jb.at("images").size(); ++i) {
      const json& ji = jb.at("images")[i];
      const std::string fi = f + ".images[" + std::to_string(i) + "]";
      ImageMeta im;
      im.id = Str(ji, "id", fi);
      im.stop = static_cast<int>(Num(ji, "stop", fi, static_cast<double>(i)));
      im.alpha_deg = Num(ji, "alpha", fi, 0, true);
      im.file = ji.value("file", im.id + ".png");
      bm.images.push_back(im);
    }
    m.blocks.push_back(bm);
  }
  if (doc.contains("targets")) {
    for (size_t t = 0; t < doc.at("targets").size(); ++t) {
      const json& jt = doc.at("targets")[t];
      const std::string f = "targets[" + std::to_string(t) + "]";
      TargetMeta tm;
      tm.point = Str(jt, "point", f);
      tm.kind = Str(jt, "kind", f);
      tm.code = static_cast<int>(Num(jt, "code", f, -1));
      tm.diameter_m = Num(jt, "diameter", f, 0);
      if (tm.kind == "coded") {
        if (tm.code < 0) throw MeasureError(f + ".code", "a coded target needs its ArUco code");
        if (m.target_of_code.count(tm.code)) throw MeasureError(f + ".code", "duplicate code");
        m.target_of_code[tm.code] = static_cast<int>(m.targets.size());
      }
      m.targets.push_back(tm);
    }
  }
  if (doc.contains("distances")) {
    for (size_t i = 0; i < doc.at("distances").size(); ++i) {
      const json& jd = doc.at("distances")[i];
      const std::string f = "distances[" + std::to_string(i) + "]";
      m.distances.push_back({Str(jd, "from", f), Str(jd, "to", f), Num(jd, "d", f, 0, true), Num(jd, "sigma", f, 1e-4)});
    }
  }
  return m;
}

SessionMeta ReadSessionMeta(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / "session.json").string();
  std::ifstream in(path);
  if (!in) throw MeasureError(path, "cannot open session metadata");
  json doc;
  try {
    in >> doc;
  } catch (const json::exception& e) {
    throw MeasureError(path, std::string("not valid JSON: ") + e.what());
  }
  return SessionMetaFromJson(doc);
}

adjust::Pose<double> NominalPose(const BlockMeta& b, double alpha_deg) {
  using adjust::DegToRad;
  return adjust::CircularPose<double>(DegToRad(b.omega_deg), DegToRad(b.phi_deg), DegToRad(b.kappa_deg), b.radius_m,
                                      b.height_m, DegToRad(alpha_deg), 0.0, 0.0);
}

}  // namespace cib::measure
