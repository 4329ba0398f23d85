// Okamoto's simulated stereopair: the document's shape, and its observations agree with the ray
// model at the true values (noise-free) to rounding.
#include "okamoto_scenario.h"

#include <gtest/gtest.h>

#include "interface_io.h"
#include "refraction_jet.h"
#if CIB_HAVE_ADJUST
#include "project.h"
#endif

namespace cib::adjust::refraction {
namespace {

TEST(OkamotoScenario, DocumentHasThePapersShape) {
  for (double depth : {5.0, 10.0, 20.0}) {
    OkamotoOptions o;
    o.depth_m = depth;
    const OkamotoScenario sc = MakeOkamotoScenario(o);
    EXPECT_EQ(sc.points.size(), 231u);
    int control = 0;
    for (const auto& p : sc.points) control += p.control;
    EXPECT_EQ(control, 10);
    EXPECT_EQ(sc.rejected, 0) << "every point is seen in both photographs";
    EXPECT_EQ(sc.observations, 462);
    EXPECT_EQ(sc.project["format"], "cib-project/1");
    EXPECT_EQ(sc.project["observations"].size(), 462u);
    const InterfaceModel m = ParseInterface(sc.project["interface"]);
    EXPECT_EQ(m.type, InterfaceType::kWave);
    EXPECT_EQ(m.wave.count, 2);
    EXPECT_NEAR(2.0 * M_PI / m.wave.waves[0].k_rad_per_m, 351.2, 0.1);  // g T^2 / 2 pi, T = 15 s
    EXPECT_NEAR(2.0 * M_PI / m.wave.waves[1].k_rad_per_m, 24.97, 0.01);  // T = 4 s
    EXPECT_FALSE(m.per_image);
    // Flying height H + h = 500 m above the bottom (nominal; the tables' Z0 deviations added).
    EXPECT_NEAR(sc.images[0].z0_m + depth, 475.0, 1e-12);
#if CIB_HAVE_ADJUST
    const cib::adjust::Project p = cib::adjust::ParseProject(sc.project.dump());
    EXPECT_EQ(p.points.size(), 231u);
    EXPECT_EQ(p.observations.size(), 462u);
#endif
  }
}

TEST(OkamotoScenario, NoiseFreeObservationsReprojectThroughTheTrueSurface) {
  OkamotoOptions o;
  o.noise_um = 0.0;
  o.simultaneous = false;
  const OkamotoScenario sc = MakeOkamotoScenario(o);
  EXPECT_TRUE(ParseInterface(sc.project["interface"]).per_image);
  // The right image's surface has moved on by 5 s: a different phase, the same amplitudes.
  const WaveSurface& wl = sc.images[0].wave;
  const WaveSurface& wr = sc.images[1].wave;
  EXPECT_GT(std::abs(wl.waves[0].b_m - wr.waves[0].b_m), 0.1);
  EXPECT_NEAR(std::hypot(wl.waves[0].a_m, wl.waves[0].b_m), std::hypot(wr.waves[0].a_m, wr.waves[0].b_m), 1e-12);
  double worst = 0.0;
  for (const auto& ob : sc.project["observations"]) {
    const int im = ob["image"] == "L" ? 0 : 1;
    const OkamotoImageTruth& t = sc.images[im];
    const Pose<double> pose = FreePose(DegToRad(t.omega_deg), DegToRad(t.phi_deg), DegToRad(t.kappa_deg), t.x0_m,
                                       t.y0_m, t.z0_m);
    const OkamotoPointTruth* pt = nullptr;
    for (const auto& p : sc.points)
      if (p.id == ob["point"]) pt = &p;
    ASSERT_NE(pt, nullptr);
    double a[2] = {t.wave.waves[0].a_m, t.wave.waves[1].a_m}, b[2] = {t.wave.waves[0].b_m, t.wave.waves[1].b_m};
    double x, y;
    RefractionStatus st;
    ASSERT_TRUE(ProjectThroughWave(pose, pt->xyz_m, 0.0, t.wave.n, a, b, t.wave, kOkamotoFocalPx, &x, &y, &st));
    const double cx = (23000.0 - 1.0) / 2.0;
    worst = std::max(worst, std::hypot(cx + x - ob["u"].get<double>(), cx - y - ob["v"].get<double>()));
  }
  EXPECT_LT(worst, 1e-8);
}

TEST(OkamotoScenario, RefractionIsLargeEnoughToMatter) {
  // The reason for H + h = 500 m: ignoring the water moves the image points by many pixels (10 um).
  OkamotoOptions o;
  o.noise_um = 0.0;
  const OkamotoScenario sc = MakeOkamotoScenario(o);
  const OkamotoImageTruth& t = sc.images[0];
  const Pose<double> pose = FreePose(DegToRad(t.omega_deg), DegToRad(t.phi_deg), DegToRad(t.kappa_deg), t.x0_m, t.y0_m,
                                     t.z0_m);
  double worst = 0.0;
  for (const auto& p : sc.points) {
    double pc[3], xs = 0, ys = 0, xr = 0, yr = 0;
    PointInCamera(pose, p.xyz_m, pc);
    ProjectCollinear(kOkamotoFocalPx, pc, &xs, &ys);
    double a[2] = {t.wave.waves[0].a_m, t.wave.waves[1].a_m}, b[2] = {t.wave.waves[0].b_m, t.wave.waves[1].b_m};
    RefractionStatus st;
    ASSERT_TRUE(ProjectThroughWave(pose, p.xyz_m, 0.0, t.wave.n, a, b, t.wave, kOkamotoFocalPx, &xr, &yr, &st));
    worst = std::max(worst, std::hypot(xs - xr, ys - yr));
  }
  EXPECT_GT(worst, 50.0);  // px = 10 um each
}

}  // namespace
}  // namespace cib::adjust::refraction

#include "okamoto_reference.h"

namespace cib::adjust::refraction {
namespace {

TEST(OkamotoReference, NoiseFreeAdjustmentRecoversTheTruth) {
  // From perturbed initial values (1 m, 0.2 deg, wave coefficients of the left image for both), the
  // bundle through the wave surface converges onto the truth: the IFT derivatives drive a real
  // adjustment. Non-simultaneous: per-image a_j, b_j with the amplitude constraint.
  for (bool simultaneous : {true, false}) {
    OkamotoOptions o;
    o.noise_um = 0.0;
    o.simultaneous = simultaneous;
    const OkamotoScenario sc = MakeOkamotoScenario(o);
    const OkamotoAdjustmentResult r = AdjustOkamotoReference(sc);
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.check_points, 221);
    for (int k = 0; k < 3; ++k) EXPECT_LT(r.check_rms_m[k], 1e-6) << "coordinate " << k;
    const WaveSurface& right = sc.images[1].wave;
    EXPECT_NEAR(r.ab_estimate[1][2], right.waves[0].b_m, 1e-6);  // b of the long wave, right image
  }
}

TEST(OkamotoReference, NoisyAdjustmentHasUnitSigma0AndPaperLikeAccuracy) {
  // One run at 10 m depth: sigma0 ~ 1 (10 um = 1 px given), check points at the paper's level
  // (Table 3: 0.037, 0.046, 0.135 m; the Monte Carlo over 20 runs is in docs/benchmarks.md).
  OkamotoOptions o;
  o.seed = 3;
  const OkamotoAdjustmentResult r = AdjustOkamotoReference(MakeOkamotoScenario(o));
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.sigma0, 1.0, 0.1);
  EXPECT_GT(r.check_rms_m[0], 0.02);
  EXPECT_LT(r.check_rms_m[0], 0.05);
  EXPECT_GT(r.check_rms_m[2], 0.08);
  EXPECT_LT(r.check_rms_m[2], 0.18);
  EXPECT_GT(r.check_rms_m[2], 3.0 * r.check_rms_m[0]);  // "height errors about four times planimetric"
}

}  // namespace
}  // namespace cib::adjust::refraction
