// Monte-Carlo runs of Okamoto's simulated test (okamoto_scenario.h) summarised as the spec's
// `cib-simulation/1` document for scenario "okamoto" (../shared/spec/project-format.md): the body of
// `cib simulate okamoto --depth M --photography simultaneous|non-simultaneous --runs N --seed S`.
// Adjusts with the engine (okamoto_engine.h, the Adjustment of `cib adjust`) and, as a cross-check,
// with the reference adjustment of okamoto_reference.h. Library cib_refraction_sim.
#ifndef CIB_ADJUST_REFRACTION_OKAMOTO_SIMULATION_H
#define CIB_ADJUST_REFRACTION_OKAMOTO_SIMULATION_H

#include <nlohmann/json.hpp>

#include <cstdint>

#include "okamoto_scenario.h"

namespace cib::adjust::refraction {

struct OkamotoSimulationOptions {
  double depth_m = 10.0;
  bool simultaneous = true;
  int runs = 10;
  std::uint64_t seed = 1;
  bool heights_from_captions = true;  // wave heights of Tables 2-7 per depth (else the 1.33/0.14 m)
  double amplitude_sigma_m = 0.001;   // non-simultaneous: sigma of the amplitude constraint (0: hard)
  bool with_reference = true;         // also adjust with the reference (okamoto_reference.h) and compare
  bool with_straight = false;         // also adjust with straight rays (baseline of the slowdown)
};

// Runs and summarises; throws std::invalid_argument("depth: ...", "runs: ...") on bad options.
// check_points (the engine's): sigma_m is the RMS of the check-point errors over all runs, sigma_um the same at
// picture scale f / (H + h) = 0.15 m / 500 m. "reference": the same for the reference adjustment and
// the largest point difference between the two; "straight_rays": the engine without refraction on
// the same data, with the slowdown per iteration. Adds "paper": the printed values of the table of the
// same depth and photography (Table 3's sigma_Z as 0.135 m, its picture-scale value), when there is one.
nlohmann::json RunOkamotoSimulation(const OkamotoSimulationOptions& options);

}  // namespace cib::adjust::refraction

#endif
