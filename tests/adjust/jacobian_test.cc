// The Jacobians Ceres computes (autodiff of residuals.h) against the partial derivatives printed in
// the thesis: Appendix I (basic model, R = R0 * Ry(alpha)) and Appendix II (refined model,
// R = R0 * Rz(theta) Rx(nu) Ry(alpha)), evaluated on sample values. Each appendix formula gives
// dZx, dZy, dN; the image derivative is dx = -c (dZx N - dN Zx) / N^2.
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "free_analytic_cost.h"
#include "residuals.h"

namespace cib::adjust {
namespace {

struct Sample {
  double om = 0.1, ph = 0.2, ka = 0.3, r = 0.6, h = 0.05, al = 0.7, th = 0.0, nu = 0.0;
  double X = 3.0, Y = 1.0, Z = -4.0;
  double c = 1400.0;
};

// All 11 columns of the Jacobian: block (omega, phi, kappa, r), h, image (alpha, theta, nu), point (X, Y, Z).
void AutodiffJacobian(const Sample& s, double jx[11], double jy[11], double* zx_over_n, double* zy_over_n) {
  std::unique_ptr<ceres::CostFunction> cost(
      CircularObservationCost<>::Create(0.0, 0.0, s.c, 1.0, RotationOrder::kBlockThenImage));
  const double block[4] = {s.om, s.ph, s.ka, s.r}, height[1] = {s.h}, image[3] = {s.al, s.th, s.nu},
               point[3] = {s.X, s.Y, s.Z};
  const double* params[4] = {block, height, image, point};
  double jb[8], jh[2], ji[6], jp[6], res[2];
  double* jac[4] = {jb, jh, ji, jp};
  ASSERT_TRUE(cost->Evaluate(params, res, jac));
  *zx_over_n = res[0];
  *zy_over_n = res[1];
  const int sizes[4] = {4, 1, 3, 3};
  double* blocks[4] = {jb, jh, ji, jp};
  int col = 0;
  for (int b = 0; b < 4; ++b)
    for (int k = 0; k < sizes[b]; ++k, ++col) {
      jx[col] = blocks[b][k];
      jy[col] = blocks[b][sizes[b] + k];
    }
}

struct Numer {
  double zx, zy, n;
};

Numer Numerators(const Sample& s) {
  const Pose<double> pose = CircularPose(s.om, s.ph, s.ka, s.r, s.h, s.al, s.th, s.nu);
  const double p[3] = {s.X, s.Y, s.Z};
  double pc[3];
  PointInCamera(pose, p, pc);
  return {pc[0], pc[1], pc[2]};
}

void ExpectDerivative(const Sample& s, double dzx, double dzy, double dn, double ad_x, double ad_y, const char* what) {
  const Numer f = Numerators(s);
  const double dx = -s.c * (dzx * f.n - dn * f.zx) / (f.n * f.n);
  const double dy = -s.c * (dzy * f.n - dn * f.zy) / (f.n * f.n);
  EXPECT_NEAR(ad_x, dx, 1e-9 * (1.0 + std::abs(dx))) << what << " (x)";
  EXPECT_NEAR(ad_y, dy, 1e-9 * (1.0 + std::abs(dy))) << what << " (y)";
}

TEST(JacobianAppendixI, BasicModel) {
  const Sample s;
  double jx[11], jy[11], rx, ry;
  AutodiffJacobian(s, jx, jy, &rx, &ry);
  const double so = std::sin(s.om), co = std::cos(s.om), sp = std::sin(s.ph), cp = std::cos(s.ph);
  const double sk = std::sin(s.ka), ck = std::cos(s.ka), sa = std::sin(s.al), ca = std::cos(s.al);
  const double xg = s.X - s.r * ca, yg = s.Y - s.h, zg = s.Z + s.r * sa;
  // X_obj
  ExpectDerivative(s, cp * ck * ca + (so * sk - co * sp * ck) * sa, -cp * sk * ca + (so * ck + co * sp * sk) * sa,
                   sp * ca + co * cp * sa, jx[8], jy[8], "X_obj");
  // Y_obj
  ExpectDerivative(s, co * sk + so * sp * ck, co * ck - so * sp * sk, -so * cp, jx[9], jy[9], "Y_obj");
  // Z_obj
  ExpectDerivative(s, -cp * ck * sa + (so * sk - co * sp * ck) * ca, cp * sk * sa + (so * ck + co * sp * sk) * ca,
                   -sp * sa + co * cp * ca, jx[10], jy[10], "Z_obj");
  // omega (Appendix I writes Xg - r cos(alpha) for X_obj - r cos(alpha), Yg for Y_obj - h)
  ExpectDerivative(s,
                   sa * (co * sk + so * sp * ck) * (s.X - s.r * ca) + (-so * sk + co * sp * ck) * yg +
                       ca * (co * sk + so * sp * ck) * zg,
                   (co * ck - so * sp * sk) * sa * (s.X - s.r * ca) + (-so * ck - co * sp * sk) * yg +
                       (co * ck - so * sp * sk) * ca * zg,
                   -sa * so * cp * xg - co * cp * yg - ca * so * cp * zg, jx[0], jy[0], "omega");
  // phi
  ExpectDerivative(s,
                   (-sp * ck * ca - co * cp * ck * sa) * xg + so * cp * ck * yg + (sp * ck * sa - co * cp * ck * ca) * zg,
                   (sp * sk * ca + co * cp * sk * sa) * xg - so * cp * sk * yg + (-sp * sk * sa + co * cp * sk * ca) * zg,
                   (cp * ca - co * sp * sa) * xg + so * sp * yg + (-cp * sa - co * sp * ca) * zg, jx[1], jy[1], "phi");
  // kappa
  ExpectDerivative(s,
                   (-cp * sk * ca + (so * ck + co * sp * sk) * sa) * xg + (co * ck - so * sp * sk) * yg +
                       (cp * sk * sa + (so * ck + co * sp * sk) * ca) * zg,
                   (-cp * ck * ca + (-so * sk + co * sp * ck) * sa) * xg + (-co * sk - so * sp * ck) * yg +
                       (cp * ck * sa + (-so * sk + co * sp * ck) * ca) * zg,
                   0.0, jx[2], jy[2], "kappa");
  // radius
  ExpectDerivative(s,
                   -(cp * ck * ca + (so * sk - co * sp * ck) * sa) * ca +
                       (-cp * ck * sa + (so * sk - co * sp * ck) * ca) * sa,
                   -(-cp * sk * ca + (so * ck + co * sp * sk) * sa) * ca +
                       (cp * sk * sa + (so * ck + co * sp * sk) * ca) * sa,
                   -(sp * ca + co * cp * sa) * ca + (-sp * sa + co * cp * ca) * sa, jx[3], jy[3], "radius");
}

TEST(JacobianAppendixII, RefinedModel) {
  Sample s;
  s.h = 0.0;  // Appendix II has no block height
  s.th = 0.05;
  s.nu = -0.03;
  double jx[11], jy[11], rx, ry;
  AutodiffJacobian(s, jx, jy, &rx, &ry);
  const double so = std::sin(s.om), co = std::cos(s.om), sp = std::sin(s.ph), cp = std::cos(s.ph);
  const double sk = std::sin(s.ka), ck = std::cos(s.ka), sa = std::sin(s.al), ca = std::cos(s.al);
  const double st = std::sin(s.th), ct = std::cos(s.th), sn = std::sin(s.nu), cn = std::cos(s.nu);
  const double xg = s.X - s.r * ca * ct, yg = s.Y - s.r * st, zg = s.Z + s.r * sa * ct;
  const double m00 = ct * ca + sn * sa * st, m10 = -st * ca + sn * sa * ct, m20 = cn * sa;  // columns of M
  const double m02 = -ct * sa + st * sn * ca, m12 = st * sa + ct * sn * ca, m22 = cn * ca;
  // X_obj
  ExpectDerivative(s, cp * ck * m00 + (so * sp * ck + co * sk) * m10 + (-co * sp * ck + so * sk) * m20,
                   -cp * sk * m00 + (-so * sp * sk + co * ck) * m10 + (co * sp * sk + so * ck) * m20,
                   sp * m00 - so * cp * m10 + co * cp * m20, jx[8], jy[8], "X_obj");
  // Y_obj
  ExpectDerivative(s, cp * ck * st * cn + (so * sp * ck + co * sk) * ct * cn - (-co * sp * ck + so * sk) * sn,
                   -cp * sk * st * cn + (-so * sp * sk + co * ck) * ct * cn - (co * sp * sk + so * ck) * sn,
                   sp * st * cn - so * cp * ct * cn - co * cp * sn, jx[9], jy[9], "Y_obj");
  // Z_obj
  ExpectDerivative(s, cp * ck * m02 + (so * sp * ck + co * sk) * m12 + (-co * sp * ck + so * sk) * m22,
                   -cp * sk * m02 + (-so * sp * sk + co * ck) * m12 + (co * sp * sk + so * ck) * m22,
                   sp * m02 - so * cp * m12 + co * cp * m22, jx[10], jy[10], "Z_obj");
  // omega
  const double ax = co * sp * ck - so * sk, bx = so * sp * ck + co * sk;
  const double ay = -co * sp * sk - so * ck, by = -so * sp * sk + co * ck;
  ExpectDerivative(s, (ax * m10 + bx * m20) * xg + (ax * ct * cn - bx * sn) * yg + (ax * m12 + bx * m22) * zg,
                   (ay * m10 + by * m20) * xg + (ay * ct * cn - by * sn) * yg + (ay * m12 + by * m22) * zg,
                   (-co * cp * m10 - so * cp * m20) * xg + (-co * cp * ct * cn + so * cp * sn) * yg +
                       (-co * cp * m12 - so * cp * m22) * zg,
                   jx[0], jy[0], "omega");
}

// The columns the appendices leave to the reader (alpha, theta, nu, h) against central differences.
TEST(JacobianAppendixII, ImageParametersByCentralDifferences) {
  Sample s;
  s.th = 0.05;
  s.nu = -0.03;
  double jx[11], jy[11], rx, ry;
  AutodiffJacobian(s, jx, jy, &rx, &ry);
  const double h = 1e-6;
  auto eval = [&](int col, double delta, double* x, double* y) {
    Sample t = s;
    double* v[11] = {&t.om, &t.ph, &t.ka, &t.r, &t.h, &t.al, &t.th, &t.nu, &t.X, &t.Y, &t.Z};
    *v[col] += delta;
    double ix[11], iy[11];
    AutodiffJacobian(t, ix, iy, x, y);
  };
  for (int col = 0; col < 11; ++col) {
    double xp, yp, xm, ym;
    eval(col, h, &xp, &yp);
    eval(col, -h, &xm, &ym);
    EXPECT_NEAR(jx[col], (xp - xm) / (2 * h), 1e-4 * (1.0 + std::abs(jx[col]))) << "column " << col;
    EXPECT_NEAR(jy[col], (yp - ym) / (2 * h), 1e-4 * (1.0 + std::abs(jy[col]))) << "column " << col;
  }
}

}  // namespace
}  // namespace cib::adjust

#include "circular_analytic_cost.h"

namespace cib::adjust {
namespace {

// The analytic cost (hot path) against the autodiff functor, both rotation orders, refined angles.
TEST(JacobianAnalytic, MatchesAutodiff) {
  for (RotationOrder order : {RotationOrder::kBlockThenImage, RotationOrder::kImageThenBlock}) {
    std::unique_ptr<ceres::CostFunction> ad(CircularObservationCost<>::Create(3.0, -2.0, 1400.0, 0.7, order));
    CircularObservationAnalyticCost an(3.0, -2.0, 1400.0, 0.7, order);
    const double block[4] = {0.1, 0.2, 0.3, 0.6}, height[1] = {0.05}, image[3] = {0.7, 0.04, -0.03},
                 point[3] = {3.0, 1.0, -4.0};
    const double* params[4] = {block, height, image, point};
    double ja[4][6], jb[4][6], ra[2], rb[2];
    double* pa[4] = {ja[0], ja[1], ja[2], ja[3]};
    double* pb[4] = {jb[0], jb[1], jb[2], jb[3]};
    ASSERT_TRUE(ad->Evaluate(params, ra, pa));
    ASSERT_TRUE(an.Evaluate(params, rb, pb));
    EXPECT_NEAR(ra[0], rb[0], 1e-10);
    EXPECT_NEAR(ra[1], rb[1], 1e-10);
    const int sizes[4] = {4, 1, 3, 3};
    for (int b = 0; b < 4; ++b)
      for (int k = 0; k < 2 * sizes[b]; ++k) EXPECT_NEAR(ja[b][k], jb[b][k], 1e-9 * (1 + std::abs(ja[b][k]))) << b << " " << k;
  }
}

}  // namespace
}  // namespace cib::adjust

namespace cib::adjust {
namespace {

// Free images are solved for a rotation increment about the camera axes (free_image_rotation.h): the
// analytic cost, the autodiff functor and numeric differentiation through FreeImagePlus agree.
TEST(FreeAnalyticCost, MatchesAutodiffAndNumericThroughTheManifold) {
  for (const double phi : {0.3, kPi / 2.0, -kPi / 2.0 + 1e-9, 2.8}) {
    const double pose6[6] = {0.2, phi, -0.4, 0.5, -0.3, 8.0};
    // A point in front of the camera: C + R^T (1, -0.5, -6).
    const Pose<double> pose = FreePose(pose6[0], pose6[1], pose6[2], pose6[3], pose6[4], pose6[5]);
    double point[3];
    for (int j = 0; j < 3; ++j)
      point[j] = pose6[3 + j] + pose.cam_from_object.m[0][j] * 1.0 - pose.cam_from_object.m[1][j] * 0.5 -
                 pose.cam_from_object.m[2][j] * 6.0;
    FreeObservationAnalyticCost analytic(10.0, -20.0, 1400.0, 0.5);
    std::unique_ptr<ceres::CostFunction> autodiff(FreeObservationCost<>::Create(10.0, -20.0, 1400.0, 0.5));
    const double* params[2] = {pose6, point};
    double ja[2][12], jb[2][12], ra[2], rb[2];
    double* pa[2] = {ja[0], ja[1]};
    double* pb[2] = {jb[0], jb[1]};
    ASSERT_TRUE(analytic.Evaluate(params, ra, pa));
    ASSERT_TRUE(autodiff->Evaluate(params, rb, pb));
    for (int r = 0; r < 2; ++r) EXPECT_NEAR(ra[r], rb[r], 1e-9);
    for (int k = 0; k < 12; ++k) EXPECT_NEAR(ja[0][k], jb[0][k], 1e-7 * (1.0 + std::abs(jb[0][k]))) << phi;
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(ja[1][k], jb[1][k], 1e-7 * (1.0 + std::abs(jb[1][k]))) << phi;
    // Numeric: e(x (+) h e_k) - e(x (+) -h e_k) over 2h, the step applied by the manifold.
    for (int k = 0; k < 6; ++k) {
      const double h = 1e-6;
      double delta[6] = {0, 0, 0, 0, 0, 0}, xp[6], xm[6], rp[2], rm[2];
      delta[k] = h;
      FreeImagePlus(pose6, delta, xp);
      delta[k] = -h;
      FreeImagePlus(pose6, delta, xm);
      const double* pp[2] = {xp, point};
      const double* pm[2] = {xm, point};
      ASSERT_TRUE(analytic.Evaluate(pp, rp, nullptr));
      ASSERT_TRUE(analytic.Evaluate(pm, rm, nullptr));
      for (int r = 0; r < 2; ++r)
        EXPECT_NEAR(ja[0][r * 6 + k], (rp[r] - rm[r]) / (2 * h), 1e-5 * (1.0 + std::abs(ja[0][r * 6 + k])))
            << "phi " << phi << " coordinate " << k;
    }
  }
}

TEST(FreeImageRotation, PlusKeepsTheBranchAndMinusInvertsIt) {
  // phi beyond 90 deg (a camera turned round, phi = 180 + alpha) stays on its branch.
  const double x[6] = {0.1, kPi + 0.3, -0.2, 1.0, 2.0, 3.0};
  const double delta[6] = {1e-3, -2e-3, 5e-4, 0.1, 0.0, -0.1};
  double y[6];
  FreeImagePlus(x, delta, y);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(y[k], x[k], 0.01) << k;
  // Same rotation as exp([delta]x) R(x).
  const Mat3<double> want = Multiply(RotationExp(delta), RotationOpk(x[0], x[1], x[2]));
  const Mat3<double> got = RotationOpk(y[0], y[1], y[2]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(got.m[i][j], want.m[i][j], 1e-12);
  FreeImageManifold m;
  double back[6];
  ASSERT_TRUE(m.Minus(y, x, back));
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(back[k], delta[k], 1e-12) << k;
  // At the gimbal lock (phi = 90 deg) a step keeps kappa's value and moves omega + kappa.
  const double lock[6] = {0.2, kPi / 2.0, -0.4, 0, 0, 0};
  const double turn[6] = {0, 0, 1e-3, 0, 0, 0};  // about the camera's optical axis
  FreeImagePlus(lock, turn, y);
  const Mat3<double> w2 = Multiply(RotationExp(turn), RotationOpk(lock[0], lock[1], lock[2]));
  const Mat3<double> g2 = RotationOpk(y[0], y[1], y[2]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(g2.m[i][j], w2.m[i][j], 1e-12);
}

TEST(FreeImageRotation, TangentIsTheInverseOfTheAngleDerivative) {
  // d(omega, phi, kappa)/d delta by numeric differentiation of the conversion equals M^-1.
  const double x[6] = {0.4, -0.7, 1.1, 0, 0, 0};
  const Eigen::Matrix3d minv = FreeRotationTangent(x[0], x[1], x[2]).inverse();
  for (int k = 0; k < 3; ++k) {
    const double h = 1e-7;
    double d[6] = {0, 0, 0, 0, 0, 0}, yp[6], ym[6];
    d[k] = h;
    FreeImagePlus(x, d, yp);
    d[k] = -h;
    FreeImagePlus(x, d, ym);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(minv(a, k), (yp[a] - ym[a]) / (2 * h), 1e-6) << a << " " << k;
  }
  EXPECT_NEAR(std::abs(FreeRotationTangent(0.3, kPi / 2.0, 0.2).determinant()), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(FreeRotationTangent(0.3, 0.5, 0.2).determinant()), std::cos(0.5), 1e-12);
}

}  // namespace
}  // namespace cib::adjust
