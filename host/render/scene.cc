#include "render/scene.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "common/camera_json.h"
#include "common/json_fields.h"

#include "render/coded_marker.h"

namespace cib::render {

const char* TargetKindName(TargetKind kind) {
  switch (kind) {
    case TargetKind::kCoded: return "coded";
    case TargetKind::kUncoded: return "uncoded";
    case TargetKind::kRetro: return "retro";
  }
  return "?";
}

namespace {

using json_fields::Bounds;
using json_fields::Describe;

void Require(double v, const Bounds& b, const std::string& field) {
  if (!b.Contains(v)) throw SceneError(field, b.Text() + " (got " + Describe(v) + ")");
}

void CheckCamera(const adjust::CameraIntrinsics& cam) {
  if (cam.width < 1 || cam.width > json_fields::kMaxImageSidePx)
    throw SceneError("camera.width", "must be a whole number in 1 .. " + std::to_string(json_fields::kMaxImageSidePx) +
                                         " (got " + std::to_string(cam.width) + ")");
  if (cam.height < 1 || cam.height > json_fields::kMaxImageSidePx)
    throw SceneError("camera.height", "must be a whole number in 1 .. " + std::to_string(json_fields::kMaxImageSidePx) +
                                          " (got " + std::to_string(cam.height) + ")");
  Require(cam.c, json_fields::Positive(), "camera.c");
  Require(cam.a, json_fields::Positive(), "camera.a");
  const double rest[] = {cam.cx, cam.cy, cam.b, cam.k1, cam.k2, cam.k3, cam.p1, cam.p2};
  const char* names[] = {"cx", "cy", "b", "k1", "k2", "k3", "p1", "p2"};
  for (int i = 0; i < 8; ++i)
    if (!std::isfinite(rest[i])) throw SceneError(std::string("camera.") + names[i], "must be finite (got " + Describe(rest[i]) + ")");
}

void CheckImaging(const Imaging& im) {
  Require(im.noise_grey, json_fields::Within(0, 255), "imaging.noise_grey");
  Require(im.blur_px, json_fields::NonNegative(), "imaging.blur_px");
  Require(im.motion_blur_px, json_fields::NonNegative(), "imaging.motion_blur_px");
  // The gain is 1 + N(0, sigma): beyond 0.5 a frame in twenty would have no light at all.
  Require(im.exposure_sigma, json_fields::Within(0, 0.5), "imaging.exposure_sigma");
  Require(im.background, json_fields::Within(0, 1), "imaging.background");
  Require(im.white_grey, {0.0, 255.0, true, false}, "imaging.white_grey");
}

void CheckBlock(const BlockPlan& b, const std::string& f) {
  if (b.id.empty()) throw SceneError(f + ".id", "must not be empty");
  if (b.stops < 1 || b.stops > kMaxStops)
    throw SceneError(f + ".stops", "must be a whole number in 1 .. " + std::to_string(kMaxStops) + " (got " + std::to_string(b.stops) + ")");
  for (double v : {b.omega_deg, b.phi_deg, b.kappa_deg, b.height_m, b.start_deg})
    if (!std::isfinite(v)) throw SceneError(f, "angles and height must be finite (got " + Describe(v) + ")");
  // Radius 0 (the camera on the axis) renders, but a session of it cannot be measured: the
  // session.json it gives is refused by `cib measure` (a circular block needs a bar).
  Require(b.radius_m, json_fields::Within(0, 100), f + ".radius");
  Require(std::abs(b.step_deg), {0.0, 360.0, true, false}, f + ".step");
  Require(b.alpha_jitter_deg, json_fields::Within(0, 90), f + ".alpha_jitter");
  Require(b.nominal.radius_m, json_fields::Within(0, 100), f + ".nominal.radius");
  for (double v : {b.nominal.omega_deg, b.nominal.phi_deg, b.nominal.kappa_deg})
    if (!std::isfinite(v)) throw SceneError(f + ".nominal", "angles must be finite (got " + Describe(v) + ")");
}

void CheckTarget(const Target& t, const std::string& f) {
  if (t.id.empty()) throw SceneError(f + ".id", "must not be empty");
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(t.center[k])) throw SceneError(f + ".center[" + std::to_string(k) + "]", "must be finite (got " + Describe(t.center[k]) + ")");
  const double n = std::sqrt(t.normal[0] * t.normal[0] + t.normal[1] * t.normal[1] + t.normal[2] * t.normal[2]);
  if (!(std::abs(n - 1.0) <= 1e-6)) throw SceneError(f + ".normal", "must be a unit vector (length " + Describe(n) + ")");
  Require(t.diameter_m, {0.0, 100.0, true, false}, f + ".diameter");
  if (t.kind == TargetKind::kCoded && !IsUsableCode(t.code))
    throw SceneError(f + ".code", "ArUco id " + std::to_string(t.code) +
                                      " is not one of the usable codes (DICT_4X4_1000 with a white centre; docs/measure.md)");
}

}  // namespace

void CheckScene(const Scene& scene) {
  CheckCamera(scene.camera);
  CheckImaging(scene.imaging);
  if (scene.blocks.empty()) throw SceneError("blocks", "at least one block is needed");
  std::map<std::string, std::string> ids;
  for (size_t i = 0; i < scene.blocks.size(); ++i) {
    const std::string f = "blocks[" + std::to_string(i) + "]";
    CheckBlock(scene.blocks[i], f);
    const auto [it, fresh] = ids.emplace(scene.blocks[i].id, f);
    if (!fresh) throw SceneError(f + ".id", "\"" + scene.blocks[i].id + "\" is also " + it->second);
  }
  ids.clear();
  std::map<int, std::string> codes;
  for (size_t i = 0; i < scene.targets.size(); ++i) {
    const auto& t = scene.targets[i];
    const std::string f = "targets[" + std::to_string(i) + "]";
    CheckTarget(t, f);
    const auto [it, fresh] = ids.emplace(t.id, f);
    if (!fresh) throw SceneError(f + ".id", "\"" + t.id + "\" is also " + it->second);
    if (t.kind == TargetKind::kCoded) {
      const auto [ct, cfresh] = codes.emplace(t.code, f);
      if (!cfresh) throw SceneError(f + ".code", "code " + std::to_string(t.code) + " is also " + ct->second);
    }
  }
  for (size_t i = 0; i < scene.poles.size(); ++i) {
    const auto& p = scene.poles[i];
    const std::string f = "poles[" + std::to_string(i) + "]";
    for (double v : {p.x, p.z, p.y_bottom, p.y_top})
      if (!std::isfinite(v)) throw SceneError(f, "position and extent must be finite (got " + Describe(v) + ")");
    Require(p.radius_m, {0.0, 100.0, true, false}, f + ".radius");
    if (!(p.y_top > p.y_bottom)) throw SceneError(f + ".top", "must be above bottom (" + Describe(p.y_top) + " <= " + Describe(p.y_bottom) + ")");
  }
  for (size_t i = 0; i < scene.distances.size(); ++i) {
    const auto& d = scene.distances[i];
    const std::string f = "distances[" + std::to_string(i) + "]";
    if (!ids.count(d.from)) throw SceneError(f + ".from", "\"" + d.from + "\" is not one of the targets");
    if (!ids.count(d.to)) throw SceneError(f + ".to", "\"" + d.to + "\" is not one of the targets");
    if (d.from == d.to) throw SceneError(f + ".to", "a distance needs two different points (both \"" + d.to + "\")");
    Require(d.d_m, json_fields::Positive(), f + ".d");
    Require(d.sigma_m, json_fields::Positive(), f + ".sigma");
  }
}

std::vector<std::string> SceneWarnings(const Scene& scene) {
  std::vector<std::string> w = json_fields::CameraWarnings(scene.camera, "camera");
  std::map<std::string, const Target*> by_id;
  for (const Target& t : scene.targets) by_id[t.id] = &t;
  for (size_t i = 0; i < scene.distances.size(); ++i) {
    const Distance& d = scene.distances[i];
    const Target* a = by_id.at(d.from);
    const Target* b = by_id.at(d.to);
    const double true_m = std::sqrt(std::pow(a->center[0] - b->center[0], 2) + std::pow(a->center[1] - b->center[1], 2) +
                                    std::pow(a->center[2] - b->center[2], 2));
    if (std::abs(true_m - d.d_m) > 10.0 * d.sigma_m)
      w.push_back("distances[" + std::to_string(i) + "].d: " + Describe(d.d_m) + " m, but the targets are " +
                  Describe(true_m) + " m apart (more than 10 sigma)");
  }
  return w;
}

double NominalAlphaDeg(const BlockPlan& block, int stop) { return block.start_deg + stop * block.step_deg; }

adjust::Pose<double> BlockPose(const BlockPlan& block, double alpha_deg) {
  using adjust::DegToRad;
  return adjust::CircularPose<double>(DegToRad(block.omega_deg), DegToRad(block.phi_deg), DegToRad(block.kappa_deg),
                                      block.radius_m, block.height_m, DegToRad(alpha_deg), 0.0, 0.0);
}

std::string ImageId(const BlockPlan& block, int stop) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%02d", stop);
  return block.id + "-" + buf;
}

}  // namespace cib::render
