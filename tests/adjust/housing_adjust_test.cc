// The engine with a flat-port housing (project extension `housing`, docs/refraction.md): the
// camera sits in a housing under water and sees every point through the port. Observations are
// generated through the port by the refraction library's forward projection (ProjectThroughFlatPort)
// for the circular blocks of the thesis simulation and for a free block. Adjusted with the housing:
// sigma0 ~ 1 and point errors consistent with their covariance; without it: a clear misfit; indices
// 1: the straight-ray adjustment; distance and n_water estimated within 3 sigma; bad fields named.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>

#include <nlohmann/json.hpp>

#include "adjustment.h"
#include "project.h"
#include "refraction_jet.h"
#include "residuals.h"
#include "simulate_housing.h"

namespace cib::adjust {
namespace {

// The true port: 12 mm from the projection centre to the inner glass, 8 mm of acrylic, sea water.
refraction::FlatPort TruePort(double n_glass = 1.49, double n_water = 1.337) {
  return refraction::FlatPort{Eigen::Vector3d(0.0, 0.0, -1.0), 0.012, 0.008, n_glass, n_water};
}

std::string HousingJson(const refraction::FlatPort& port, const std::string& extra = "") {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                R"({"type": "flat-port", "normal": [0, 0, -1], "distance": %.17g, "thickness": %.17g, )"
                R"("n_glass": %.17g, "n_water": %.17g%s})",
                port.distance_m, port.glass_thickness_m, port.n_glass, port.n_water, extra.c_str());
  return buf;
}

// Through the file format: the housing (or "null") parsed by project_io.
Project WithHousing(Project p, const std::string& housing_json) {
  nlohmann::json doc = nlohmann::json::parse(ProjectToJson(p));
  doc["housing"] = nlohmann::json::parse(housing_json);
  return ParseProject(doc.dump());
}

struct Scene {
  Project project;  // without a housing; observations through the true port
  std::vector<std::array<double, 3>> truth;  // per point of project.points
};

// Two circular blocks of the thesis simulation (smaller: 16 images each), the camera in a housing:
// initial values at the truth, observations through the port.
Scene CircularScene(const refraction::FlatPort& port, double noise_px, uint64_t seed = 3) {
  HeikkinenScenario hs;
  hs.images_per_block = 16;
  hs.noise_px = noise_px;
  hs.seed = seed;
  const HeikkinenTruth truth = MakeHeikkinenScene(hs);
  std::mt19937_64 rng(seed);
  Scene s{MakeHeikkinenHousingProject(hs, truth, port, rng), {}};
  for (const PointSpec& pt : s.project.points) s.truth.push_back({pt.xyz_m[0], pt.xyz_m[1], pt.xyz_m[2]});
  return s;
}

// A free block (a diver's or an ROV's camera): a 3 x 2 strip of images 0.12-0.16 m apart looking down
// at 40 targets scattered 1.9-2.6 m below, the first 6 of them fixed control; initial values of the
// others off by 2 cm, of the poses by 0.3 deg and 1 cm.
Scene FreeScene(const refraction::FlatPort& port, double noise_px, uint64_t seed = 5) {
  Scene s;
  Project& p = s.project;
  p.camera.width = 1280, p.camera.height = 1024, p.camera.c = 1400.0;
  p.camera.cx = 639.5, p.camera.cy = 511.5;
  p.sigma_px = noise_px > 0.0 ? noise_px : 1.0;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> across(-0.3, 0.3), depth(-2.6, -1.9);
  for (int k = 0; k < 40; ++k) {
    s.truth.push_back({across(rng), 0.7 * across(rng), depth(rng)});
    PointSpec ps;
    ps.id = "T" + std::to_string(k);
    ps.has_xyz = true;
    ps.control = k < 6;  // sigma 0: fixed
    for (int c = 0; c < 3; ++c) ps.xyz_m[c] = s.truth.back()[c] + (ps.control ? 0.0 : 0.02 * gauss(rng));
    p.points.push_back(ps);
  }
  BlockSpec b;
  b.id = "F";
  b.circular = false;
  std::vector<Pose<double>> poses;
  for (int i = 0; i < 6; ++i) {
    // omega, phi, kappa (deg), X0, Y0, Z0 (m): the truth
    const double t[6] = {2.0 * (i / 3) - 1.0, 1.0 * (i % 3 - 1), 5.0 * i,
                         0.12 * (i % 3 - 1), 0.16 * (i / 3) - 0.08, 0.05 * i};
    poses.push_back(FreePose(DegToRad(t[0]), DegToRad(t[1]), DegToRad(t[2]), t[3], t[4], t[5]));
    ImageSpec im;
    im.id = "F" + std::to_string(i);
    double* init[6] = {&im.omega_deg, &im.phi_deg, &im.kappa_deg, &im.x0_m, &im.y0_m, &im.z0_m};
    for (int c = 0; c < 6; ++c) *init[c] = t[c] + (c < 3 ? 0.3 : 0.01) * gauss(rng);
    b.images.push_back(im);
  }
  p.blocks.push_back(b);
  ObserveThroughFlatPort(port, poses, s.truth, noise_px, rng, &p);
  return s;
}

AdjustOptions Options() {
  AdjustOptions o;
  o.staged_fallback = false;
  return o;
}

// Solves; true when it converged with sigma0 in [lo, hi].
::testing::AssertionResult SolvesWithSigma0(Adjustment* adj, double lo, double hi, SolveReport* rep) {
  *rep = adj->Solve();
  if (!rep->converged) return ::testing::AssertionFailure() << "not converged: " << rep->message;
  const double s0 = adj->statistics().sigma0;
  if (!(s0 >= lo && s0 <= hi))
    return ::testing::AssertionFailure() << "sigma0 " << s0 << " not in [" << lo << ", " << hi << "]";
  return ::testing::AssertionSuccess();
}

// e^T C^-1 e / m over the free coordinates of all points jointly (e: errors against the truth, C:
// their joint a-posteriori covariance sigma0^2 Q from the dense reference, m: their number): ~1,
// +- sqrt(2 / m), when the errors are consistent with the statistics. Jointly, because the errors
// of one realization share a common part (the datum's: scale, block rotation), which the average of
// per-point ratios would not average out.
double JointNormalisedError(const Adjustment& adj, const Scene& s) {
  Eigen::MatrixXd q;
  std::vector<std::array<double, 3>> r;
  adj.DenseReference(&q, &r);
  std::vector<int> cols;
  std::vector<double> err;
  for (size_t k = 0; k < s.truth.size(); ++k) {
    const int param = adj.ParamIndex(adj.point_params(static_cast<int>(k)));
    for (int c = 0; c < 3; ++c) {
      const int col = adj.FullColumn(param, c);
      if (col < 0) continue;  // fixed (control)
      cols.push_back(col);
      err.push_back(adj.point_params(static_cast<int>(k))[c] - s.truth[k][c]);
    }
  }
  const int m = static_cast<int>(cols.size());
  Eigen::MatrixXd cov(m, m);
  Eigen::VectorXd e(m);
  const double s0 = adj.statistics().sigma0;
  for (int i = 0; i < m; ++i) {
    e[i] = err[i];
    for (int j = 0; j < m; ++j) cov(i, j) = s0 * s0 * q(cols[i], cols[j]);
  }
  return e.dot(cov.ldlt().solve(e)) / m;
}

TEST(HousingAdjust, CircularBlockThroughThePortIsConsistent) {
  const Scene s = CircularScene(TruePort(), 0.2);
  ASSERT_GT(s.project.observations.size(), 500u);
  Adjustment adj(WithHousing(s.project, HousingJson(TruePort())), Options());
  SolveReport rep;
  ASSERT_TRUE(SolvesWithSigma0(&adj, 0.85, 1.15, &rep));
  const double q = JointNormalisedError(adj, s);
  EXPECT_GT(q, 0.75);  // m ~ 600: 1 +- 0.06
  EXPECT_LT(q, 1.3);
  // The result echoes the (fixed) housing.
  const nlohmann::json res = project::ResultDocument(adj.MakeResult(rep));
  EXPECT_EQ(res["housing"]["type"], "flat-port");
  EXPECT_DOUBLE_EQ(res["housing"]["n_water"].get<double>(), 1.337);
  std::cout << "circular, housing: sigma0 " << adj.statistics().sigma0 << ", joint e'C^-1e/m " << q << "\n";
}

TEST(HousingAdjust, CircularBlockWithoutTheHousingIsBiased) {
  const Scene s = CircularScene(TruePort(), 0.2);
  Adjustment adj(s.project, Options());  // straight rays
  adj.Solve();
  // The port bends every ray towards the axis by about 1/n_water: with the camera fixed the
  // straight-ray model cannot absorb it.
  EXPECT_GT(adj.statistics().sigma0, 5.0);
  const double q = JointNormalisedError(adj, s);
  EXPECT_GT(q, 25.0);  // errors > 5 of their sigma
  std::cout << "circular, straight rays: sigma0 " << adj.statistics().sigma0 << ", joint e'C^-1e/m " << q << "\n";
}

TEST(HousingAdjust, IndicesOneAreTheStraightRayAdjustment) {
  const refraction::FlatPort unit = TruePort(1.0, 1.0);
  const Scene s = CircularScene(unit, 0.2);  // straight rays
  Adjustment with(WithHousing(s.project, HousingJson(unit)), Options());
  Adjustment without(s.project, Options());
  ASSERT_TRUE(with.Solve().converged);
  ASSERT_TRUE(without.Solve().converged);
  EXPECT_NEAR(with.statistics().sigma0, without.statistics().sigma0, 1e-9);
  for (size_t k = 0; k < s.truth.size(); ++k)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(with.point_params(static_cast<int>(k))[c], without.point_params(static_cast<int>(k))[c], 1e-9);
  for (int b = 0; b < 2; ++b)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(with.block_params(b)[c], without.block_params(b)[c], 1e-9);
}

TEST(HousingAdjust, FreeBlockThroughThePort) {
  const Scene s = FreeScene(TruePort(), 0.2);
  ASSERT_GT(s.project.observations.size(), 5u * s.project.points.size());
  Adjustment adj(WithHousing(s.project, HousingJson(TruePort())), Options());
  SolveReport rep;
  ASSERT_TRUE(SolvesWithSigma0(&adj, 0.8, 1.25, &rep));
  const double q = JointNormalisedError(adj, s);
  EXPECT_GT(q, 0.5);  // m = 102: 1 +- 0.14
  EXPECT_LT(q, 1.6);
  Adjustment straight(s.project, Options());
  straight.Solve();
  EXPECT_GT(straight.statistics().sigma0, 3.0 * adj.statistics().sigma0);
  std::cout << "free, housing: sigma0 " << adj.statistics().sigma0 << " (straight rays "
            << straight.statistics().sigma0 << "), joint e'C^-1e/m " << q << "\n";
}

TEST(HousingAdjust, PointsWithoutCoordinatesStartFromTheStraightIntersection) {
  // Initial values of points without coordinates come from straight rays (the port ignored): in the
  // free block they are close enough for the adjustment through the port to converge.
  Scene s = FreeScene(TruePort(), 0.2);
  for (PointSpec& ps : s.project.points) ps.has_xyz = ps.has_xyz && ps.control;
  Adjustment adj(WithHousing(s.project, HousingJson(TruePort())), Options());
  SolveReport rep;
  ASSERT_TRUE(SolvesWithSigma0(&adj, 0.8, 1.25, &rep));
  double worst = 0.0;
  for (size_t k = 0; k < s.truth.size(); ++k) {
    const double* x = adj.point_params(static_cast<int>(k));
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(x[c] - s.truth[k][c]));
  }
  EXPECT_LT(worst, 0.05);  // m, at 2 m with a 0.24 m base
}

TEST(HousingAdjust, EstimatesDistanceAndWaterIndex) {
  const refraction::FlatPort truth = TruePort();
  const Scene s = CircularScene(truth, 0.2, 11);
  refraction::FlatPort start = truth;
  start.distance_m = 0.015;
  start.n_water = 1.30;
  Adjustment adj(WithHousing(s.project, HousingJson(start, R"(, "estimate": ["distance", "n_water"])")), Options());
  ASSERT_NE(adj.housing_params(), nullptr);
  SolveReport rep;
  ASSERT_TRUE(SolvesWithSigma0(&adj, 0.85, 1.15, &rep));
  const double* h = adj.housing_params();
  const double s_d = adj.Sigma(h, 0), s_n = adj.Sigma(h, 3);
  ASSERT_GT(s_d, 0.0);
  ASSERT_GT(s_n, 0.0);
  EXPECT_EQ(adj.Sigma(h, 1), 0.0);  // thickness and n_glass held
  EXPECT_EQ(h[1], truth.glass_thickness_m);
  EXPECT_LT(std::abs(h[0] - truth.distance_m), 3.0 * s_d) << "distance " << h[0] << " +- " << s_d;
  EXPECT_LT(std::abs(h[3] - truth.n_water), 3.0 * s_n) << "n_water " << h[3] << " +- " << s_n;
  EXPECT_LT(s_n, 0.01);  // the index is well determined by a circular block
  const nlohmann::json res = project::ResultDocument(adj.MakeResult(rep));
  EXPECT_DOUBLE_EQ(res["housing"]["distance"].get<double>(), h[0]);
  EXPECT_DOUBLE_EQ(res["housing"]["n_water"].get<double>(), h[3]);
  EXPECT_DOUBLE_EQ(res["housing"]["sigma"]["n_water"].get<double>(), s_n);
  EXPECT_DOUBLE_EQ(res["housing"]["sigma"]["distance"].get<double>(), s_d);
  EXPECT_DOUBLE_EQ(res["housing"]["thickness"].get<double>(), truth.glass_thickness_m);
  std::cout << "estimated distance " << h[0] << " +- " << s_d << " m, n_water " << h[3] << " +- " << s_n << "\n";
}

TEST(HousingAdjust, SelfCalibrationThroughAFixedPort) {
  // The port model ends in the collinearity (linear in c), so the camera can be estimated with a
  // fixed housing: c starts 1 % off and comes back.
  const Scene s = CircularScene(TruePort(), 0.2, 17);
  Project p = WithHousing(s.project, HousingJson(TruePort()));
  const double c_true = p.camera.c;
  p.camera.c = 1.01 * c_true;
  p.camera_estimate = {"c"};
  Adjustment adj(p, Options());
  SolveReport rep;
  ASSERT_TRUE(SolvesWithSigma0(&adj, 0.85, 1.15, &rep));
  const double s_c = adj.Sigma(adj.intrinsics(), 0);
  ASSERT_GT(s_c, 0.0);
  EXPECT_LT(std::abs(adj.intrinsics()[0] - c_true), 3.0 * s_c) << "c " << adj.intrinsics()[0] << " +- " << s_c;
}

TEST(HousingAdjust, ProjectRoundTripKeepsTheHousing) {
  const Scene s = FreeScene(TruePort(), 0.0);
  const Project p = WithHousing(s.project, HousingJson(TruePort(), R"(, "estimate": ["n_water"])"));
  ASSERT_TRUE(p.housing.present);
  const Project q = ParseProject(ProjectToJson(p));
  ASSERT_TRUE(q.housing.present);
  EXPECT_EQ(q.housing.port.distance_m, 0.012);
  EXPECT_EQ(q.housing.port.glass_thickness_m, 0.008);
  EXPECT_EQ(q.housing.port.n_glass, 1.49);
  EXPECT_EQ(q.housing.port.n_water, 1.337);
  EXPECT_TRUE(q.housing.estimate_n_water);
  EXPECT_FALSE(q.housing.estimate_distance);
  EXPECT_TRUE(q.warnings.empty()) << q.warnings.front();
  const Project none = ParseProject(ProjectToJson(s.project));
  EXPECT_FALSE(none.housing.present);
}

TEST(HousingAdjust, MalformedHousingNamesTheField) {
  const Scene s = FreeScene(TruePort(), 0.0);
  const struct {
    const char* housing;
    const char* field;
  } cases[] = {
      {R"({"type": "dome", "distance": 0.01, "thickness": 0.005, "n_glass": 1.49})", "housing.type"},
      {R"({"distance": 0.01, "thickness": 0.005, "n_glass": 1.49})", "housing.type"},
      {R"({"type": "flat-port", "thickness": 0.005, "n_glass": 1.49})", "housing.distance"},
      {R"({"type": "flat-port", "distance": -0.01, "thickness": 0.005, "n_glass": 1.49})", "housing.distance"},
      {R"({"type": "flat-port", "distance": 0.01, "thickness": -0.005, "n_glass": 1.49})", "housing.thickness"},
      {R"({"type": "flat-port", "distance": 0.01, "thickness": "thin", "n_glass": 1.49})", "housing.thickness"},
      {R"({"type": "flat-port", "distance": 0.01, "thickness": 0.005, "n_glass": 0.5})", "housing.n_glass"},
      {R"({"type": "flat-port", "distance": 0.01, "thickness": 0.005, "n_glass": 1.49, "n_water": 0})",
       "housing.n_water"},
      {R"({"type": "flat-port", "normal": [0, 0], "distance": 0.01, "thickness": 0.005, "n_glass": 1.49})",
       "housing.normal"},
      {R"({"type": "flat-port", "normal": [0, 0, 1], "distance": 0.01, "thickness": 0.005, "n_glass": 1.49})",
       "housing.normal"},
      {R"({"type": "flat-port", "distance": 0.01, "thickness": 0.005, "n_glass": 1.49, "estimate": ["n_glass"]})",
       "housing.estimate[0]"},
      {R"({"type": "flat-port", "distance": 0.01, "thickness": 0.005, "n_glass": 1.49, "estimate": "n_water"})",
       "housing.estimate"},
      {R"("flat-port")", "housing"},
  };
  for (const auto& c : cases) {
    try {
      WithHousing(s.project, c.housing);
      ADD_FAILURE() << "accepted " << c.housing;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), c.field) << c.housing << " -> " << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
  // A housing with a water-surface interface is refused (one or the other).
  Project p = s.project;
  p.interface_json = R"({"type": "plane", "normal": [0, 0, 1], "offset": 0, "n": 1.333})";
  try {
    WithHousing(p, HousingJson(TruePort()));
    ADD_FAILURE() << "a housing with an interface was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "housing") << e.what();
  }
  // Estimating the housing together with the camera is refused.
  p = s.project;
  p.camera_estimate = {"c"};
  try {
    Adjustment adj(WithHousing(p, HousingJson(TruePort(), R"(, "estimate": ["distance"])")), Options());
    ADD_FAILURE() << "housing and camera estimated together were accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "housing.estimate") << e.what();
  }
}

TEST(HousingAdjust, PointsBehindThePortAreRejectedWithTheReason) {
  Scene s = FreeScene(TruePort(), 0.0);
  // A port 1.95 m in front of the camera: the shallowest targets are "behind" it in the lower images
  // (the images step up by 5 cm) and seen in the others.
  refraction::FlatPort deep = TruePort();
  deep.distance_m = 1.95;
  Adjustment adj(WithHousing(s.project, HousingJson(deep)), Options());
  int rejected = 0;
  for (size_t o = 0; o < s.project.observations.size(); ++o)
    if (adj.refraction_status(static_cast<int>(o)) == refraction::RefractionStatus::kPointBehindPort) ++rejected;
  EXPECT_GT(rejected, 0);
  EXPECT_LT(rejected, static_cast<int>(s.project.observations.size()));
}

}  // namespace
}  // namespace cib::adjust
