// The spec's `interface` object (../shared/spec/project-format.md, "Refraction (two media)") read into
// the surfaces of surfaces.h, and the layout of the interface parameter block an adjustment
// estimates. The engine keeps the object verbatim (Project::interface_json) and calls this.
#ifndef CIB_ADJUST_REFRACTION_INTERFACE_IO_H
#define CIB_ADJUST_REFRACTION_INTERFACE_IO_H

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "surfaces.h"

namespace cib::adjust::refraction {

enum class InterfaceType { kNone, kPlane, kWave };

// Initial (or, when a and b are not estimated, fixed) wave coefficients of one image with per_image:
// extension `"images": [{"id": "R", "waves": [{"a": .., "b": ..}, ...]}]` of the interface object
// (the form cib-result/1 writes the adjusted per-image coefficients in). Images not listed start
// from the interface's `waves`.
struct ImageWaves {
  std::string id;
  double a_m[kMaxWaves] = {}, b_m[kMaxWaves] = {};
};

// A parsed interface. For a plane only `plane` is used, for a wave only `wave` (whose offset_m, n,
// a_j, b_j are the initial values).
struct InterfaceModel {
  InterfaceType type = InterfaceType::kNone;
  PlaneSurface plane;
  WaveSurface wave;
  bool per_image = false;  // wave only: a_j, b_j per image (non-simultaneous photography)
  std::vector<ImageWaves> images;  // per_image: initial values per image (extension "images")
  // per_image: sigma (m) of Okamoto's constraint sqrt(a_ij^2 + b_ij^2) = sqrt(a_1j^2 + b_1j^2) between
  // images, a weighted observation (extension "amplitude_sigma"; 0: hard, see kHardAmplitudeSigma).
  double amplitude_sigma_m = 0.001;
  bool estimate_offset = false, estimate_n = false, estimate_a = false, estimate_b = false;
  // Extension (plane only): "normal" in `estimate` adjusts the surface's tilt; the engine uses two
  // tilt angles (refracted_ray.h, TiltedPlaneRay).
  bool estimate_normal = false;
};

// Sigma standing for a hard amplitude constraint ("amplitude_sigma": 0), and the weighted one the
// engine solves first before tightening to a smaller sigma.
constexpr double kHardAmplitudeSigma = 1e-6;
constexpr double kSoftAmplitudeSigma = 1e-3;

// Parses `interface` (null -> kNone). Throws std::invalid_argument("interface.<field>: <problem>").
// Unknown fields are ignored with a line appended to *warnings (may be null). "n" defaults to 1.333.
InterfaceModel ParseInterface(const nlohmann::json& j, std::vector<std::string>* warnings = nullptr);
// The inverse, for writers (simulators): a cib-project/1 `interface` value.
nlohmann::json InterfaceToJson(const InterfaceModel& model);

// Interface parameter block of an adjustment:
//   plane: [H, n]
//   wave:  [H, n, a_1 .. a_m, b_1 .. b_m]   (m = wave.count)
// With per_image, each image has its own block (H and n in every block are then tied by holding
// them constant or by the engine sharing them; the simple choice is a common [H, n] block and a
// per-image [a..., b...] block, see InterfaceWaveBlock below).
std::vector<double> InterfaceBlock(const InterfaceModel& model);
// Indices of the entries of InterfaceBlock that are held fixed (not in `estimate`), for a
// ceres::SubsetManifold; all indices when nothing is estimated.
std::vector<int> InterfaceBlockConstantIndices(const InterfaceModel& model);
// The wave coefficients alone, [a_1 .. a_m, b_1 .. b_m]: the per-image block of non-simultaneous
// photography (Okamoto Tables 5-7).
std::vector<double> InterfaceWaveBlock(const InterfaceModel& model);
// The same for one image with per_image: its entry of `images` if listed, else the common `waves`.
std::vector<double> InterfaceWaveBlock(const InterfaceModel& model, const std::string& image_id);

}  // namespace cib::adjust::refraction

#endif
