// A circular imaging block over water, adjusted with and without the flat-surface ray model: the
// station's own use of refraction (issue 7, "A circular-block scenario over water"). Reference on
// Ceres with the ray policies of this library, until the engine integrates them.
//
// Geometry (object frame of the spec, Y up): the bar of radius 0.5 m turns about Y in 36 steps of
// 10 deg; the camera (c = 1400 px, 1280 x 1024 px) looks radially outwards and 30 deg down
// (omega0 = 90 deg, phi0 = -120 deg, kappa0 = 0 in R(omega, phi, kappa) M_i). The water surface is the
// plane Y = -0.8 m (n = 1.333); 216 targets lie under it on a ring, 72 azimuths x 3, radial distance
// 1.8 / 2.5 / 3.2 m, depth 0.2 / 0.5 / 0.9 m below the surface. Every 9th target is a control point
// (fixed, 24 of them); the rest are check points. Image noise 0.2 px (the thesis's level).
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
