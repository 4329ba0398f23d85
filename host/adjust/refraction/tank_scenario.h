// A circular imaging block over water (the station on the rim of a tank): issue 7, "A circular-block
// scenario over water". The scene as a cib-project/1 document plus its truth, shared by the reference
// adjustment (tank_reference.h, straight on Ceres) and the engine's run (tank_engine.h, `cib simulate
// tank`).
//
// Geometry (object frame of the spec, Y up): the bar of radius 0.5 m turns about Y in 36 steps of
// 10 deg; the camera (c = 1400 px, 1280 x 1024 px) looks radially outwards and 30 deg down
// (omega0 = 90 deg, phi0 = -120 deg, kappa0 = 0 in R(omega, phi, kappa) M_i). The water surface is the
// plane Y = -0.8 m (n = 1.333); 216 targets lie under it on a ring, 72 azimuths x 3, radial distance
// 1.8 / 2.5 / 3.2 m, depth 0.2 / 0.5 / 0.9 m below the surface. Every 9th target is a control point
// (fixed, 24 of them); the rest are check points. Image noise 0.2 px (the thesis's level). Initial
// values: the truth perturbed by 0.5 deg (angles), 5 mm (radius) and 2 cm (check points).
#ifndef CIB_ADJUST_REFRACTION_TANK_SCENARIO_H
#define CIB_ADJUST_REFRACTION_TANK_SCENARIO_H

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "surfaces.h"

namespace cib::adjust::refraction {

struct TankTarget {
  std::string id;
  std::array<double, 3> xyz_m;  // truth
  bool control;
};

struct TankScenario {
  nlohmann::json project;                // cib-project/1 (block "T", images "T-00".."T-35", interface plane)
  std::array<double, 4> block_true;      // omega0, phi0, kappa0 (rad), r (m)
  std::vector<double> alpha_true_rad;    // per image
  std::vector<TankTarget> targets;       // same order as project["points"]
  PlaneSurface surface;
  double noise_px = 0.2;
  int observations = 0;
};

constexpr double kTankCameraPx = 1400.0, kTankWidthPx = 1280.0, kTankHeightPx = 1024.0;
constexpr double kTankRadiusM = 0.5;

// Builds the scenario (deterministic for a seed). noise_px 0 gives exact observations (sigma 1 px).
TankScenario MakeTankScenario(std::uint64_t seed = 1, double noise_px = 0.2);

// The truth as a small `cib-truth/1` document (block, images' alpha, points), written beside the
// project by `cib simulate tank --write-project DIR`.
nlohmann::json TankTruthJson(const TankScenario& scenario);

}  // namespace cib::adjust::refraction

#endif
