// Flat-port housing: traced rays project back, the indices-one limit, IFT derivatives, Jet wrapper.
#include "flat_port.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "refraction_jet.h"
#include "snell.h"
#include "test_util.h"

namespace cib::adjust::refraction {
namespace {

using testing::CentralDiff;

// A port slightly tilted against the optical axis (a real housing is never perfectly aligned).
FlatPort TestPort() {
  FlatPort port;
  port.normal_cam = testing::Tilted(Eigen::Vector3d(0.0, 0.0, -1.0), 0.01, -0.02);
  port.distance_m = 0.012;
  port.glass_thickness_m = 0.008;
  port.n_glass = 1.49;
  port.n_water = 1.337;
  ValidateFlatPort(&port);
  return port;
}

TEST(FlatPort, TracedImageRayProjectsBackToTheSamePixel) {
  const FlatPort port = TestPort();
  const double c = 1400.0;
  double worst_px = 0.0;
  for (double x = -640.0; x <= 640.0; x += 80.0) {
    for (double y = -512.0; y <= 512.0; y += 64.0) {
      for (double path : {0.001, 0.2, 1.5, 12.0}) {
        Eigen::Vector3d X, S1;
        ASSERT_TRUE(TraceThroughFlatPort(Eigen::Vector3d(x, y, -c), port, path, &X, &S1));
        FlatPortRefraction r;
        ASSERT_EQ(RefractFlatPort(X, port, &r), RefractionStatus::kOk);
        EXPECT_LT((r.inner_point - S1).norm(), 1e-12);
        const double px = -c * r.inner_point.x() / r.inner_point.z(), py = -c * r.inner_point.y() / r.inner_point.z();
        worst_px = std::max(worst_px, std::hypot(px - x, py - y));
      }
    }
  }
  EXPECT_LT(worst_px, 1e-9);
}

TEST(FlatPort, IndicesOneAreTheStraightLine) {
  FlatPort port = TestPort();
  port.n_glass = port.n_water = 1.0;
  const Eigen::Vector3d X(0.4, -0.3, -2.0);
  FlatPortRefraction r;
  ASSERT_EQ(RefractFlatPort(X, port, &r), RefractionStatus::kOk);
  EXPECT_LT(r.inner_point.cross(X).norm(), 1e-15 * X.norm());
  EXPECT_NEAR(port.normal_cam.dot(r.inner_point), port.distance_m, 1e-15);
}

TEST(FlatPort, DerivativesMatchFiniteDifferences) {
  const FlatPort port = TestPort();
  for (const Eigen::Vector3d& X : {Eigen::Vector3d(0.4, -0.3, -2.0), Eigen::Vector3d(-1.5, 0.9, -1.2),
                                   Eigen::Vector3d(0.0, 0.0, -0.5)}) {
    FlatPortRefraction r;
    ASSERT_EQ(RefractFlatPort(X, port, &r), RefractionStatus::kOk);
    auto solve = [&](const Eigen::Vector3d& x, const FlatPort& p) {
      FlatPortRefraction q;
      EXPECT_EQ(RefractFlatPort(x, p, &q, false), RefractionStatus::kOk);
      return q.inner_point;
    };
    const double h = 1e-6;  // the port is 12 mm from the centre: a step well below that
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(j);
      EXPECT_LT((CentralDiff([&](double d) { return solve(X + d * e, port); }, h) - r.d_point.col(j)).norm(), 1e-7);
    }
    auto vary = [&](auto edit) {
      return CentralDiff([&](double d) {
        FlatPort p = port;
        edit(&p, d);
        return solve(X, p);
      }, h);
    };
    EXPECT_LT((vary([](FlatPort* p, double d) { p->distance_m += d; }) - r.d_distance).norm(), 1e-7);
    EXPECT_LT((vary([](FlatPort* p, double d) { p->glass_thickness_m += d; }) - r.d_thickness).norm(), 1e-7);
    EXPECT_LT((vary([](FlatPort* p, double d) { p->n_glass += d; }) - r.d_n_glass).norm(), 1e-7);
    EXPECT_LT((vary([](FlatPort* p, double d) { p->n_water += d; }) - r.d_n_water).norm(), 1e-7);
  }
}

TEST(FlatPort, PointInsideTheHousingIsReported) {
  const FlatPort port = TestPort();
  FlatPortRefraction r;
  EXPECT_EQ(RefractFlatPort({0.0, 0.0, -0.015}, port, &r), RefractionStatus::kPointBehindPort);
  EXPECT_EQ(RefractFlatPort({0.0, 0.0, 1.0}, port, &r), RefractionStatus::kPointBehindPort);
}

// Residual with a free pose and the port's distance and water index estimated.
struct PortResidual {
  double x_obs, y_obs, c;
  FlatPort port;
  template <typename T>
  bool operator()(const T* pose6, const T* point, const T* port2, T* residual) const {
    const Pose<T> pose = FreePose(pose6[0], pose6[1], pose6[2], pose6[3], pose6[4], pose6[5]);
    T x, y;
    RefractionStatus st;
    if (!ProjectThroughFlatPort(pose, point, port2[0], T(port.glass_thickness_m), T(port.n_glass), port2[1],
                                port.normal_cam, T(c), &x, &y, &st))
      return false;
    residual[0] = x - x_obs;
    residual[1] = y - y_obs;
    return true;
  }
};

TEST(FlatPort, JetWrapperGivesTheJacobianOfTheProjection) {
  const FlatPort port = TestPort();
  PortResidual f{3.0, -4.0, 1400.0, port};
  double pose6[6] = {0.1, -0.2, 0.3, 0.5, 0.2, 1.0};
  double point[3] = {1.2, -0.4, -1.5};
  double port2[2] = {port.distance_m, port.n_water};
  const double* params[3] = {pose6, point, port2};
  ceres::AutoDiffCostFunction<PortResidual, 2, 6, 3, 2> autodiff(new PortResidual(f));
  ceres::NumericDiffCostFunction<PortResidual, ceres::CENTRAL, 2, 6, 3, 2> numeric(new PortResidual(f));
  double r_ad[2], r_nd[2], j_ad[3][12], j_nd[3][12];
  double* jac_ad[3] = {j_ad[0], j_ad[1], j_ad[2]};
  double* jac_nd[3] = {j_nd[0], j_nd[1], j_nd[2]};
  ASSERT_TRUE(autodiff.Evaluate(params, r_ad, jac_ad));
  ASSERT_TRUE(numeric.Evaluate(params, r_nd, jac_nd));
  const int sizes[3] = {6, 3, 2};
  for (int b = 0; b < 3; ++b)
    for (int k = 0; k < 2 * sizes[b]; ++k)
      EXPECT_NEAR(j_ad[b][k], j_nd[b][k], 1e-5 * (1.0 + std::abs(j_nd[b][k]))) << "block " << b << " entry " << k;
}

}  // namespace
}  // namespace cib::adjust::refraction
