// Self-calibration of the whole camera model (c, cx, cy, a, b, k1, k2, k3, p1, p2): the analytic
// Jacobian against numeric differentiation, the "estimate" list's errors, recovery of
// every parameter within 3 sigma on a free-block network and on a circular block, the Schur
// statistics against the dense reference, and the result's "camera" object.
#include <cmath>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "circular_analytic_cost.h"
#include "free_image_poses.h"
#include "free_image_rotation.h"
#include "observation_costs.h"
#include "residuals.h"
#include "self_calibrated_cost.h"
#include "simulate_heikkinen.h"

namespace cib::adjust {
namespace {

// A strongly distorted camera: barrel k1 (about -21 px at the corners), pincushion k2, k3, decentring
// p1, p2 (about 1 px), affinity and skew (a few tenths of a pixel), principal point off the centre.
CameraIntrinsics DistortedCamera() {
  CameraIntrinsics cam;
  cam.width = 1280;
  cam.height = 1024;
  cam.c = 1402.0;
  cam.cx = 641.3;
  cam.cy = 510.2;
  cam.a = 1.0004;
  cam.b = 3e-4;
  cam.k1 = -4e-8;
  cam.k2 = 3e-14;
  cam.k3 = -1e-20;
  cam.p1 = 1.5e-6;
  cam.p2 = -1e-6;
  return cam;
}

// The ideal camera an adjustment starts from.
CameraIntrinsics NominalCamera() {
  CameraIntrinsics cam;
  cam.width = 1280;
  cam.height = 1024;
  cam.c = 1400.0;
  cam.cx = 639.5;
  cam.cy = 511.5;
  return cam;
}

std::vector<std::string> AllTen() {
  return std::vector<std::string>(CameraParameterNames(), CameraParameterNames() + kCameraParameterCount);
}

// Numeric central difference of every Jacobian column of a cost function; step per block coordinate.
// Block free_pose (if >= 0) is a free image: its steps go through FreeImagePlus (rotation increment).
void ExpectJacobianMatchesNumeric(const ceres::CostFunction& cost, std::vector<std::vector<double>> params,
                                  const std::vector<std::vector<double>>& steps, double rel_tol,
                                  int free_pose = -1) {
  const int nb = static_cast<int>(params.size());
  std::vector<const double*> ptrs(nb);
  for (int b = 0; b < nb; ++b) ptrs[b] = params[b].data();
  std::vector<std::vector<double>> jac(nb);
  std::vector<double*> jptr(nb);
  for (int b = 0; b < nb; ++b) {
    jac[b].assign(2 * params[b].size(), 0.0);
    jptr[b] = jac[b].data();
  }
  double res[2];
  ASSERT_TRUE(cost.Evaluate(ptrs.data(), res, jptr.data()));
  for (int b = 0; b < nb; ++b)
    for (size_t k = 0; k < params[b].size(); ++k) {
      const std::vector<double> x0 = params[b];
      const double h = steps[b][k];
      double rp[2], rm[2];
      for (const double sign : {1.0, -1.0}) {
        if (b == free_pose) {
          double delta[6] = {0, 0, 0, 0, 0, 0};
          delta[k] = sign * h;
          FreeImagePlus(x0.data(), delta, params[b].data());
        } else {
          params[b][k] = x0[k] + sign * h;
        }
        ASSERT_TRUE(cost.Evaluate(ptrs.data(), sign > 0 ? rp : rm, nullptr));
        params[b] = x0;
      }
      for (int r = 0; r < 2; ++r) {
        const double numeric = (rp[r] - rm[r]) / (2.0 * h);
        const double analytic = jac[b][r * params[b].size() + k];
        EXPECT_NEAR(analytic, numeric, rel_tol * std::abs(numeric) + 1e-7 / h)
            << "block " << b << " coordinate " << k << " residual " << r;
      }
    }
}

// Steps for the camera block: about 1e-4 px of effect at the image corner (r ~ 800 px) for each.
std::vector<double> CameraSteps() {
  const double r2 = 800.0 * 800.0;
  return {1e-3, 1e-3, 1e-3, 1e-7, 1e-7, 1e-4 / (800.0 * r2), 1e-4 / (800.0 * r2 * r2), 1e-4 / (800.0 * r2 * r2 * r2),
          1e-4 / r2, 1e-4 / r2};
}

TEST(SelfCalibratedCost, CircularJacobianMatchesNumeric) {
  const CameraIntrinsics cam = DistortedCamera();
  const double u = 1100.0, v = 120.0, sigma = 0.7;
  SelfCalibratedObservationCost cost(
      new CircularObservationAnalyticCost(0.0, 0.0, 1.0, 1.0, RotationOrder::kBlockThenImage), u, v, sigma);
  std::vector<double> intr(kCameraParameterCount);
  CameraToArray(cam, intr.data());
  const std::vector<std::vector<double>> params = {
      {0.01, 0.02, 0.03, 0.5}, {0.04}, {0.3, 0.01, -0.02}, {-1.0, 0.5, -6.0}, intr};
  const std::vector<std::vector<double>> steps = {
      {1e-6, 1e-6, 1e-6, 1e-6}, {1e-6}, {1e-6, 1e-6, 1e-6}, {1e-5, 1e-5, 1e-5}, CameraSteps()};
  ExpectJacobianMatchesNumeric(cost, params, steps, 1e-6);
}

TEST(SelfCalibratedCost, FreeJacobianMatchesNumeric) {
  const CameraIntrinsics cam = DistortedCamera();
  SelfCalibratedObservationCost cost(FreeObservationCost<>::Create(0.0, 0.0, 1.0, 1.0), 80.0, 950.0, 1.0);
  std::vector<double> intr(kCameraParameterCount);
  CameraToArray(cam, intr.data());
  const std::vector<std::vector<double>> params = {{0.1, -0.2, 0.3, 0.5, -0.2, 8.0}, {-1.0, 0.5, -1.0}, intr};
  const std::vector<std::vector<double>> steps = {
      {1e-6, 1e-6, 1e-6, 1e-5, 1e-5, 1e-5}, {1e-5, 1e-5, 1e-5}, CameraSteps()};
  ExpectJacobianMatchesNumeric(cost, params, steps, 1e-6, 0);
}

// A valid project whose camera lists `estimate`.
std::string ProjectWithEstimate(const std::string& estimate) {
  return R"({"format": "cib-project/1",
    "camera": {"width": 1280, "height": 1024, "c": 1400.0, "estimate": )" + estimate + R"(},
    "blocks": [{"id": "I", "type": "circular", "radius": 0.5,
                "images": [{"id": "I-00", "alpha": 0.0}, {"id": "I-01", "alpha": 12.0}]}],
    "points": [{"id": "P1", "X": 3.0, "Y": 0.4, "Z": -6.0}],
    "observations": [{"image": "I-00", "point": "P1", "u": 512.0, "v": 300.0},
                     {"image": "I-01", "point": "P1", "u": 612.0, "v": 300.0}]})";
}

TEST(SelfCalibrationInput, BadNameNamesTheField) {
  try {
    ParseProject(ProjectWithEstimate(R"(["c", "k4"])"));
    FAIL() << "k4 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "camera.estimate[1]");
    EXPECT_NE(std::string(e.what()).find("p2"), std::string::npos) << e.what();
  }
  try {
    ParseProject(ProjectWithEstimate(R"(["p1", "a", "p1"])"));
    FAIL() << "p1 twice accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "camera.estimate[2]");
  }
  try {
    ParseProject(ProjectWithEstimate(R"(["c", 3])"));
    FAIL() << "a number accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "camera.estimate[1]");
  }
  const Project p = ParseProject(ProjectWithEstimate(R"(["k3", "b", "p2"])"));
  EXPECT_EQ(p.camera_estimate, (std::vector<std::string>{"k3", "b", "p2"}));
}

struct Network {
  Project project;
  CameraIntrinsics truth;
};

// A free block of 16 convergent images (two rings of 8 at 7 m, heights -1.5 and +1.5 m, rolled by
// 0, 90, 180, 270 deg in turn) around a 6 x 4 x 3 m point field of 150 points; 6 control points held
// fixed give the datum. Observations rendered with the distorted camera plus noise; the project
// starts from the nominal camera and perturbed poses and points.
Network FreeNetwork(double noise_px, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Network net;
  net.truth = DistortedCamera();
  Project& p = net.project;
  p.camera = NominalCamera();
  p.camera_estimate = AllTen();
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k < 150; ++k) {
    pts.emplace_back(3.0 * uni(rng), 2.0 * uni(rng), 1.5 * uni(rng));
    PointSpec ps;
    ps.id = "P" + std::to_string(k);
    ps.has_xyz = true;
    ps.control = k < 6;
    for (int c = 0; c < 3; ++c) ps.xyz_m[c] = pts.back()(c) + (ps.control ? 0.0 : 0.02 * gauss(rng));
    p.points.push_back(ps);
  }
  BlockSpec b;
  b.id = "F";
  b.circular = false;
  std::vector<Pose<double>> poses;
  for (int i = 0; i < 16; ++i) {
    const double az = 2.0 * kPi * (i % 8) / 8.0 + (i >= 8 ? kPi / 8.0 : 0.0);
    const Eigen::Vector3d centre(7.0 * std::cos(az), i >= 8 ? 1.5 : -1.5, -7.0 * std::sin(az));
    const Pose<double> pose = testing::LookAtPose(centre, Eigen::Vector3d::Zero(), 0.5 * kPi * (i % 4));
    poses.push_back(pose);
    b.images.push_back(testing::PerturbedImage("F" + std::to_string(i), pose, 0.3, 0.03, rng, gauss));
  }
  p.blocks.push_back(b);
  for (size_t i = 0; i < poses.size(); ++i)
    for (size_t k = 0; k < pts.size(); ++k) {
      double u, v;
      if (!ProjectToPixel(net.truth, poses[i], pts[k].data(), &u, &v)) continue;
      if (u < 0 || v < 0 || u > net.truth.width - 1 || v > net.truth.height - 1) continue;
      ObservationSpec ob;
      ob.image = b.images[i].id;
      ob.point = p.points[k].id;
      ob.u_px = u + noise_px * gauss(rng);
      ob.v_px = v + noise_px * gauss(rng);
      ob.sigma_px = noise_px;
      p.observations.push_back(ob);
    }
  return net;
}

// The thesis scene (two circular blocks) seen through the distorted camera.
Network CircularNetwork(double noise_px, uint64_t seed) {
  HeikkinenScenario s;
  s.points = 120;
  s.images_per_block = 30;
  s.noise_px = noise_px;
  s.seed = seed;
  const HeikkinenTruth truth = MakeHeikkinenScene(s);
  std::mt19937_64 rng(seed + 1);
  Network net;
  net.project = MakeHeikkinenProject(s, truth, rng, nullptr);
  net.truth = DistortedCamera();
  Project& p = net.project;
  p.camera = NominalCamera();
  // A ring of level cameras without distortion cannot tell the affinity a from a vertical scale of
  // the scene (y = c Y / depth): the rank check would name camera.a. Radial distortion separates
  // them, so start from a rough k1 (as from a previous calibration, 25 % off).
  p.camera.k1 = -3e-8;
  p.camera_estimate = AllTen();
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::unordered_map<std::string, std::pair<int, int>> image_of;
  for (size_t b = 0; b < p.blocks.size(); ++b)
    for (size_t i = 0; i < p.blocks[b].images.size(); ++i) image_of[p.blocks[b].images[i].id] = {b, i};
  std::unordered_map<std::string, int> point_of;
  for (size_t k = 0; k < truth.point_ids.size(); ++k) point_of[truth.point_ids[k]] = static_cast<int>(k);
  std::vector<ObservationSpec> kept;
  for (ObservationSpec& ob : p.observations) {
    const auto [b, i] = image_of.at(ob.image);
    const std::array<double, 4>& bl = truth.blocks[b];
    const Pose<double> pose = CircularPose(bl[0], bl[1], bl[2], bl[3], 0.0, truth.alpha_rad[b][i], 0.0, 0.0);
    double u, v;
    if (!ProjectToPixel(net.truth, pose, truth.points[point_of.at(ob.point)].data(), &u, &v)) continue;
    ob.u_px = u + noise_px * gauss(rng);
    ob.v_px = v + noise_px * gauss(rng);
    ob.sigma_px = noise_px;
    kept.push_back(ob);
  }
  p.observations = kept;
  return net;
}

// min_moved: how many parameters started more than 10 sigma from the truth (the test has teeth).
void ExpectCameraWithin3Sigma(const Adjustment& adj, const CameraIntrinsics& truth, int min_moved) {
  const CameraEstimate est = adj.CameraSolution();
  ASSERT_EQ(est.names.size(), 10u);
  ASSERT_EQ(est.sigma.size(), 10);
  double t[kCameraParameterCount], start[kCameraParameterCount];
  CameraToArray(truth, t);
  CameraToArray(adj.project().camera, start);
  int moved = 0;
  for (int k = 0; k < kCameraParameterCount; ++k) {
    EXPECT_EQ(est.names[k], CameraParameterNames()[k]);
    ASSERT_GT(est.sigma(k), 0.0) << est.names[k];
    EXPECT_LT(std::abs(est.values(k) - t[k]), 3.0 * est.sigma(k))
        << est.names[k] << ": " << est.values(k) << " truth " << t[k] << " sigma " << est.sigma(k);
    // The test means something: the start was many sigma away for most parameters.
    if (std::abs(start[k] - t[k]) > 10.0 * est.sigma(k)) ++moved;
    EXPECT_NEAR(est.correlation(k, k), 1.0, 1e-12);
    for (int j = 0; j < kCameraParameterCount; ++j) EXPECT_NEAR(est.correlation(k, j), est.correlation(j, k), 1e-12);
  }
  EXPECT_GE(moved, min_moved);
  EXPECT_EQ(est.camera.k1, est.values(5));
}

TEST(SelfCalibration, FreeNetworkRecoversAllTenWithin3Sigma) {
  Network net = FreeNetwork(0.1, 5);
  Adjustment adj(std::move(net.project));
  const SolveReport rep = adj.Solve();
  ASSERT_TRUE(rep.converged) << rep.message;
  EXPECT_GT(adj.statistics().sigma0, 0.85);
  EXPECT_LT(adj.statistics().sigma0, 1.15);
  ExpectCameraWithin3Sigma(adj, net.truth, 7);
}

TEST(SelfCalibration, CircularBlockRecoversAllTenWithin3Sigma) {
  // The affinity a of a ring of level cameras is nearly interchangeable with a vertical scale of the
  // scene, so it is weakly determined (sigma ~ 0.004): a residual in corrected coordinates would bias
  // it by -0.014 here (3 sigma, self_calibrated_cost.h); the residual in observed coordinates does not.
  Network net = CircularNetwork(0.1, 3);
  Adjustment adj(std::move(net.project));
  const SolveReport rep = adj.Solve();
  ASSERT_TRUE(rep.converged) << rep.message;
  EXPECT_GT(adj.statistics().sigma0, 0.85);
  EXPECT_LT(adj.statistics().sigma0, 1.15);
  // cx, cy, a, b are weakly determined by a ring (few sigma from the nominal start): c, k1, k2, k3, p1, p2 moved.
  ExpectCameraWithin3Sigma(adj, net.truth, 5);
}

TEST(SelfCalibration, WeakAffinityIsNotBiased) {
  // Over 8 noise draws the mean error of a in units of its sigma is near 0; a residual measured in
  // corrected coordinates gives about -3 here (the noise it sees shrinks with a).
  double sum_z = 0.0;
  const int runs = 8;
  for (int run = 0; run < runs; ++run) {
    Network net = CircularNetwork(0.1, 3 + run);
    Adjustment adj(std::move(net.project));
    ASSERT_TRUE(adj.Solve().converged);
    const CameraEstimate est = adj.CameraSolution();
    sum_z += (est.values(3) - net.truth.a) / est.sigma(3);
  }
  EXPECT_LT(std::abs(sum_z / runs), 1.2) << "mean z of a: " << sum_z / runs;
}

TEST(SelfCalibration, OnlyListedParametersMove) {
  Network net = FreeNetwork(0.1, 6);
  net.project.camera = net.truth;
  net.project.camera.c = 1398.0;
  net.project.camera.k1 = 0.0;
  net.project.camera_estimate = {"k1", "c"};
  Adjustment adj(std::move(net.project));
  ASSERT_TRUE(adj.Solve().converged);
  const CameraEstimate est = adj.CameraSolution();
  EXPECT_EQ(est.names, (std::vector<std::string>{"c", "k1"}));
  EXPECT_NEAR(est.values(0), net.truth.c, 3.0 * est.sigma(0));
  EXPECT_NEAR(est.values(1), net.truth.k1, 3.0 * est.sigma(1));
  // Held parameters keep their given value exactly.
  const CameraIntrinsics cam = adj.camera();
  EXPECT_EQ(cam.cx, net.truth.cx);
  EXPECT_EQ(cam.k2, net.truth.k2);
  EXPECT_EQ(cam.p1, net.truth.p1);
  EXPECT_EQ(cam.a, net.truth.a);
}

TEST(SelfCalibration, StatisticsMatchDenseReference) {
  // A smaller free network (few points) so that the dense reference stays small.
  Network net = FreeNetwork(0.1, 8);
  net.project.points.resize(60);
  std::vector<ObservationSpec> kept;
  for (const ObservationSpec& ob : net.project.observations)
    if (std::stoi(ob.point.substr(1)) < 60) kept.push_back(ob);
  net.project.observations = kept;
  Adjustment adj(std::move(net.project));
  ASSERT_TRUE(adj.Solve().converged);
  const Statistics& st = adj.statistics();
  ASSERT_TRUE(st.valid);
  Eigen::MatrixXd q;
  std::vector<std::array<double, 3>> r_dense;
  adj.DenseReference(&q, &r_dense);
  const int cam = adj.ParamIndex(adj.intrinsics());
  ASSERT_GE(cam, 0);
  double max_rel = 0.0;
  for (size_t pi = 0; pi < adj.params().size(); ++pi) {
    const ParamBlock& pb = adj.params()[pi];
    for (int l = 0; l < pb.size; ++l) {
      const int col = adj.FullColumn(static_cast<int>(pi), l);
      if (col < 0) continue;
      max_rel = std::max(max_rel, std::abs(adj.CofactorSigma(pb.data, l) - std::sqrt(q(col, col))) / std::sqrt(q(col, col)));
    }
  }
  EXPECT_LT(max_rel, 1e-9);
  // Camera correlations from the dense inverse.
  const CameraEstimate est = adj.CameraSolution();
  for (int i = 0; i < kCameraParameterCount; ++i)
    for (int j = 0; j < kCameraParameterCount; ++j) {
      const int ci = adj.FullColumn(cam, i), cj = adj.FullColumn(cam, j);
      EXPECT_NEAR(est.correlation(i, j), q(ci, cj) / std::sqrt(q(ci, ci) * q(cj, cj)), 1e-9);
    }
  double max_abs = 0.0;
  for (size_t t = 0; t < adj.terms().size(); ++t)
    for (int row = 0; row < adj.terms()[t].rows; ++row)
      max_abs = std::max(max_abs, std::abs(st.r[t][row] - r_dense[t][row]));
  EXPECT_LT(max_abs, 1e-9);
}

TEST(SelfCalibration, ResultCarriesCameraObjectAndCorrelationWarnings) {
  Network net = CircularNetwork(0.1, 3);
  Adjustment adj(std::move(net.project));
  const SolveReport rep = adj.Solve();
  ASSERT_TRUE(rep.converged);
  const nlohmann::json j = project::ResultDocument(adj.MakeResult(rep));
  ASSERT_TRUE(j.contains("camera"));
  const nlohmann::json& cam = j["camera"];
  const CameraEstimate est = adj.CameraSolution();
  for (int k = 0; k < kCameraParameterCount; ++k) {
    const std::string name = CameraParameterNames()[k];
    EXPECT_DOUBLE_EQ(cam[name].get<double>(), est.values(k));
    EXPECT_DOUBLE_EQ(cam["sigma"][name].get<double>(), est.sigma(k));
  }
  EXPECT_EQ(cam["estimated"].get<std::vector<std::string>>(), AllTen());
  EXPECT_EQ(cam["correlation"]["names"].get<std::vector<std::string>>(), AllTen());
  ASSERT_EQ(cam["correlation"]["matrix"].size(), 10u);
  // Every pair above 0.9 is warned about, naming both; and only those.
  int high = 0;
  for (int a = 0; a < 10; ++a)
    for (int b = a + 1; b < 10; ++b) {
      if (std::abs(est.correlation(a, b)) <= 0.9) continue;
      ++high;
      const std::string both = est.names[a] + " and " + est.names[b];
      bool found = false;
      for (const auto& w : j["warnings"]) found |= w.get<std::string>().find(both) != std::string::npos;
      EXPECT_TRUE(found) << both;
    }
  EXPECT_GT(high, 0) << "the circular block has no highly correlated camera pair?";
  EXPECT_EQ(static_cast<int>(est.warnings.size()), high);
}

}  // namespace
}  // namespace cib::adjust
