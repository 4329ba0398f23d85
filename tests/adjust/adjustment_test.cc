// The engine end to end on simulated blocks: truth recovered, datum messages, free blocks,
// staged solving, data snooping, warm start, self-calibration.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "report.h"
#include "simulate_heikkinen.h"

namespace cib::adjust {
namespace {

HeikkinenScenario Small() {
  HeikkinenScenario s;
  s.points = 30;
  s.images_per_block = 15;
  s.noise_px = 0.0;
  s.seed = 11;
  return s;
}

Project SmallProject(const HeikkinenScenario& s, HeikkinenTruth* truth_out = nullptr, uint64_t seed = 1) {
  const HeikkinenTruth truth = MakeHeikkinenScene(s);
  if (truth_out) *truth_out = truth;
  std::mt19937_64 rng(seed);
  return MakeHeikkinenProject(s, truth, rng, truth_out);
}

void ExpectTruth(Adjustment& adj, const HeikkinenTruth& truth, double tol) {
  for (size_t b = 0; b < truth.blocks.size(); ++b) {
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(adj.block_params(b)[k], truth.blocks[b][k], tol) << "block " << b << " " << k;
    for (size_t i = 0; i < truth.alpha_rad[b].size(); ++i)
      EXPECT_NEAR(adj.image_params(b, i)[0], truth.alpha_rad[b][i], tol);
  }
  for (size_t k = 0; k < truth.points.size(); ++k)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(adj.point_params(k)[c], truth.points[k][c], 100 * tol);
}

TEST(Adjustment, RecoversTruthFromPerturbedStart) {
  HeikkinenScenario s = Small();
  s.perturb_angles_deg = 1.0;
  s.perturb_radius_m = 0.02;
  s.perturb_points_m = 0.1;
  HeikkinenTruth truth;
  Adjustment adj(SmallProject(s, &truth));
  const SolveReport rep = adj.Solve();
  ASSERT_TRUE(rep.converged) << rep.message;
  ExpectTruth(adj, truth, 1e-8);
}

TEST(Adjustment, RefinedModelsRecoverTruth) {
  for (BlockModel m : {BlockModel::kTilt, BlockModel::kTiltRoll}) {
    HeikkinenScenario s = Small();
    s.model = m;
    s.perturb_angles_deg = 0.5;
    HeikkinenTruth truth;
    Adjustment adj(SmallProject(s, &truth));
    ASSERT_TRUE(adj.Solve().converged);
    ExpectTruth(adj, truth, 1e-8);
    // The first image of every block keeps theta = nu = 0 (datum); the others are estimated.
    EXPECT_EQ(adj.image_params(1, 0)[1], 0.0);
    EXPECT_GT(adj.Sigma(adj.image_params(1, 1), 1), -1.0);
  }
}

TEST(Adjustment, Sigma0MatchesNoise) {
  HeikkinenScenario s = Small();
  s.noise_px = 0.5;
  Adjustment adj(SmallProject(s));
  ASSERT_TRUE(adj.Solve().converged);
  // Observation sigma = injected noise, so sigma0 ~ 1 (eq. 45).
  EXPECT_GT(adj.statistics().sigma0, 0.85);
  EXPECT_LT(adj.statistics().sigma0, 1.15);
}

TEST(Datum, NoScale) {
  Project p = SmallProject(Small());
  p.distances.clear();
  try {
    Adjustment adj(std::move(p));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "distances");
    EXPECT_NE(std::string(e.what()).find("no scale: add a distance or a control point"), std::string::npos);
  }
}

TEST(Datum, TiePointSeenOnce) {
  Project p = SmallProject(Small());
  // Keep only one observation of P005.
  bool kept = false;
  std::vector<ObservationSpec> obs;
  for (const ObservationSpec& o : p.observations) {
    if (o.point == "P005") {
      if (kept) continue;
      kept = true;
    }
    obs.push_back(o);
  }
  p.observations = obs;
  try {
    Adjustment adj(std::move(p));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "points[5]");
    EXPECT_NE(std::string(e.what()).find("P005"), std::string::npos);
  }
}

TEST(Datum, HeightOfEveryBlockIsARankDefect) {
  // The origin's height is defined by the circles; freeing the height of all blocks lets the whole
  // scene slide along Y: the numeric check names the parameter.
  HeikkinenScenario s = Small();
  s.blocks = 1;
  Project p = SmallProject(s);
  p.blocks[0].estimate_height = true;
  try {
    Adjustment adj(std::move(p));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "datum");
    EXPECT_NE(std::string(e.what()).find("I.height"), std::string::npos) << e.what();
  }
}

TEST(FreeBlocks, SameEngineAsCircular) {
  // Block I circular, the images of block II as a free block (six parameters per image).
  HeikkinenScenario s = Small();
  s.points = 60;
  HeikkinenTruth truth;
  Project p = SmallProject(s, &truth);
  BlockSpec& fb = p.blocks[1];
  fb.circular = false;
  for (size_t i = 0; i < fb.images.size(); ++i) {
    const Pose<double> pose =
        CircularPose(0.0, kPi, 0.0, truth.blocks[1][3], 0.0, truth.alpha_rad[1][i], 0.0, 0.0);
    ImageSpec& im = fb.images[i];
    // R(0, phi, 0) = Ry(phi), so the free pose of R0 * Ry(alpha) has phi = 180 + alpha; start off by a little.
    im.omega_deg = 0.2;
    im.phi_deg = 180.0 + RadToDeg(truth.alpha_rad[1][i]) - 0.2;
    im.kappa_deg = -0.1;
    im.x0_m = pose.center[0] + 0.005;
    im.y0_m = pose.center[1];
    im.z0_m = pose.center[2] - 0.005;
  }
  Adjustment adj(std::move(p));
  ASSERT_TRUE(adj.Solve().converged);
  for (size_t i = 0; i < truth.alpha_rad[1].size(); ++i) {
    const double* im = adj.image_params(1, i);
    EXPECT_NEAR(std::remainder(im[1] - kPi - truth.alpha_rad[1][i], 2 * kPi), 0.0, 1e-7);
    EXPECT_NEAR(im[3], truth.blocks[1][3] * std::cos(truth.alpha_rad[1][i]), 1e-6);
    EXPECT_NEAR(im[5], -truth.blocks[1][3] * std::sin(truth.alpha_rad[1][i]), 1e-6);
  }
  ExpectTruth(adj, HeikkinenTruth{{truth.blocks[0]}, {truth.alpha_rad[0]}, truth.points, truth.point_ids, {}}, 1e-7);
}

TEST(FreeBlocks, AloneNeedControlPoints) {
  HeikkinenScenario s = Small();
  Project p = SmallProject(s);
  for (BlockSpec& b : p.blocks) b.circular = false;
  try {
    Adjustment adj(std::move(p));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "points");
  }
}

// Every image of the thesis scene as a free image, 18 deg steps: I-05 (alpha = 90) has phi = 90 and
// II-05 phi = -90 (gimbal lock of omega, phi, kappa). The engine solves for rotation increments, so
// the adjustment works at any attitude; the result says where omega and kappa are not separable.
TEST(FreeBlocks, GimbalLockAttitudeAdjusts) {
  HeikkinenScenario s = Small();
  s.images_per_block = 20;
  s.points = 80;
  s.noise_px = 0.1;
  HeikkinenTruth truth;
  Project p = SmallProject(s, &truth, 2);
  std::vector<Pose<double>> truth_poses;
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    BlockSpec& bs = p.blocks[b];
    bs.circular = false;
    for (size_t i = 0; i < bs.images.size(); ++i) {
      const std::array<double, 4>& bl = truth.blocks[b];
      const Pose<double> pose = CircularPose(bl[0], bl[1], bl[2], bl[3], 0.0, truth.alpha_rad[b][i], 0.0, 0.0);
      truth_poses.push_back(pose);
      double om, ph, ka;
      OpkFromRotation(pose.cam_from_object, &om, &ph, &ka);
      ImageSpec& im = bs.images[i];
      // Start off by a little (the locked images too: their omega, kappa are one rotation).
      im.omega_deg = RadToDeg(om) + 0.2;
      im.phi_deg = RadToDeg(ph) - 0.1;
      im.kappa_deg = RadToDeg(ka) + 0.1;
      im.x0_m = pose.center[0] + 0.003;
      im.y0_m = pose.center[1] - 0.002;
      im.z0_m = pose.center[2];
    }
  }
  ASSERT_NEAR(p.blocks[0].images[5].phi_deg, 90.0 - 0.1, 1e-9);
  for (int k : {0, 10, 20}) {  // datum: three control points (1 cm) and the scale distance
    p.points[k].control = true;
    for (double& v : p.points[k].sigma_m) v = 0.01;
  }
  Adjustment adj(std::move(p));
  const SolveReport rep = adj.Solve();
  ASSERT_TRUE(rep.converged) << rep.message;
  EXPECT_GT(adj.statistics().sigma0, 0.8);
  EXPECT_LT(adj.statistics().sigma0, 1.2);
  // Rotations and centres near the truth (0.1 px noise, datum from 1 cm control points).
  int n = 0;
  for (int b = 0; b < 2; ++b)
    for (int i = 0; i < 20; ++i, ++n) {
      const Pose<double> got = adj.ImagePose(b, i);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got.cam_from_object.m[r][c], truth_poses[n].cam_from_object.m[r][c], 1e-3);
        EXPECT_NEAR(got.center[r], truth_poses[n].center[r], 0.02);
      }
    }
  // The locked image's phi ends within a few sigma of 90 deg: omega and kappa have no sigma there.
  const nlohmann::json j = project::ResultDocument(adj.MakeResult(rep));
  const nlohmann::json& locked = j["blocks"][0]["images"][5];
  EXPECT_TRUE(locked.value("gimbal_lock", false));
  EXPECT_TRUE(locked["sigma"]["omega"].is_null());
  EXPECT_TRUE(locked["sigma"]["kappa"].is_null());
  ASSERT_TRUE(locked["sigma"]["phi"].is_number());
  EXPECT_GT(locked["sigma"]["phi"].get<double>(), 0.0);
  EXPECT_EQ(locked["sigma_rotation"].size(), 3u);
  bool warned = false;
  for (const auto& w : j["warnings"]) warned |= w.get<std::string>().find("I-05") != std::string::npos;
  EXPECT_TRUE(warned);
  const std::string report = ReportText(adj, rep);
  EXPECT_NE(report.find("image I-05: phi"), std::string::npos) << report;
  EXPECT_NE(report.find("gimbal lock"), std::string::npos);
  // An image away from the lock: omega, phi, kappa sigmas propagated from the increment, all finite.
  const nlohmann::json& plain = j["blocks"][0]["images"][2];
  EXPECT_FALSE(plain.value("gimbal_lock", false));
  for (const char* k : {"omega", "phi", "kappa"}) {
    ASSERT_TRUE(plain["sigma"][k].is_number()) << k;
    EXPECT_GT(plain["sigma"][k].get<double>(), 0.0);
    EXPECT_LT(plain["sigma"][k].get<double>(), 0.5);
  }
}

TEST(Staged, PoorStartStillConverges) {
  HeikkinenScenario s = Small();
  s.noise_px = 0.1;
  s.perturb_angles_deg = 5.0;
  s.perturb_radius_m = 0.05;
  s.perturb_points_m = 0.3;
  HeikkinenTruth truth;
  Adjustment adj(SmallProject(s, &truth, 4));
  const SolveReport rep = adj.Solve();
  ASSERT_TRUE(rep.converged) << rep.message;
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(adj.block_params(0)[k], truth.blocks[0][k], 1e-2);
}

TEST(Snooping, RejectsAGrossError) {
  HeikkinenScenario s = Small();
  s.noise_px = 0.2;
  HeikkinenTruth truth;
  Project p = SmallProject(s, &truth, 9);
  p.observations[40].u_px += 15 * 0.2;  // 15 sigma
  AdjustOptions opt;
  opt.snooping = true;
  Adjustment adj(std::move(p), opt);
  ASSERT_TRUE(adj.Solve().converged);
  const int rejected = adj.Snoop();
  EXPECT_GE(rejected, 1);
  EXPECT_LE(rejected, 2);
  bool found = false;
  for (const Term& t : adj.terms())
    if (t.kind == TermKind::kImage && t.index == 40) found = !t.active;
  EXPECT_TRUE(found);
  // The result evaluates the rejected observation's residual against the final solution (its cost
  // function must outlive the removed residual block). How much of the 3 px error shows depends on
  // how well the point's other rays fix it; it must be a real, non-zero residual.
  const nlohmann::json j = project::ResultDocument(adj.MakeResult(SolveReport{}));
  const nlohmann::json& o = j["observations"][40];
  EXPECT_TRUE(o["rejected"].get<bool>());
  EXPECT_TRUE(o["r"].is_null());
  const double v = std::hypot(o["vx"].get<double>(), o["vy"].get<double>());
  EXPECT_TRUE(std::isfinite(v));
  EXPECT_GT(v, 0.1);
}

TEST(WarmStart, ReadsBackAResult) {
  HeikkinenScenario s = Small();
  s.noise_px = 0.1;
  Project p = SmallProject(s);
  Adjustment adj(p);
  const SolveReport rep = adj.Solve();
  ASSERT_TRUE(rep.converged);
  // Through the file form, as `cib adjust --warm-start` reads it.
  const std::string result = project::ResultToJson(adj.MakeResult(rep));
  const nlohmann::json j = nlohmann::json::parse(result);
  EXPECT_EQ(j["format"], "cib-result/1");
  EXPECT_EQ(j["observations"].size(), p.observations.size());
  Project q = p;
  project::ApplyWarmStart(project::ParseResult(result, "warm-start"), &q);
  EXPECT_NEAR(q.blocks[1].phi_deg, RadToDeg(adj.block_params(1)[1]), 1e-9);
  EXPECT_NEAR(q.points[3].xyz_m[2], adj.point_params(3)[2], 1e-12);
  Adjustment again(q);
  const SolveReport rep2 = again.Solve();
  EXPECT_TRUE(rep2.converged);
  EXPECT_LE(rep2.iterations, 2);
}

TEST(SelfCalibration, RecoversCameraConstantAndPrincipalPoint) {
  HeikkinenScenario s = Small();
  HeikkinenTruth truth;
  Project p = SmallProject(s, &truth);
  p.camera.c = 1390.0;  // wrong initial value
  p.camera.cx += 2.0;
  p.camera_estimate = {"c", "cx", "cy"};
  Adjustment adj(std::move(p));
  ASSERT_TRUE(adj.Solve().converged);
  EXPECT_NEAR(adj.intrinsics()[0], 1400.0, 1e-5);
  EXPECT_NEAR(adj.intrinsics()[1], 639.5, 1e-5);
}

}  // namespace
}  // namespace cib::adjust

namespace cib::adjust {
namespace {

// Our Schur LM (used for large problems) reaches the same minimum as Ceres.
TEST(SchurLm, SameMinimumAsCeres) {
  for (BlockModel m : {BlockModel::kBasic, BlockModel::kTiltRoll}) {
    HeikkinenScenario s = Small();
    s.noise_px = 0.3;
    s.model = m;
    s.perturb_angles_deg = 1.0;
    s.perturb_points_m = 0.1;
    const Project p = SmallProject(s);
    AdjustOptions a, b;
    a.minimizer = AdjustOptions::Minimizer::kCeres;
    b.minimizer = AdjustOptions::Minimizer::kSchurLm;
    Adjustment ca(p, a), cb(p, b);
    ASSERT_TRUE(ca.Solve().converged);
    const SolveReport rb = cb.Solve();
    ASSERT_TRUE(rb.converged) << rb.message;
    EXPECT_FALSE(rb.staged);
    for (int blk = 0; blk < 2; ++blk)
      for (int k = 0; k < 4; ++k) EXPECT_NEAR(ca.block_params(blk)[k], cb.block_params(blk)[k], 1e-8);
    for (size_t k = 0; k < p.points.size(); ++k)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(ca.point_params(k)[c], cb.point_params(k)[c], 2e-6);  // << 1 mm sigma
    EXPECT_NEAR(ca.statistics().sigma0, cb.statistics().sigma0, 1e-6);
  }
}

}  // namespace
}  // namespace cib::adjust
