#include "render/scene.h"

#include <cmath>
#include <cstdio>
#include <set>

#include "render/coded_marker.h"

namespace cib::render {

void CheckScene(const Scene& scene) {
  const auto& cam = scene.camera;
  if (cam.width <= 0 || cam.height <= 0) throw SceneError("camera.width", "image size must be positive");
  if (!(cam.c > 0)) throw SceneError("camera.c", "camera constant must be positive");
  if (!(cam.a > 0)) throw SceneError("camera.a", "affinity must be positive");
  if (scene.blocks.empty()) throw SceneError("blocks", "at least one block is needed");
  std::set<std::string> ids;
  for (size_t i = 0; i < scene.blocks.size(); ++i) {
    const auto& b = scene.blocks[i];
    const std::string f = "blocks[" + std::to_string(i) + "]";
    if (b.id.empty()) throw SceneError(f + ".id", "empty");
    if (b.stops <= 0 || b.stops > 1000) throw SceneError(f + ".stops", "must be 1..1000");
    if (!(b.radius_m >= 0)) throw SceneError(f + ".radius", "must be >= 0");
    if (!ids.insert(b.id).second) throw SceneError(f + ".id", "duplicate block id " + b.id);
  }
  ids.clear();
  std::set<int> codes;
  for (size_t i = 0; i < scene.field.targets.size(); ++i) {
    const auto& t = scene.field.targets[i];
    const std::string f = "targets[" + std::to_string(i) + "]";
    if (t.id.empty()) throw SceneError(f + ".id", "empty");
    if (!ids.insert(t.id).second) throw SceneError(f + ".id", "duplicate point id " + t.id);
    const double n = std::sqrt(t.normal[0] * t.normal[0] + t.normal[1] * t.normal[1] + t.normal[2] * t.normal[2]);
    if (std::abs(n - 1.0) > 1e-6) throw SceneError(f + ".normal", "must be a unit vector");
    if (!(t.diameter_m > 0)) throw SceneError(f + ".diameter", "must be positive");
    if (t.kind == TargetKind::kCoded) {
      if (!IsUsableCode(t.code))
        throw SceneError(f + ".code", "ArUco id " + std::to_string(t.code) +
                                          " is not one of the usable codes (DICT_4X4_1000 with a white centre)");
      if (!codes.insert(t.code).second) throw SceneError(f + ".code", "duplicate code " + std::to_string(t.code));
    }
  }
  for (size_t i = 0; i < scene.field.distances.size(); ++i) {
    const auto& d = scene.field.distances[i];
    const std::string f = "distances[" + std::to_string(i) + "]";
    if (!ids.count(d.from)) throw SceneError(f + ".from", "unknown point " + d.from);
    if (!ids.count(d.to)) throw SceneError(f + ".to", "unknown point " + d.to);
  }
  if (scene.imaging.noise_grey < 0) throw SceneError("imaging.noise_grey", "must be >= 0");
  if (scene.imaging.blur_px < 0) throw SceneError("imaging.blur_px", "must be >= 0");
}

double NominalAlphaDeg(const BlockPlan& block, int stop) { return block.start_deg + stop * block.step_deg; }

adjust::Pose<double> BlockPose(const BlockPlan& block, double alpha_deg) {
  using adjust::DegToRad;
  return adjust::CircularPose<double>(DegToRad(block.omega_deg), DegToRad(block.phi_deg), DegToRad(block.kappa_deg),
                                      block.radius_m, block.height_m, DegToRad(alpha_deg), 0.0, 0.0);
}

project::SessionSubject SessionSubjectOf(const Scene& scene) {
  project::SessionSubject s;
  s.name = scene.name;
  s.camera = scene.camera;
  for (const BlockPlan& b : scene.blocks) s.blocks.push_back(b.nominal);
  s.field = scene.field;
  return s;
}

std::string ImageId(const BlockPlan& block, int stop) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%02d", stop);
  return block.id + "-" + buf;
}

}  // namespace cib::render
