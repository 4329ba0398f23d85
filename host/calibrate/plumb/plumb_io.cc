// Files of the plumb-line calibration: see plumb_io.h.
#include "calibrate/plumb/plumb_io.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "adjust/project.h"
#include "render/scene_io.h"

namespace cib::calibrate::plumb {

using adjust::CameraIntrinsics;
using nlohmann::json;

CameraIntrinsics ReadCameraFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  json doc;
  try {
    doc = json::parse(ss.str());
  } catch (const json::parse_error& e) {
    throw std::runtime_error(path + ": not valid JSON: " + e.what());
  }
  if (!doc.is_object() || !doc.contains("camera"))
    throw std::runtime_error(path + ": camera: missing (a cib-project/1 document or a JSON object with \"camera\")");
  if (doc.value("format", "") == "cib-project/1") return adjust::ParseProject(ss.str()).camera;
  // Any other document: validate its camera with the project parser, in a minimal project around it.
  json camera = doc.at("camera");
  if (camera.is_object()) camera.erase("estimate");
  const json wrapper = {{"format", "cib-project/1"},
                        {"camera", camera},
                        {"blocks", json::array({{{"id", "F"},
                                                 {"type", "free"},
                                                 {"images", json::array({{{"id", "I"}, {"omega", 0}, {"phi", 0},
                                                                          {"kappa", 0}, {"X0", 0}, {"Y0", 0},
                                                                          {"Z0", 0}}})}}})},
                        {"observations", json::array()}};
  return adjust::ParseProject(wrapper.dump()).camera;
}

void WritePlumbTruth(const CameraIntrinsics& camera, const PlumbRenderOptions& o,
                     const std::vector<PlumbImageTruth>& images, const std::string& path) {
  json doc = {{"format", "cib-plumb-truth/1"},
              {"camera", render::CameraToJson(camera)},
              {"render",
               {{"lines_per_image", o.lines_per_image},
                {"extent", o.extent},
                {"length", o.length},
                {"tilt_deg", o.tilt_deg},
                {"width_px", o.width_px},
                {"dark_lines", o.dark_lines},
                {"background_grey", o.background_grey},
                {"line_grey", o.line_grey},
                {"noise_grey", o.noise_grey},
                {"blur_px", o.blur_px},
                {"seed", o.seed}}},
              {"images", json::array()}};
  for (const auto& im : images) {
    json lines = json::array();
    for (const auto& l : im.lines)
      lines.push_back({{"id", l.id},
                       {"alpha_deg", adjust::RadToDeg(l.alpha_rad)},
                       {"d_px", l.d_px},
                       {"sag_px", l.sag_px},
                       {"s_min_px", l.s_min_px},
                       {"s_max_px", l.s_max_px}});
    doc["images"].push_back({{"file", im.file}, {"roll_deg", im.roll_deg}, {"lines", lines}});
  }
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << doc.dump(1) << "\n";
}

json PlumbSolutionToJson(const PlumbSolution& s) {
  json sigma = json::object();
  for (const auto& [name, v] : s.sigma) sigma[name] = v;
  json cov = json::array(), cor = json::array();
  for (size_t a = 0; a < s.estimated.size(); ++a) {
    json rc = json::array(), rr = json::array();
    for (size_t b = 0; b < s.estimated.size(); ++b) {
      rc.push_back(s.sigma.at(s.estimated[a]) * s.sigma.at(s.estimated[b]) * s.correlation(a, b));
      rr.push_back(s.correlation(a, b));
    }
    cov.push_back(rc);
    cor.push_back(rr);
  }
  json fixed = {"c", "cx", "cy", "a", "b"};
  for (const auto& n : PlumbParameterNames())
    if (!s.sigma.count(n)) fixed.push_back(n);
  json lines = json::array();
  double sum2 = 0;
  int n = 0;
  std::set<std::string> images;
  for (const auto& l : s.lines) {
    lines.push_back({{"line", l.name},
                     {"alpha_deg", adjust::RadToDeg(l.alpha_rad)},
                     {"d_px", l.d_px},
                     {"points", l.residual_px.size()},
                     {"rms_px", l.rms_px},
                     {"bow_px", l.bow_px},
                     {"left_out", l.left_out}});
    images.insert(l.image);
    if (l.left_out) continue;
    for (double v : l.residual_px) sum2 += v * v;
    n += static_cast<int>(l.residual_px.size());
  }
  return {{"format", "cib-camera/1"},
          {"method", "plumb"},
          {"camera", render::CameraToJson(s.camera)},
          {"estimated", s.estimated},
          {"fixed", fixed},
          {"fixed_why", "plumb lines cannot determine c, cx, cy, a, b: they are the input camera's"},
          {"sigma", sigma},
          {"covariance", cov},
          {"correlation", cor},
          {"sigma0", s.sigma0},
          {"redundancy", s.redundancy},
          {"rms_px", std::sqrt(sum2 / std::max(1, n))},
          {"images", images.size()},
          {"observations", s.observations},
          {"coverage", s.coverage},
          {"lines", lines},
          {"warnings", s.warnings}};
}

}  // namespace cib::calibrate::plumb
