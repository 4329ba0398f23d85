// Monte-Carlo runs of Okamoto's simulated test (okamoto_scenario.h) summarised as the spec's
// `cib-simulation/1` document for scenario "okamoto" (../shared/spec/project-format.md): the body of
// `cib simulate okamoto --depth M --photography simultaneous|non-simultaneous --runs N --seed S`.
// Adjusts with the reference adjustment of okamoto_reference.h until the engine takes refraction.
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
};

// Runs and summarises; throws std::invalid_argument("depth: ...", "runs: ...") on bad options.
// check_points.sigma_m is the RMS of the check-point errors over all runs, sigma_um the same at
// picture scale f / (H + h) = 0.15 m / 500 m. Adds "paper": the printed values of the table of the
// same depth and photography (Table 3's sigma_Z as 0.135 m, its picture-scale value), when there is one.
nlohmann::json RunOkamotoSimulation(const OkamotoSimulationOptions& options);

}  // namespace cib::adjust::refraction

#endif
