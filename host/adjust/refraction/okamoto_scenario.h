// The simulated test of Okamoto (seed 001, "Test with simulation models", Tables 1-7) as a
// cib-project/1 document: a stereopair of two-media aerial photographs over a superposed wave
// surface, 231 underwater points on a grid at depth h, 10 of them control points. The `cib simulate
// okamoto` command (later) adjusts it repeatedly and compares the check points with the truth.
//
// Choices the paper leaves open (each documented in docs/refraction.md, "Okamoto scenario"):
//  * object frame = Okamoto's ground frame: X, Y horizontal, Z up; mean water surface Z = 0, so the
//    interface is {"type": "wave", "normal": [0, 0, 1], "offset": 0}; points on the sea floor Z = -h;
//  * true orientation read off Tables 2-7 (the adjusted values scatter about round numbers):
//    left  phi 3 deg, omega -4 deg, kappa -7 deg, X0 30 m, Y0 -30 m, Z0 = 500 - h - 25 m;
//    right phi -6 deg, omega 5 deg, kappa 6 deg, X0 310 m, Y0 15 m, Z0 = 500 - h + 10 m
//    (the tables' Z0 of -25 m and +10 m read as deviations from the flying height H + h = 500 m above
//    the bottom), angles in the thesis convention R(omega, phi, kappa) of camera_model.h;
//  * f = 150 mm on a 230 mm format, expressed in 10 um pixels (c = 15000 px, 23000 x 23000 px), so
//    the photo noise of 10 um is 1 px;
//  * waves: wavelengths from the deep-water dispersion relation L = g T^2 / (2 pi) (T = 15 s: 351 m;
//    T = 4 s: 25.0 m); amplitude A = Hw (the tables' adjusted sqrt(a^2 + b^2) scatter about Hw, not
//    about Hw / 2 as eq. 3 would give), phase a = 0, b = A (the tables' a ~ 0, b ~ A), direction
//    kappa~ = 30 deg from X (known, as in the paper);
//  * grid: 11 x 21 points, X = 185 +- 130 m along the base (26 m spacing), Y = -40 +- 230 m across
//    it (23 m spacing), filling the overlap of the two photographs (a stereo model is longer across
//    the base than along it); control points the 4 corners, the 4 edge midpoints and 2 inner points
//    on the centre line across the base;
//  * non-simultaneous photography: the right photograph 5 s after the left, each harmonic advanced
//    by its phase 2 pi dt / T (per-image a_j, b_j).
#ifndef CIB_ADJUST_REFRACTION_OKAMOTO_SCENARIO_H
#define CIB_ADJUST_REFRACTION_OKAMOTO_SCENARIO_H

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "surfaces.h"

namespace cib::adjust::refraction {

struct OkamotoOptions {
  double depth_m = 10.0;       // water depth h (5, 10, 20 in Tables 2-7)
  bool simultaneous = true;    // false: non-simultaneous photography (Tables 5-7)
  std::uint64_t seed = 1;      // photo noise and initial-value perturbations
  double noise_um = 10.0;      // photo noise sigma (um); 0 gives perfect coordinates
  double long_height_m = 1.33, long_period_s = 15.0;   // long wave Hw, T
  double short_height_m = 0.14, short_period_s = 4.0;  // short wave Hw, T
  double amplitude_per_height = 1.0;  // A = factor * Hw (see header; 0.5 is eq. 3's definition)
  double wave_direction_deg = 30.0;   // kappa~ (from X towards Y)
  double delay_s = 5.0;               // non-simultaneous: right photograph after the left
  double index = 1.333;               // refractive index of the water
  // Point grid on the sea floor (object frame, m): nx along the base (X) times ny across (Y).
  int grid_nx = 11, grid_ny = 21;
  double grid_center_m[2] = {185.0, -40.0};
  double grid_half_m[2] = {130.0, 230.0};
};

struct OkamotoImageTruth {
  std::string id;                              // "L" or "R"
  double omega_deg, phi_deg, kappa_deg;        // thesis convention
  double x0_m, y0_m, z0_m;
  WaveSurface wave;                            // the surface at this exposure
};

struct OkamotoPointTruth {
  std::string id;
  double xyz_m[3];
  bool control;
};

struct OkamotoScenario {
  nlohmann::json project;                  // cib-project/1
  std::vector<OkamotoImageTruth> images;   // true orientations and surfaces
  std::vector<OkamotoPointTruth> points;   // true coordinates
  int observations = 0;
  int rejected = 0;                        // rays the ray model could not form (none expected)
};

constexpr double kOkamotoFocalPx = 15000.0;   // 150 mm in 10 um pixels
constexpr double kOkamotoPixelUm = 10.0;

// Builds the scenario. Deterministic for given options.
OkamotoScenario MakeOkamotoScenario(const OkamotoOptions& options);

}  // namespace cib::adjust::refraction

#endif
