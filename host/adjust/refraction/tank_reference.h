// A circular imaging block over water, adjusted with and without the flat-surface ray model: the
// station's own use of refraction (issue 7, "A circular-block scenario over water"). Reference on
// Ceres with the ray policies of this library.
//
// The scene (geometry, control, noise, initial values) is tank_scenario.h's; the engine's run of the
// same document is tank_engine.h.
#ifndef CIB_ADJUST_REFRACTION_TANK_REFERENCE_H
#define CIB_ADJUST_REFRACTION_TANK_REFERENCE_H

#include <cstdint>

namespace cib::adjust::refraction {

struct TankAdjustmentResult {
  bool converged = false;
  double sigma0 = 0.0;                  // with sigma_px = the true noise: ~1 when the model is right
  double check_rms_m[3] = {0, 0, 0};    // RMS of (estimate - truth) over the check points
  double check_mean_m[3] = {0, 0, 0};   // mean: the bias a missing model leaves
  double radius_error_m = 0.0;          // estimated minus true bar radius
  int observations = 0, check_points = 0;
};

// Simulates the block (seeded noise, initial values perturbed) and adjusts it, with the flat ray
// model (refract = true) or with straight rays.
TankAdjustmentResult AdjustTankReference(bool refract, std::uint64_t seed = 1, double noise_px = 0.2);

}  // namespace cib::adjust::refraction

#endif
