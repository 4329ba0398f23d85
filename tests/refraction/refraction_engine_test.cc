// Refraction through the ENGINE (host/adjust's Adjustment, as `cib adjust` runs it): per-image wave
// coefficients of non-simultaneous photography with Okamoto's amplitude constraint, the engine
// against the reference adjustment on the same data, the cib-simulation/1 documents of `cib simulate
// okamoto` and `cib simulate tank`, and the circular block over a tank with and without the model.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "adjustment.h"
#include "okamoto_engine.h"
#include "okamoto_simulation.h"
#include "tank_engine.h"

namespace cib::adjust::refraction {
namespace {

double Amplitude(const double* ab, int j, int m) { return std::hypot(ab[j], ab[m + j]); }

TEST(PerImageWaves, NoiseFreeNonSimultaneousPairRecoversEachImagesWave) {
  // The right photograph 5 s after the left: its waves have other phases (the short one a quarter
  // turn on). Both start from the left image's coefficients; the engine finds each image's own.
  OkamotoOptions o;
  o.noise_um = 0.0;
  o.simultaneous = false;
  const OkamotoScenario sc = MakeOkamotoScenario(o);
  AdjustOptions opts;
  opts.staged_fallback = false;
  Adjustment adj(ParseProject(OkamotoProjectJson(sc)), opts);
  const SolveReport rep = adj.Solve();
  ASSERT_TRUE(rep.converged) << rep.message;
  for (size_t k = 0; k < sc.points.size(); ++k)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(adj.point_params(static_cast<int>(k))[c], sc.points[k].xyz_m[c], 1e-6);
  for (int i = 0; i < 2; ++i) {
    const double* ab = adj.interface_image_params(0, i);
    ASSERT_NE(ab, nullptr);
    const WaveSurface& w = sc.images[i].wave;
    for (int j = 0; j < 2; ++j) {
      EXPECT_NEAR(ab[j], w.waves[j].a_m, 1e-6) << "image " << i << " wave " << j;
      EXPECT_NEAR(ab[2 + j], w.waves[j].b_m, 1e-6) << "image " << i << " wave " << j;
    }
  }
  // The two images' short waves really differ (the test would pass trivially otherwise).
  EXPECT_GT(std::abs(sc.images[0].wave.waves[1].a_m - sc.images[1].wave.waves[1].a_m), 0.1);
  // cib-result/1: per-image coefficients with their sigmas and amplitudes.
  const nlohmann::json res = project::ResultDocument(adj.MakeResult(rep));
  const nlohmann::json& ims = res["interface"]["images"];
  ASSERT_EQ(ims.size(), 2u);
  EXPECT_EQ(ims[1]["id"], "R");
  EXPECT_NEAR(ims[1]["waves"][0]["b"].get<double>(), sc.images[1].wave.waves[0].b_m, 1e-6);
  EXPECT_TRUE(ims[1]["sigma"]["a"][0].is_number());
  EXPECT_NEAR(ims[1]["amplitude"][1].get<double>(), o.short_height_m, 1e-6);
  // The result's interface reads back as an input (its "images" are initial values).
  const InterfaceModel back = ParseInterface(res["interface"]);
  ASSERT_EQ(back.images.size(), 2u);
  EXPECT_EQ(InterfaceWaveBlock(back, "R")[2], ims[1]["waves"][0]["b"].get<double>());
}

TEST(PerImageWaves, AmplitudeConstraintHolds) {
  // Noisy pair: a hard constraint makes the amplitudes equal; without it (a sigma of 10 m) they
  // differ by the noise of each image's estimate.
  OkamotoOptions o;
  o.simultaneous = false;
  o.seed = 5;
  const OkamotoScenario sc = MakeOkamotoScenario(o);
  double gap[2] = {0, 0};
  for (int hard = 0; hard < 2; ++hard) {
    AdjustOptions opts;
    opts.staged_fallback = false;
    Adjustment adj(ParseProject(OkamotoProjectJson(sc, OkamotoRayModel::kWave, hard ? 0.0 : 10.0)), opts);
    ASSERT_TRUE(adj.Solve().converged);
    EXPECT_NEAR(adj.statistics().sigma0, 1.0, 0.12);
    const double* l = adj.interface_image_params(0, 0);
    const double* r = adj.interface_image_params(0, 1);
    for (int j = 0; j < 2; ++j) gap[hard] = std::max(gap[hard], std::abs(Amplitude(l, j, 2) - Amplitude(r, j, 2)));
    // Two constraint rows (one per harmonic) are observations of the adjustment.
    int constraints = 0;
    for (const Term& t : adj.terms()) constraints += t.label.find(".amplitude") != std::string::npos;
    EXPECT_EQ(constraints, 2);
  }
  EXPECT_LT(gap[1], 1e-5) << "hard constraint";
  EXPECT_GT(gap[0], 10.0 * gap[1]) << "free amplitudes";
}

TEST(OkamotoEngine, AgreesWithTheReferenceAdjustment) {
  // Same data, same model and weights: the engine and the reference reach the same minimum.
  for (bool simultaneous : {true, false}) {
    OkamotoOptions o;
    o.simultaneous = simultaneous;
    o.seed = 11;
    const OkamotoScenario sc = MakeOkamotoScenario(o);
    const OkamotoAdjustmentResult e = AdjustOkamotoEngine(sc);
    const OkamotoAdjustmentResult r = AdjustOkamotoReference(sc);
    ASSERT_TRUE(e.converged);
    ASSERT_TRUE(r.converged);
    ASSERT_EQ(e.points_m.size(), r.points_m.size());
    double worst = 0.0;
    for (size_t k = 0; k < e.points_m.size(); ++k) worst = std::max(worst, std::abs(e.points_m[k] - r.points_m[k]));
    EXPECT_LT(worst, 1e-4) << (simultaneous ? "simultaneous" : "non-simultaneous");
    EXPECT_NEAR(e.sigma0, r.sigma0, 1e-3);
  }
}

TEST(OkamotoSimulation, WritesACibSimulationDocumentWithinThirtyPercentOfTheTable) {
  OkamotoSimulationOptions s;
  s.depth_m = 20.0;
  s.simultaneous = false;
  s.runs = 3;
  s.with_straight = true;
  const nlohmann::json j = RunOkamotoSimulation(s);
  EXPECT_EQ(j["format"], "cib-simulation/1");
  EXPECT_EQ(j["scenario"], "okamoto");
  EXPECT_EQ(j["adjustment"], "engine");
  EXPECT_EQ(j["photography"], "non-simultaneous");
  EXPECT_EQ(j["converged_runs"], 3);
  EXPECT_EQ(j["paper"]["table"], "7");
  for (int k = 0; k < 3; ++k) {
    const double ratio = j["paper"]["ratio"][k];
    EXPECT_GT(ratio, 0.7) << k;
    EXPECT_LT(ratio, 1.3) << k;
    EXPECT_NEAR(j["check_points"]["sigma_um"][k].get<double>(),
                j["check_points"]["sigma_m"][k].get<double>() * 0.15 / 500.0 * 1e6, 1e-9);
    // The reference adjustment of the same data agrees.
    EXPECT_NEAR(j["reference"]["check_points"]["sigma_m"][k].get<double>(), j["check_points"]["sigma_m"][k].get<double>(),
                1e-4);
  }
  EXPECT_LT(j["reference"]["max_point_difference_m"].get<double>(), 1e-4);
  EXPECT_LT(j["max_amplitude_difference_m"].get<double>(), 0.01);  // sigma 1 mm
  // Straight rays on the same data are far worse in height.
  EXPECT_GT(j["straight_rays"]["check_points"]["sigma_m"][2].get<double>(), 2.0 * j["check_points"]["sigma_m"][2].get<double>());
  s.runs = 0;
  EXPECT_THROW(RunOkamotoSimulation(s), std::invalid_argument);
}

TEST(TankEngine, WithoutTheModelABiasWithItConsistentStatistics) {
  const TankScenario sc = MakeTankScenario(4, 0.2);
  const TankEngineResult with = AdjustTankEngine(sc, true);
  const TankEngineResult without = AdjustTankEngine(sc, false);
  ASSERT_TRUE(with.converged);
  EXPECT_GT(with.observations, 500);
  EXPECT_NEAR(with.sigma0, 1.0, 0.15);
  // Check-point errors within their own a-posteriori sigmas.
  EXPECT_NEAR(with.normalized_rms, 1.0, 0.25);
  EXPECT_GT(with.within_3sigma, 0.97);
  for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(with.check_mean_m[k]), 4.0 * with.check_rms_m[k] / std::sqrt(with.check_points) + 1e-4);
  EXPECT_LT(std::abs(with.radius_error_m), 1e-3);
  // Without it: the apparent depth (targets too high), a misfit, errors far beyond their sigmas.
  EXPECT_GT(without.sigma0, 3.0);
  EXPECT_GT(without.check_mean_m[1], 0.1);
  EXPECT_GT(without.normalized_rms, 5.0);
}

TEST(TankSimulation, WritesBothModels) {
  TankSimulationOptions o;
  o.runs = 2;
  const nlohmann::json j = RunTankSimulation(o);
  EXPECT_EQ(j["format"], "cib-simulation/1");
  EXPECT_EQ(j["scenario"], "tank");
  EXPECT_EQ(j["with_refraction"]["converged_runs"], 2);
  EXPECT_LT(j["with_refraction"]["check_points"]["sigma_m"][1].get<double>(),
            0.1 * j["without_refraction"]["check_points"]["sigma_m"][1].get<double>());
  EXPECT_GT(j["slowdown_per_iteration"].get<double>(), 0.0);
  o.runs = 0;
  EXPECT_THROW(RunTankSimulation(o), std::invalid_argument);
}

}  // namespace
}  // namespace cib::adjust::refraction
