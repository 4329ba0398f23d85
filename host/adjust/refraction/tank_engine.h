// The circular block over a tank (tank_scenario.h) adjusted by the ENGINE (host/adjust's Adjustment,
// as `cib adjust` runs it), with the flat refraction model or without (interface null): the body of
// `cib simulate tank`. Library cib_refraction_sim (links the engine).
#ifndef CIB_ADJUST_REFRACTION_TANK_ENGINE_H
#define CIB_ADJUST_REFRACTION_TANK_ENGINE_H

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

#include "tank_scenario.h"

namespace cib::adjust::refraction {

struct TankEngineResult {
  bool converged = false;
  int iterations = 0;
  double sigma0 = 0.0;
  double check_rms_m[3] = {0, 0, 0};   // RMS of (estimate - truth) over the check points
  double check_mean_m[3] = {0, 0, 0};  // mean: the bias a missing model leaves
  // Check-point errors against their own a-posteriori sigmas: sqrt(mean((e / sigma)^2)) over every
  // coordinate (~1 when the statistics are consistent) and the share with |e| < 3 sigma.
  double normalized_rms = 0.0, within_3sigma = 0.0;
  double radius_error_m = 0.0;  // estimated minus true bar radius
  int observations = 0, check_points = 0;
  double seconds = 0.0;  // the solve (with statistics)
};

// The scenario's project with (refract) or without its interface, as `cib adjust` reads it.
std::string TankProjectJson(const TankScenario& scenario, bool refract);
TankEngineResult AdjustTankEngine(const TankScenario& scenario, bool refract);

struct TankSimulationOptions {
  int runs = 10;
  std::uint64_t seed = 1;
  double noise_px = 0.2;
};

// Monte-Carlo runs with and without the model, as cib-simulation/1 (scenario "tank"):
// {"with_refraction": {...}, "without_refraction": {...}} each with check_points.sigma_m / mean_m,
// normalized_rms, within_3sigma, sigma0_mean, radius_error_mm, converged_runs, seconds_per_run,
// iterations_mean, and "slowdown_per_iteration" (seconds per iteration with / without).
// Throws std::invalid_argument("runs: ...", "noise: ...").
nlohmann::json RunTankSimulation(const TankSimulationOptions& options);

}  // namespace cib::adjust::refraction

#endif
