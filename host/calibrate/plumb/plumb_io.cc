// Files of the plumb-line calibration: see plumb_io.h.
#include "calibrate/plumb/plumb_io.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "adjust/project.h"

namespace cib::calibrate::plumb {

using adjust::CameraIntrinsics;
using nlohmann::json;

json CameraToJson(const CameraIntrinsics& c) {
  return {{"width", c.width}, {"height", c.height}, {"c", c.c},   {"cx", c.cx}, {"cy", c.cy}, {"a", c.a},
          {"b", c.b},         {"k1", c.k1},         {"k2", c.k2}, {"k3", c.k3}, {"p1", c.p1}, {"p2", c.p2}};
}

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
              {"camera", CameraToJson(camera)},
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
  json matrix = json::array();
  for (int a = 0; a < s.correlation.rows(); ++a) {
    json row = json::array();
    for (int b = 0; b < s.correlation.cols(); ++b) row.push_back(s.correlation(a, b));
    matrix.push_back(row);
  }
  json lines = json::array();
  for (const auto& l : s.lines)
    lines.push_back({{"line", l.name},
                     {"alpha_deg", adjust::RadToDeg(l.alpha_rad)},
                     {"d_px", l.d_px},
                     {"points", l.residual_px.size()},
                     {"rms_px", l.rms_px},
                     {"bow_px", l.bow_px},
                     {"left_out", l.left_out}});
  return {{"format", "cib-calibration/1"},
          {"method", "plumb"},
          {"camera", CameraToJson(s.camera)},
          {"estimated", s.estimated},
          {"held_fixed", {"c", "cx", "cy", "a", "b"}},
          {"held_fixed_why", "plumb lines cannot determine c, cx, cy, a, b: they are the input camera's"},
          {"sigma", sigma},
          {"correlation", {{"names", s.estimated}, {"matrix", matrix}}},
          {"sigma0", s.sigma0},
          {"observations", s.observations},
          {"redundancy", s.redundancy},
          {"converged", s.converged},
          {"coverage", s.coverage},
          {"lines", lines},
          {"warnings", s.warnings}};
}

}  // namespace cib::calibrate::plumb
