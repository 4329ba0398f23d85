// Simulated observations through a flat-port housing (housing.h): the thesis simulation's circular
// blocks (simulate_heikkinen.h) or any scene, observed by a camera in a housing under water. Used by
// the tests (tests/adjust/housing_adjust_test.cc) and the benchmark (tools/bench/adjust/bench_housing.cc).
#ifndef CIB_ADJUST_SIMULATE_HOUSING_H
#define CIB_ADJUST_SIMULATE_HOUSING_H

#include <array>
#include <random>
#include <vector>

#include "housing.h"
#include "project.h"
#include "simulate_heikkinen.h"

namespace cib::adjust {

// Replaces the observations of `project` by the projections of the true points (per point of
// project->points) through `port` from the true poses (per image, blocks in order), plus Gaussian
// noise of noise_px; observations outside the frame or behind the port are left out. Sigma: the
// project's sigma_px.
void ObserveThroughFlatPort(const refraction::FlatPort& port, const std::vector<Pose<double>>& poses,
                            const std::vector<std::array<double, 3>>& truth, double noise_px, std::mt19937_64& rng,
                            Project* project);

// The true poses of a thesis-simulation scene (per image of block I, then II).
std::vector<Pose<double>> HeikkinenPoses(const HeikkinenScenario& s, const HeikkinenTruth& truth);

// The thesis simulation observed through `port`: initial values at the truth (the points' xyz are
// the true coordinates), the scale distance kept, tie points seen in fewer than 2 images left out.
// The project has no `housing` yet (the caller adds it, or adjusts with straight rays).
Project MakeHeikkinenHousingProject(const HeikkinenScenario& s, const HeikkinenTruth& truth,
                                    const refraction::FlatPort& port, std::mt19937_64& rng);

}  // namespace cib::adjust

#endif  // CIB_ADJUST_SIMULATE_HOUSING_H
