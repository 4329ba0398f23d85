// Residual functors against hand-computed values.
#include <gtest/gtest.h>

#include "circular_analytic_cost.h"
#include "residuals.h"
#include "self_calibrated_cost.h"

namespace cib::adjust {
namespace {

TEST(CircularObservationCost, FirstImageLooksAlongMinusZ) {
  // omega = phi = kappa = 0, alpha = 0: C = (r, 0, 0), R = I. Point (0.5, 0.1, -5): P - C = (0, 0.1, -5),
  // x = -c * 0 / -5 = 0, y = -1400 * 0.1 / -5 = 28 px. Observation (1, 27), sigma 0.5: residual ((0-1)/0.5, (28-27)/0.5).
  CircularObservationCost<> cost(1.0, 27.0, 1400.0, 0.5, RotationOrder::kBlockThenImage);
  const double block[4] = {0, 0, 0, 0.5}, height[1] = {0}, image[3] = {0, 0, 0}, point[3] = {0.5, 0.1, -5};
  double r[2];
  ASSERT_TRUE(cost(block, height, image, point, r));
  EXPECT_NEAR(r[0], -2.0, 1e-12);
  EXPECT_NEAR(r[1], 2.0, 1e-12);
}

TEST(CircularObservationCost, QuarterTurnMovesCentreToMinusZ) {
  // alpha = 90 deg: C = (0, 0, -0.5) (eq. 31 sign), Ry(90) = [[0,0,-1],[0,1,0],[1,0,0]].
  // Point (-5, 0.2, -0.5): P - C = (-5, 0.2, 0); camera coords (0, 0.2, -5): x = 0, y = 56.
  CircularObservationCost<> cost(0.0, 0.0, 1400.0, 1.0, RotationOrder::kBlockThenImage);
  const double block[4] = {0, 0, 0, 0.5}, height[1] = {0}, image[3] = {kPi / 2, 0, 0}, point[3] = {-5, 0.2, -0.5};
  double r[2];
  ASSERT_TRUE(cost(block, height, image, point, r));
  EXPECT_NEAR(r[0], 0.0, 1e-9);
  EXPECT_NEAR(r[1], 56.0, 1e-9);
}

TEST(CircularObservationCost, HeightAndThetaMoveTheCentre) {
  // theta = 30 deg, h = 0.1: C = (r cos(theta), h + r sin(theta), 0) = (0.4330, 0.35, 0); with Rz(theta)
  // the camera's y axis tilts too. A point straight ahead along the optical axis projects to (0, 0).
  const double th = kPi / 6, r = 0.5, h = 0.1;
  const Pose<double> pose = CircularPose(0.0, 0.0, 0.0, r, h, 0.0, th, 0.0);
  EXPECT_NEAR(pose.center[0], r * std::cos(th), 1e-15);
  EXPECT_NEAR(pose.center[1], h + r * std::sin(th), 1e-15);
  EXPECT_NEAR(pose.center[2], 0.0, 1e-15);
  // Optical axis in the object frame: -(row 3 of R) = -(0, 0, 1) for Rz: the point C + (0, 0, -4).
  const double point[3] = {pose.center[0], pose.center[1], pose.center[2] - 4.0};
  CircularObservationCost<> cost(0.0, 0.0, 1400.0, 1.0, RotationOrder::kBlockThenImage);
  const double block[4] = {0, 0, 0, r}, height[1] = {h}, image[3] = {0, th, 0};
  double res[2];
  ASSERT_TRUE(cost(block, height, image, point, res));
  EXPECT_NEAR(res[0], 0.0, 1e-9);
  EXPECT_NEAR(res[1], 0.0, 1e-9);
}

TEST(CircularObservationCost, PointBehindCameraFails) {
  CircularObservationCost<> cost(0.0, 0.0, 1400.0, 1.0, RotationOrder::kBlockThenImage);
  const double block[4] = {0, 0, 0, 0.5}, height[1] = {0}, image[3] = {0, 0, 0}, point[3] = {0.5, 0, 5};
  double r[2];
  EXPECT_FALSE(cost(block, height, image, point, r));
}

TEST(FreeObservationCost, MatchesCollinearity) {
  // Identity rotation, C = (1, 2, 3), point (1.5, 2.25, -1): P - C = (0.5, 0.25, -4): x = 175, y = 87.5.
  FreeObservationCost<> cost(170.0, 90.0, 1400.0, 2.0);
  const double pose[6] = {0, 0, 0, 1, 2, 3}, point[3] = {1.5, 2.25, -1};
  double r[2];
  ASSERT_TRUE(cost(pose, point, r));
  EXPECT_NEAR(r[0], 2.5, 1e-12);
  EXPECT_NEAR(r[1], -1.25, 1e-12);
}

TEST(SelfCalibratedCost, ResidualInObservedCoordinates) {
  // The residual is the ideal point distorted into observed image coordinates minus the observation:
  // correcting observation + sigma * e gives the fixed-camera projection; a rendered point gives 0.
  CameraIntrinsics cam;
  cam.width = 1280;
  cam.height = 1024;
  cam.c = 1400;
  cam.cx = 640.2;
  cam.cy = 510.7;
  cam.a = 1.001;
  cam.b = 2e-4;
  cam.k1 = 1e-8;
  cam.k2 = -2e-15;
  cam.p1 = 1e-6;
  const double u = 900.0, v = 200.0, sigma = 0.5;
  SelfCalibratedObservationCost cost(
      new CircularObservationAnalyticCost(0.0, 0.0, 1.0, 1.0, RotationOrder::kBlockThenImage), u, v, sigma);
  double block[4] = {0.01, 0.02, 0.03, 0.5}, height[1] = {0}, image[3] = {0.3, 0, 0}, point[3] = {-1, 0.5, -6};
  double intr[kCameraParameterCount];
  CameraToArray(cam, intr);
  const double* params[5] = {block, height, image, point, intr};
  double e[2];
  ASSERT_TRUE(cost.Evaluate(params, e, nullptr));
  CircularObservationCost<> ideal(0.0, 0.0, cam.c, 1.0, RotationOrder::kBlockThenImage);
  double s[2];
  ASSERT_TRUE(ideal(block, height, image, point, s));
  double x, y, dist[7], xc, yc;
  PixelToImage(cam, u, v, &x, &y);
  DistortionArray(cam, dist);
  CorrectObservation(dist, x + sigma * e[0], y + sigma * e[1], &xc, &yc);
  EXPECT_NEAR(xc, s[0], 1e-8);
  EXPECT_NEAR(yc, s[1], 1e-8);
  EXPECT_GT(std::abs(e[0]) + std::abs(e[1]), 1.0);  // the observation is not on the ray
  // The rendered pixel of the point has a zero residual.
  const Pose<double> pose = CircularPose(block[0], block[1], block[2], block[3], height[0], image[0], image[1], image[2]);
  double ur, vr;
  ASSERT_TRUE(ProjectToPixel(cam, pose, point, &ur, &vr));
  SelfCalibratedObservationCost exact(
      new CircularObservationAnalyticCost(0.0, 0.0, 1.0, 1.0, RotationOrder::kBlockThenImage), ur, vr, sigma);
  ASSERT_TRUE(exact.Evaluate(params, e, nullptr));
  EXPECT_NEAR(e[0], 0.0, 1e-9);
  EXPECT_NEAR(e[1], 0.0, 1e-9);
}

TEST(DistanceCost, Eq32) {
  DistanceCost cost(2.0, 0.001);
  const double p[3] = {0, 0, 0}, q[3] = {1.0, 2.0, 2.0};  // |p - q| = 3
  double r[1];
  ASSERT_TRUE(cost(p, q, r));
  EXPECT_NEAR(r[0], 1000.0, 1e-9);
}

TEST(ParameterPriorCost, ResidualAndJacobian) {
  ParameterPriorCost<4> cost(3, 0.5, 0.01);
  const double block[4] = {0, 0, 0, 0.52};
  const double* params[1] = {block};
  double r[1], j[4];
  double* jac[1] = {j};
  ASSERT_TRUE(cost.Evaluate(params, r, jac));
  EXPECT_NEAR(r[0], 2.0, 1e-12);
  EXPECT_EQ(j[0], 0.0);
  EXPECT_EQ(j[3], 100.0);
}

}  // namespace
}  // namespace cib::adjust
