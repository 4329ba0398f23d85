// Flat water surface: the forward model against Shmutter & Bonfiglioli eq. (1.6), against a ray traced
// with the vector Snell law, the n = 1 limit, and its IFT derivatives against finite differences.
#include "flat_refraction.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <random>

#include "refraction_jet.h"
#include "snell.h"
#include "test_util.h"

namespace cib::adjust::refraction {
namespace {

using testing::CentralDiff;
using testing::Center;
using testing::Project;
using testing::RayDirection;
using testing::Tilted;

// A camera 2.5 m above a pool whose surface is tilted a little against the object frame's Y axis.
struct Scene {
  PlaneSurface plane{Tilted(Eigen::Vector3d::UnitY(), 0.03, -0.02), -0.4, 1.333};
  // Looking down (omega = -90 deg turns the -z viewing axis onto -Y), with some tilt and swing.
  Pose<double> pose = FreePose(DegToRad(-85.0), DegToRad(4.0), DegToRad(20.0), 0.3, 2.1, -0.2);
  double c_px = 1400.0;
};

TEST(FlatRefraction, AgreesWithShmutterBonfiglioliDisplacement) {
  // Eq. (1.6): the point P at depth t below the surface is displaced from the point of incidence S by
  // Delta = q_t t / F(w) along the surface. Build P from an image ray, solve back for S, compare.
  Scene s;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> px(-600.0, 600.0), depth(0.01, 5.0);
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d q = RayDirection(s.pose, s.c_px, px(rng), px(rng));
    const Eigen::Vector3d C = Center(s.pose);
    const double lambda = (s.plane.offset_m - s.plane.normal.dot(C)) / s.plane.normal.dot(q);  // eq. (1.4)
    const Eigen::Vector3d S_true = C + lambda * q;
    const double t = depth(rng);
    const Eigen::Vector3d delta = ShmutterBonfiglioliDisplacement(q, s.plane.normal, s.plane.n, t);
    const Eigen::Vector3d P = S_true + delta - t * s.plane.normal;
    FlatRefraction r;
    ASSERT_EQ(RefractFlat(C, P, s.plane, &r), RefractionStatus::kOk);
    // The displacement our S implies, against the seed's.
    const Eigen::Vector3d P0 = P + t * s.plane.normal;
    worst = std::max(worst, (P0 - r.point - delta).norm() / delta.norm());
    // Displaced away from the nadir: S lies between the nadir and P's foot (refraction bends towards
    // the normal, the seed's "displaced towards the nadir" seen from the image side).
    ASSERT_GT(r.t, 0.0);
    ASSERT_LT(r.t, 1.0);
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(FlatRefraction, IndexOneIsTheStraightLine) {
  Scene s;
  s.plane.n = 1.0;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0), depth(0.001, 4.0);
  const Eigen::Vector3d C = Center(s.pose);
  for (int k = 0; k < 1000; ++k) {
    const double t = depth(rng);
    Eigen::Vector3d P(u(rng), 0.0, u(rng));
    P += (s.plane.offset_m - t - s.plane.normal.dot(P)) * s.plane.normal;
    FlatRefraction r;
    ASSERT_EQ(RefractFlat(C, P, s.plane, &r), RefractionStatus::kOk);
    // S on the segment C-P: collinear to rounding and between the ends.
    const Eigen::Vector3d dir = (P - C).normalized();
    const Eigen::Vector3d off = (r.point - C) - dir * dir.dot(r.point - C);
    EXPECT_LT(off.norm(), 1e-14 * (P - C).norm());
    EXPECT_GT(dir.dot(r.point - C), 0.0);
    EXPECT_LT(dir.dot(r.point - C), (P - C).norm());
    EXPECT_LE(r.iterations, 2);  // the paraxial start is the exact root for n = 1
  }
}

TEST(FlatRefraction, TracedImageRayProjectsBackToTheSamePixel) {
  // Image ray -> surface -> vector Snell (eq. 15) -> depth: P. Forward model from P -> S -> collinearity.
  Scene s;
  double worst_px = 0.0;
  for (double x = -640.0; x <= 640.0; x += 80.0) {
    for (double y = -512.0; y <= 512.0; y += 64.0) {
      for (double depth : {0.001, 0.3, 2.0, 25.0}) {
        Eigen::Vector3d P;
        ASSERT_TRUE(TraceThroughPlane(Center(s.pose), RayDirection(s.pose, s.c_px, x, y), s.plane, depth, &P));
        FlatRefraction r;
        ASSERT_EQ(RefractFlat(Center(s.pose), P, s.plane, &r), RefractionStatus::kOk);
        const Eigen::Vector2d xy = Project(s.pose, s.c_px, r.point);
        worst_px = std::max(worst_px, (xy - Eigen::Vector2d(x, y)).norm());
      }
    }
  }
  EXPECT_LT(worst_px, 1e-9);
}

// Checks every IFT derivative of RefractFlat at (C, P, plane) against central differences.
void ExpectDerivativesMatch(const Eigen::Vector3d& C, const Eigen::Vector3d& P, const PlaneSurface& plane) {
  FlatRefraction r;
  ASSERT_EQ(RefractFlat(C, P, plane, &r), RefractionStatus::kOk);
  const double h = 1e-5;
  const double scale = 1.0 + (P - C).norm();
  auto solve = [&](Eigen::Vector3d c, Eigen::Vector3d p, PlaneSurface pl) {
    FlatRefraction q;
    EXPECT_EQ(RefractFlat(c, p, pl, &q, false), RefractionStatus::kOk);
    return q.point;
  };
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(j);
    const Eigen::Vector3d fd_c = CentralDiff([&](double d) { return solve(C + d * e, P, plane); }, h);
    const Eigen::Vector3d fd_p = CentralDiff([&](double d) { return solve(C, P + d * e, plane); }, h);
    EXPECT_LT((fd_c - r.d_center.col(j)).norm(), 1e-7) << "dS/dC col " << j;
    EXPECT_LT((fd_p - r.d_point.col(j)).norm(), 1e-7) << "dS/dP col " << j;
  }
  const Eigen::Vector3d fd_h = CentralDiff([&](double d) {
    PlaneSurface pl = plane;
    pl.offset_m += d;
    return solve(C, P, pl);
  }, h);
  const Eigen::Vector3d fd_n = CentralDiff([&](double d) {
    PlaneSurface pl = plane;
    pl.n += d;
    return solve(C, P, pl);
  }, h);
  for (int j = 0; j < 3; ++j) {  // any direction: S depends on normal / |normal|
    const Eigen::Vector3d fd_nrm = CentralDiff([&](double d) {
      PlaneSurface pl = plane;
      pl.normal = (pl.normal + d * Eigen::Vector3d::Unit(j)).normalized();
      return solve(C, P, pl);
    }, h);
    EXPECT_LT((fd_nrm - r.d_normal.col(j)).norm(), 1e-7 * scale) << "dS/dnormal col " << j;
  }
  EXPECT_LT((fd_h - r.d_offset).norm(), 1e-7);
  EXPECT_LT((fd_n - r.d_index).norm(), 1e-7 * scale);
}

TEST(FlatRefraction, DerivativesMatchFiniteDifferences) {
  Scene s;
  const Eigen::Vector3d C = Center(s.pose);
  for (const Eigen::Vector3d& P : {Eigen::Vector3d(0.5, -1.5, 0.7), Eigen::Vector3d(-2.0, -0.5, 1.0),
                                   Eigen::Vector3d(4.0, -3.0, -6.0), Eigen::Vector3d(0.31, -0.45, -0.21)}) {
    ExpectDerivativesMatch(C, P, s.plane);
  }
}

TEST(FlatRefraction, NadirRayHasFiniteDerivatives) {
  // d = 0: the parameterisation S = C0 + t (P0 - C0) is smooth there (eq. (*) depends on d^2).
  PlaneSurface plane{Eigen::Vector3d::UnitY(), 0.0, 1.333};
  const Eigen::Vector3d C(0.2, 3.0, -0.1), P(0.2, -2.0, -0.1);
  FlatRefraction r;
  ASSERT_EQ(RefractFlat(C, P, plane, &r), RefractionStatus::kOk);
  EXPECT_NEAR((r.point - Eigen::Vector3d(0.2, 0.0, -0.1)).norm(), 0.0, 1e-15);
  EXPECT_TRUE(r.d_center.allFinite() && r.d_point.allFinite());
  // Paraxial value: dS/dP tangential = t = n hC / (dP + n hC).
  EXPECT_NEAR(r.d_point(0, 0), 1.333 * 3.0 / (2.0 + 1.333 * 3.0), 1e-12);
  ExpectDerivativesMatch(C, P, plane);
}

TEST(FlatRefraction, WrongSidesAreReported) {
  PlaneSurface plane{Eigen::Vector3d::UnitY(), 0.0, 1.333};
  FlatRefraction r;
  EXPECT_EQ(RefractFlat({0, -1, 0}, {0, -2, 0}, plane, &r), RefractionStatus::kCameraNotInAir);
  EXPECT_EQ(RefractFlat({0, 1, 0}, {1, 0.5, 0}, plane, &r), RefractionStatus::kPointNotInWater);
  EXPECT_EQ(RefractFlat({0, 1, 0}, {1, 0.0, 0}, plane, &r), RefractionStatus::kPointNotInWater);
  EXPECT_STREQ(RefractionStatusName(RefractionStatus::kPointNotInWater), "point-not-in-water");
}

TEST(FlatRefraction, GrazingRaysConverge) {
  PlaneSurface plane{Eigen::Vector3d::UnitY(), 0.0, 1.333};
  FlatRefraction r;
  ASSERT_EQ(RefractFlat({0, 0.01, 0}, {1000.0, -0.01, 3.0}, plane, &r), RefractionStatus::kOk);
  EXPECT_LT(r.iterations, 60);
  // Snell holds at the solution: sin i = n sin r.
  const Eigen::Vector3d in = (r.point - Eigen::Vector3d(0, 0.01, 0)).normalized();
  const Eigen::Vector3d out = (Eigen::Vector3d(1000.0, -0.01, 3.0) - r.point).normalized();
  EXPECT_NEAR(in.cross(plane.normal).norm(), 1.333 * out.cross(plane.normal).norm(), 1e-9);
}

// A residual of the kind the engine will write: free pose (omega, phi, kappa rad; X0, Y0, Z0 m), the
// point in water, the surface offset H; index fixed.
struct FlatResidual {
  double x_obs, y_obs, c, n;
  Eigen::Vector3d normal;
  template <typename T>
  bool operator()(const T* pose6, const T* point, const T* offset, T* residual) const {
    const Pose<T> pose = FreePose(pose6[0], pose6[1], pose6[2], pose6[3], pose6[4], pose6[5]);
    T x, y;
    RefractionStatus st;
    if (!ProjectThroughPlane(pose, point, offset[0], T(n), normal, T(c), &x, &y, &st)) return false;
    residual[0] = x - x_obs;
    residual[1] = y - y_obs;
    return true;
  }
};

TEST(FlatRefraction, JetWrapperGivesTheJacobianOfTheProjection) {
  Scene s;
  FlatResidual f{10.0, -20.0, s.c_px, s.plane.n, s.plane.normal};
  double pose6[6] = {DegToRad(-85.0), DegToRad(4.0), DegToRad(20.0), 0.3, 2.1, -0.2};
  double point[3] = {0.5, -1.5, 0.7};
  double offset[1] = {s.plane.offset_m};
  const double* params[3] = {pose6, point, offset};
  ceres::AutoDiffCostFunction<FlatResidual, 2, 6, 3, 1> autodiff(new FlatResidual(f));
  ceres::NumericDiffOptions nd_opts;
  ceres::NumericDiffCostFunction<FlatResidual, ceres::RIDDERS, 2, 6, 3, 1> numeric(new FlatResidual(f),
                                                                                     ceres::TAKE_OWNERSHIP, 2, nd_opts);
  double r_ad[2], r_nd[2], j_ad[3][18], j_nd[3][18];
  double* jac_ad[3] = {j_ad[0], j_ad[1], j_ad[2]};
  double* jac_nd[3] = {j_nd[0], j_nd[1], j_nd[2]};
  ASSERT_TRUE(autodiff.Evaluate(params, r_ad, jac_ad));
  ASSERT_TRUE(numeric.Evaluate(params, r_nd, jac_nd));
  EXPECT_NEAR(r_ad[0], r_nd[0], 1e-12);
  const int sizes[3] = {6, 3, 1};
  for (int b = 0; b < 3; ++b)
    for (int k = 0; k < 2 * sizes[b]; ++k)
      EXPECT_NEAR(j_ad[b][k], j_nd[b][k], 1e-6 * (1.0 + std::abs(j_nd[b][k]))) << "block " << b << " entry " << k;
}

}  // namespace
}  // namespace cib::adjust::refraction
