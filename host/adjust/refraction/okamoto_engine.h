// Okamoto's simulated stereopair (okamoto_scenario.h) adjusted by the ENGINE (host/adjust, the
// Adjustment of `cib adjust`): the project document is read by the engine's parser and solved with
// its statistics, exactly as `cib adjust project.json` would. The reference adjustment of
// okamoto_reference.h solves the same data directly on Ceres; `cib simulate okamoto` runs both and
// reports how far they agree. Library cib_refraction_sim (links the engine).
#ifndef CIB_ADJUST_REFRACTION_OKAMOTO_ENGINE_H
#define CIB_ADJUST_REFRACTION_OKAMOTO_ENGINE_H

#include <string>

#include "okamoto_reference.h"

namespace cib::adjust::refraction {

// The scenario's project with the interface replaced for a ray model: the wave as simulated (kWave),
// a flat surface at the mean height (kFlat), or none (kStraight). amplitude_sigma_m goes to the
// interface's "amplitude_sigma" (non-simultaneous photography; 0: hard constraint).
std::string OkamotoProjectJson(const OkamotoScenario& scenario, OkamotoRayModel model = OkamotoRayModel::kWave,
                               double amplitude_sigma_m = 0.001);

// Adjusts with the engine. Fills the same result as the reference; ab_estimate holds the images'
// wave blocks (per image with per_image, else the common block twice). max_iterations as in
// AdjustOptions.
OkamotoAdjustmentResult AdjustOkamotoEngine(const OkamotoScenario& scenario,
                                            OkamotoRayModel model = OkamotoRayModel::kWave,
                                            double amplitude_sigma_m = 0.001);

}  // namespace cib::adjust::refraction

#endif
