// The free-network datum by inner constraints (host/adjust/inner_constraints.h): the adjusted points
// are neither shifted, turned nor scaled against their approximations, the camera and its sigma do
// not depend on the weight of the conditions, the redundancy counts the datum defect, the scale
// comes from a distance when one is given, and the projects the datum cannot serve are refused with
// the field named.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "adjustment.h"
#include "free_image_poses.h"
#include "inner_constraints.h"

namespace cib::adjust {
namespace {

constexpr double kPi = 3.14159265358979323846;

CameraIntrinsics TrueCamera() {
  CameraIntrinsics cam;
  cam.width = 1280;
  cam.height = 1024;
  cam.c = 1402.0;
  cam.cx = 641.3;
  cam.cy = 510.2;
  cam.k1 = -4e-8;
  cam.p1 = 1.5e-6;
  return cam;
}

// 10 convergent, rolled images of 40 points in a 4 x 3 x 2 m box; no control; the points start
// 2 cm off (their approximations), the camera from its nominal values with c, cx, cy, k1, p1 estimated.
struct Net {
  Project project;
  std::vector<Eigen::Vector3d> truth;
};
Net MakeNet(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Net net;
  Project& p = net.project;
  const CameraIntrinsics cam = TrueCamera();
  p.camera = cam;
  p.camera.c = 1400, p.camera.cx = 639.5, p.camera.cy = 511.5, p.camera.k1 = 0, p.camera.p1 = 0;
  p.camera_estimate = {"c", "cx", "cy", "k1", "p1"};
  for (int k = 0; k < 40; ++k) {
    net.truth.emplace_back(2.0 * uni(rng), 1.5 * uni(rng), 1.0 * uni(rng));
    PointSpec ps;
    ps.id = "P" + std::to_string(k);
    ps.has_xyz = true;
    for (int c = 0; c < 3; ++c) ps.xyz_m[c] = net.truth.back()(c) + 0.02 * gauss(rng);
    p.points.push_back(ps);
  }
  BlockSpec b;
  b.id = "F";
  b.circular = false;
  for (int i = 0; i < 10; ++i) {
    const double az = 2.0 * kPi * i / 10.0;
    const Eigen::Vector3d centre(6.0 * std::cos(az), i % 2 ? 1.0 : -1.0, 6.0 * std::sin(az));
    const Pose<double> pose = testing::LookAtPose(centre, Eigen::Vector3d::Zero(), 0.5 * kPi * (i % 4));
    const ImageSpec im = testing::PerturbedImage("F" + std::to_string(i), pose, 0.2, 0.03, rng, gauss);
    b.images.push_back(im);
    for (int k = 0; k < 40; ++k) {
      double u, v;
      if (!ProjectToPixel(cam, pose, net.truth[k].data(), &u, &v)) continue;
      if (u < 0 || v < 0 || u > cam.width - 1 || v > cam.height - 1) continue;
      p.observations.push_back({im.id, p.points[k].id, u + 0.1 * gauss(rng), v + 0.1 * gauss(rng), 0.1});
    }
  }
  p.blocks.push_back(b);
  return net;
}

AdjustOptions Inner(double sigma_m = 1e-7) {
  AdjustOptions o;
  o.datum = AdjustOptions::Datum::kInnerConstraints;
  o.inner_constraint_sigma_m = sigma_m;
  return o;
}

TEST(InnerConstraints, FreeBlocksWithoutControlAreRefusedByTheControlDatum) {
  const Net net = MakeNet(1);
  try {
    Adjustment adj(net.project);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "distances");  // no scale, no datum
  }
}

TEST(InnerConstraints, AdjustedPointsAreNeitherShiftedTurnedNorScaled) {
  const Net net = MakeNet(2);
  Adjustment adj(net.project, Inner());
  ASSERT_TRUE(adj.Solve().converged);
  const int n = static_cast<int>(net.project.points.size());
  Eigen::Vector3d mean0 = Eigen::Vector3d::Zero();
  for (const PointSpec& p : net.project.points) mean0 += Eigen::Vector3d(p.xyz_m);
  mean0 /= n;
  Eigen::Vector3d shift = Eigen::Vector3d::Zero(), turn = Eigen::Vector3d::Zero();
  double scale = 0, moved = 0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d x0(net.project.points[k].xyz_m), x(adj.point_params(k));
    shift += x - x0;
    turn += (x0 - mean0).cross(x - x0);
    scale += (x0 - mean0).dot(x - x0);
    moved = std::max(moved, (x - x0).norm());
  }
  EXPECT_GT(moved, 0.02);  // the points did move (by their 2 cm approximation errors)
  EXPECT_LT(shift.norm() / n, 1e-7);
  EXPECT_LT(turn.norm() / n, 1e-7);
  EXPECT_LT(std::abs(scale) / n, 1e-7);
  // Redundancy: 2 rows per observation + 7 condition rows - unknowns = 2 n_obs - (u - 7).
  const Statistics& st = adj.statistics();
  EXPECT_EQ(st.redundancy, 2 * static_cast<int>(net.project.observations.size()) - (st.unknowns - 7));
  EXPECT_NEAR(st.sigma0, 1.0, 0.15);
  // The shape is the truth's up to a similarity: every distance within 3 sigma-ish of the true one.
  for (int k = 1; k < n; ++k) {
    const double d = (Eigen::Vector3d(adj.point_params(k)) - Eigen::Vector3d(adj.point_params(0))).norm();
    const double d_true = (net.truth[k] - net.truth[0]).norm();
    EXPECT_NEAR(d / d_true, 1.0, 0.01) << k;  // the scale of the approximations (2 cm noise over 2 m)
  }
}

TEST(InnerConstraints, CameraAndItsSigmaDoNotDependOnTheWeight) {
  const Net net = MakeNet(3);
  Adjustment stiff(net.project, Inner(1e-7)), soft(net.project, Inner(1e-3));
  ASSERT_TRUE(stiff.Solve().converged);
  ASSERT_TRUE(soft.Solve().converged);
  const CameraEstimate a = stiff.CameraSolution(), b = soft.CameraSolution();
  ASSERT_EQ(a.names.size(), 5u);
  for (size_t i = 0; i < a.names.size(); ++i) {
    EXPECT_NEAR(a.values(i), b.values(i), 1e-3 * a.sigma(i)) << a.names[i];
    EXPECT_NEAR(a.sigma(i) / b.sigma(i), 1.0, 1e-4) << a.names[i];
  }
  // The point covariance tends to the minimum-trace one: the soft weight only adds along the datum.
  double tr_a = 0, tr_b = 0;
  for (size_t k = 0; k < net.project.points.size(); ++k) {
    tr_a += stiff.PointCovariance(static_cast<int>(k)).trace();
    tr_b += soft.PointCovariance(static_cast<int>(k)).trace();
  }
  EXPECT_LE(tr_a, tr_b * (1 + 1e-9));
}

TEST(InnerConstraints, ADistanceGivesTheScaleAndTheCameraStaysTheSame) {
  Net net = MakeNet(4);
  Adjustment seven(net.project, Inner());
  ASSERT_TRUE(seven.Solve().converged);
  const double d_true = (net.truth[5] - net.truth[17]).norm();
  net.project.distances.push_back({"P5", "P17", d_true, 0.0});
  EXPECT_EQ(InnerConstraintCount(net.project), 6);
  Adjustment six(net.project, Inner());
  ASSERT_TRUE(six.Solve().converged);
  const double d = (Eigen::Vector3d(six.point_params(5)) - Eigen::Vector3d(six.point_params(17))).norm();
  EXPECT_NEAR(d, d_true, 1e-6);
  const CameraEstimate a = seven.CameraSolution(), b = six.CameraSolution();
  for (size_t i = 0; i < a.names.size(); ++i) {
    EXPECT_NEAR(a.values(i), b.values(i), 1e-3 * a.sigma(i)) << a.names[i];
    EXPECT_NEAR(a.sigma(i) / b.sigma(i), 1.0, 1e-4) << a.names[i];
  }
}

TEST(InnerConstraints, RefusesWhatItCannotServe) {
  auto field_of = [](const Project& p) {
    try {
      Adjustment adj(p, Inner());
    } catch (const InputError& e) {
      return e.field() + " | " + e.what();
    }
    return std::string("accepted");
  };
  Net net = MakeNet(5);
  Project missing = net.project;
  missing.points[3].has_xyz = false;
  const std::string m = field_of(missing);
  EXPECT_EQ(m.substr(0, m.find(" | ")), "points[3]");
  EXPECT_NE(m.find("no approximate coordinates"), std::string::npos) << m;
  Project control = net.project;
  control.points[7].control = true;
  EXPECT_EQ(field_of(control).substr(0, 9), "points[7]");
  Project line = net.project;
  for (PointSpec& p : line.points) p.xyz_m[1] = p.xyz_m[2] = 0.0;
  EXPECT_EQ(field_of(line).substr(0, 8), "points |");
  AdjustOptions bad = Inner(0.0);
  EXPECT_THROW(bad.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace cib::adjust
