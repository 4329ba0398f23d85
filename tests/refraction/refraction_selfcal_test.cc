// The interface estimated together with the camera (self-calibration through the water): the
// self-calibrated residual (self_calibrated_cost.h, in observed image coordinates) wraps the refracted
// unit-camera residual with the interface block, so one observation has the pose, point, interface
// and camera blocks. Its Jacobian against numeric differentiation (plane and wave, estimated
// coefficients), and recovery of the interface and the camera within 3 sigma on the tank scene
// rendered through a distorted camera.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>

#include <nlohmann/json.hpp>

#include "adjustment.h"
#include "interface_io.h"
#include "observation_costs.h"
#include "refraction_jet.h"
#include "tank_engine.h"

namespace cib::adjust::refraction {
namespace {

// Analytic against numeric (central difference) Jacobians of one observation's cost at the given
// blocks; steps[b][k] per coordinate.
void ExpectGradientsMatch(const ceres::CostFunction& cost, std::vector<std::vector<double>> blocks,
                          const std::vector<std::vector<double>>& steps) {
  ASSERT_EQ(cost.parameter_block_sizes().size(), blocks.size());
  std::vector<const double*> ptrs;
  for (const auto& b : blocks) ptrs.push_back(b.data());
  std::vector<std::vector<double>> jac;
  std::vector<double*> jptr;
  for (const auto& b : blocks) jac.emplace_back(2 * b.size());
  for (auto& j : jac) jptr.push_back(j.data());
  double r[2];
  ASSERT_TRUE(cost.Evaluate(ptrs.data(), r, jptr.data()));
  for (size_t b = 0; b < blocks.size(); ++b)
    for (size_t k = 0; k < blocks[b].size(); ++k) {
      const double x0 = blocks[b][k], h = steps[b][k];
      double rp[2], rm[2];
      blocks[b][k] = x0 + h;
      ASSERT_TRUE(cost.Evaluate(ptrs.data(), rp, nullptr));
      blocks[b][k] = x0 - h;
      ASSERT_TRUE(cost.Evaluate(ptrs.data(), rm, nullptr));
      blocks[b][k] = x0;
      for (int i = 0; i < 2; ++i) {
        const double numeric = (rp[i] - rm[i]) / (2.0 * h), analytic = jac[b][i * blocks[b].size() + k];
        EXPECT_NEAR(analytic, numeric, 1e-5 * std::abs(numeric) + 1e-6 / h) << "block " << b << " coordinate " << k << " residual " << i;
      }
    }
}

CameraIntrinsics Distorted() {
  CameraIntrinsics cam;
  cam.width = 1280;
  cam.height = 1024;
  cam.c = 1402.0, cam.cx = 641.3, cam.cy = 510.2;
  cam.k1 = -4e-8, cam.k2 = 3e-14, cam.p1 = 1.5e-6, cam.p2 = -1e-6;
  return cam;
}

TEST(InterfaceWithSelfCalibration, JacobianMatchesNumericPlaneAndWave) {
  const TankScenario sc = MakeTankScenario(1, 0.2);
  const CameraIntrinsics cam = Distorted();
  std::vector<double> intr(kCameraParameterCount);
  CameraToArray(cam, intr.data());
  intr[7] = -1e-20;  // k3: a numeric step relative to 0 would be 1e-7 px^-6, far outside the frame's scale
  const std::vector<double> block(sc.block_true.begin(), sc.block_true.end());
  // An observation of the scenario: its image and target at the truth.
  const nlohmann::json& ob = sc.project["observations"][100];
  const int i = std::stoi(ob["image"].get<std::string>().substr(2));
  size_t k = 0;
  while (sc.targets[k].id != ob["point"].get<std::string>()) ++k;
  const std::vector<double> height = {0.0}, image = {sc.alpha_true_rad[i], 0.0, 0.0};
  const std::vector<double> point = {sc.targets[k].xyz_m[0], sc.targets[k].xyz_m[1], sc.targets[k].xyz_m[2]};

  InterfaceModel plane;
  plane.type = InterfaceType::kPlane;
  plane.plane = sc.surface;
  plane.estimate_offset = plane.estimate_n = true;
  InterfaceModel wave;
  wave.type = InterfaceType::kWave;
  wave.wave.normal = sc.surface.normal;
  wave.wave.direction = Eigen::Vector3d::UnitX();
  wave.wave.offset_m = sc.surface.offset_m;
  wave.wave.n = sc.surface.n;
  wave.wave.count = 2;
  wave.wave.waves[0] = {2.0 * kPi / 3.0, 0.01, 0.02};
  wave.wave.waves[1] = {2.0 * kPi / 0.7, -0.003, 0.002};
  wave.estimate_offset = wave.estimate_n = wave.estimate_a = wave.estimate_b = true;
  for (const InterfaceModel* m : {&plane, &wave}) {
    ImageObservationContext ctx;
    ctx.circular = true;
    ctx.self_calibrating = true;
    ctx.u_px = ob["u"].get<double>() + 0.7, ctx.v_px = ob["v"].get<double>() - 0.4, ctx.sigma_px = 0.3;
    ctx.camera = &cam;
    ctx.medium = "water";
    ctx.interface = m;
    ctx.interface_block = true;
    const std::unique_ptr<ceres::CostFunction> cost(MakeImageObservationCost(ctx));
    ASSERT_EQ(cost->parameter_block_sizes().size(), 6u);  // block, height, image, point, interface, camera
    const double r2 = 800.0 * 800.0;
    const std::vector<double> camera_steps = {1e-3, 1e-3, 1e-3, 1e-7, 1e-7, 1e-4 / (800.0 * r2), 1e-4 / (800.0 * r2 * r2),
                                              1e-4 / (800.0 * r2 * r2 * r2), 1e-4 / r2, 1e-4 / r2};
    const std::vector<double> iface = InterfaceBlock(*m);
    ExpectGradientsMatch(*cost, {block, height, image, point, iface, intr},
                         {std::vector<double>(4, 1e-6), {1e-6}, std::vector<double>(3, 1e-6), std::vector<double>(3, 1e-5),
                          std::vector<double>(iface.size(), 1e-6), camera_steps});
  }
}

// The tank scene's observations rendered again through the distorted camera (same truth, new noise),
// the project starting from the nominal camera and a wrong interface, both estimated.
nlohmann::json TankThroughDistortedCamera(const TankScenario& sc, const CameraIntrinsics& cam, double noise_px,
                                          std::uint64_t seed) {
  nlohmann::json doc = nlohmann::json::parse(TankProjectJson(sc, true));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::map<std::string, int> target_of;
  for (size_t k = 0; k < sc.targets.size(); ++k) target_of[sc.targets[k].id] = static_cast<int>(k);
  nlohmann::json kept = nlohmann::json::array();
  for (nlohmann::json ob : doc["observations"]) {
    const int i = std::stoi(ob["image"].get<std::string>().substr(2));
    const Pose<double> pose = CircularPose(sc.block_true[0], sc.block_true[1], sc.block_true[2], sc.block_true[3], 0.0,
                                           sc.alpha_true_rad[i], 0.0, 0.0);
    double s[3] = {0.0, 0.0, 0.0}, u = 0.0, v = 0.0;
    const TankTarget& t = sc.targets[target_of.at(ob["point"].get<std::string>())];
    if (RefractionPointFlat(pose.center, t.xyz_m.data(), sc.surface.offset_m, sc.surface.n, sc.surface.normal, s) !=
        RefractionStatus::kOk) {
      ADD_FAILURE() << "no refraction point for " << t.id;
      continue;
    }
    if (!ProjectToPixel(cam, pose, s, &u, &v) || u < 5 || v < 5 || u > cam.width - 6 || v > cam.height - 6) continue;
    ob["u"] = u + noise_px * gauss(rng);
    ob["v"] = v + noise_px * gauss(rng);
    kept.push_back(ob);
  }
  // Control points in the air on the tank's rim (72, just above the surface): they tie the camera
  // without the surface, so the camera and the interface separate (with control only under water the
  // offset's sigma is ~10 cm and n and c are nearly interchangeable for one ring of images).
  for (int a = 0; a < 72; ++a) {
    const double az = DegToRad(5.0 * a), R = a % 2 ? 1.6 : 2.2;
    const double xyz[3] = {R * std::cos(az), sc.surface.offset_m + (a % 3 == 0 ? 0.1 : 0.25), -R * std::sin(az)};
    const std::string id = "A" + std::to_string(a);
    doc["points"].push_back({{"id", id}, {"X", xyz[0]}, {"Y", xyz[1]}, {"Z", xyz[2]}, {"sigma", {0.0, 0.0, 0.0}}});
    for (size_t i = 0; i < sc.alpha_true_rad.size(); ++i) {
      const Pose<double> pose = CircularPose(sc.block_true[0], sc.block_true[1], sc.block_true[2], sc.block_true[3],
                                             0.0, sc.alpha_true_rad[i], 0.0, 0.0);
      double u = 0.0, v = 0.0;
      if (!ProjectToPixel(cam, pose, xyz, &u, &v) || u < 5 || v < 5 || u > cam.width - 6 || v > cam.height - 6) continue;
      char image[16];
      std::snprintf(image, sizeof image, "T-%02d", static_cast<int>(i));
      kept.push_back({{"image", image}, {"point", id}, {"u", u + noise_px * gauss(rng)}, {"v", v + noise_px * gauss(rng)}});
    }
  }
  doc["observations"] = kept;
  doc["sigma_px"] = noise_px;
  doc["camera"]["estimate"] = {"c", "cx", "cy", "k1", "k2", "p1", "p2"};
  doc["interface"]["offset"] = sc.surface.offset_m + 0.1;  // 10 cm off
  doc["interface"]["n"] = 1.20;
  doc["interface"]["estimate"] = {"offset", "n"};
  return doc;
}

TEST(InterfaceWithSelfCalibration, TankRecoversInterfaceAndCameraWithin3Sigma) {
  const TankScenario sc = MakeTankScenario(2, 0.2);
  const CameraIntrinsics truth = Distorted();
  const nlohmann::json doc = TankThroughDistortedCamera(sc, truth, 0.2, 11);
  ASSERT_GT(doc["observations"].size(), 500u);
  Adjustment adj(ParseProject(doc.dump()));
  const SolveReport rep = adj.Solve();
  std::printf("solve: %d iterations, %s, sigma0 %.4f\n", rep.iterations, rep.message.c_str(),
              adj.statistics().valid ? adj.statistics().sigma0 : -1.0);
  ASSERT_TRUE(rep.converged) << rep.message;
  ASSERT_TRUE(adj.statistics().valid);
  EXPECT_NEAR(adj.statistics().sigma0, 1.0, 0.15);
  const double* iface = adj.interface_params();
  ASSERT_NE(iface, nullptr);
  const double truth_iface[2] = {sc.surface.offset_m, sc.surface.n};
  const double start_iface[2] = {sc.surface.offset_m + 0.1, 1.20};
  for (int k = 0; k < 2; ++k) {
    const double s = adj.Sigma(iface, k);
    ASSERT_GT(s, 0.0);
    EXPECT_LT(std::abs(iface[k] - truth_iface[k]), 3.0 * s) << "interface " << k << ": " << iface[k] << " sigma " << s;
    EXPECT_GT(std::abs(start_iface[k] - truth_iface[k]), 3.0 * s) << "interface " << k;  // the test has teeth
    std::printf("interface[%d] = %.6f truth %.6f sigma %.2e\n", k, iface[k], truth_iface[k], s);
  }
  const CameraEstimate est = adj.CameraSolution();
  double t[kCameraParameterCount], start[kCameraParameterCount];
  CameraToArray(truth, t);
  CameraToArray(adj.project().camera, start);
  int moved = 0;
  for (int j = 0; j < static_cast<int>(est.names.size()); ++j) {
    const int k = CameraParameterIndex(est.names[j].c_str());
    ASSERT_GT(est.sigma(j), 0.0) << est.names[j];
    EXPECT_LT(std::abs(est.values(j) - t[k]), 3.0 * est.sigma(j))
        << est.names[j] << ": " << est.values(j) << " truth " << t[k] << " sigma " << est.sigma(j);
    if (std::abs(start[k] - t[k]) > 5.0 * est.sigma(j)) ++moved;
    std::printf("%s = %.6g truth %.6g sigma %.2e\n", est.names[j].c_str(), est.values(j), t[k], est.sigma(j));
  }
  EXPECT_GE(moved, 3);  // c, k1, p1 started 9-25 sigma off (the principal point only ~2 sigma)
  // Check points: within 3 sigma of the truth (the camera and the interface absorbed nothing false).
  int within = 0, coords = 0;
  for (size_t k = 0; k < sc.targets.size(); ++k) {
    if (sc.targets[k].control) continue;
    const Eigen::Matrix3d cov = adj.PointCovariance(static_cast<int>(k));
    for (int c = 0; c < 3; ++c, ++coords)
      within += std::abs(adj.point_params(static_cast<int>(k))[c] - sc.targets[k].xyz_m[c]) < 3.0 * std::sqrt(cov(c, c));
  }
  EXPECT_GT(static_cast<double>(within) / coords, 0.97);
}

}  // namespace
}  // namespace cib::adjust::refraction
