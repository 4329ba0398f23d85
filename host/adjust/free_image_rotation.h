// Free-block images without the gimbal lock of omega, phi, kappa.
//
// A free image keeps the spec's six parameters (omega, phi, kappa, X0, Y0, Z0) as its values, but the
// adjustment solves for a local rotation increment delta about the camera axes instead of the three
// angles: R' = exp([delta]x) R(omega, phi, kappa). Near phi = +-90 deg omega and kappa turn about the
// same axis and their columns of the design matrix become dependent; delta has no such point.
//
//  * The cost functions of free images report, in the columns of omega, phi, kappa, the derivative
//    with respect to delta at delta = 0 (FreePoseLocal: R = (I + [delta]x) R0, exact to first order).
//  * FreeImageManifold applies a step: Plus rotates by exp([delta]x) and converts back to the
//    omega, phi, kappa nearest the previous values (same branch, no 2 pi jumps). Its PlusJacobian is
//    the identity because the Jacobian Ceres receives is already the tangent one.
//  * The cofactors of those three columns are those of delta (rad^2, camera axes x, y, z); the
//    covariance of omega, phi, kappa is M^-1 Q M^-T with M = d delta / d(omega, phi, kappa)
//    (FreeRotationTangent), defined except at the gimbal lock (det M = cos phi).
#ifndef CIB_ADJUST_FREE_IMAGE_ROTATION_H
#define CIB_ADJUST_FREE_IMAGE_ROTATION_H

#include <cmath>

#include <Eigen/Core>
#include <ceres/ceres.h>

#include "camera_model.h"

namespace cib::adjust {

// The value part of a double or a (nested) Jet.
inline double ScalarPart(double v) { return v; }
template <typename T, int N>
double ScalarPart(const ceres::Jet<T, N>& j) {
  return ScalarPart(j.a);
}

// Pose of a free image for the residuals: R0 = R(omega, phi, kappa) at the current values, with the
// derivatives of pose6[0..2] taken as the rotation increment delta about the camera axes.
template <typename T>
Pose<T> FreePoseLocal(const T* pose6) {
  const Mat3<double> r0 = RotationOpk(ScalarPart(pose6[0]), ScalarPart(pose6[1]), ScalarPart(pose6[2]));
  // delta: zero value, the derivative part of the angles.
  const T dx = pose6[0] - T(ScalarPart(pose6[0]));
  const T dy = pose6[1] - T(ScalarPart(pose6[1]));
  const T dz = pose6[2] - T(ScalarPart(pose6[2]));
  // (I + [delta]x) R0, [delta]x = [[0, -dz, dy], [dz, 0, -dx], [-dy, dx, 0]].
  Pose<T> pose;
  for (int j = 0; j < 3; ++j) {
    const double a = r0.m[0][j], b = r0.m[1][j], c = r0.m[2][j];
    pose.cam_from_object.m[0][j] = T(a) - dz * b + dy * c;
    pose.cam_from_object.m[1][j] = T(b) + dz * a - dx * c;
    pose.cam_from_object.m[2][j] = T(c) - dy * a + dx * b;
  }
  pose.center[0] = pose6[3];
  pose.center[1] = pose6[4];
  pose.center[2] = pose6[5];
  return pose;
}

// exp([w]x) (Rodrigues), w in radians.
inline Mat3<double> RotationExp(const double w[3]) {
  const double th = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  // sin(th)/th and (1 - cos th)/th^2, with their series below 1e-4 rad.
  const double a = th < 1e-4 ? 1.0 - th * th / 6.0 : std::sin(th) / th;
  const double b = th < 1e-4 ? 0.5 - th * th / 24.0 : (1.0 - std::cos(th)) / (th * th);
  const double k[3][3] = {{0, -w[2], w[1]}, {w[2], 0, -w[0]}, {-w[1], w[0], 0}};
  Mat3<double> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double kk = 0.0;
      for (int l = 0; l < 3; ++l) kk += k[i][l] * k[l][j];
      r.m[i][j] = (i == j ? 1.0 : 0.0) + a * k[i][j] + b * kk;
    }
  return r;
}

// log of a rotation matrix: w with exp([w]x) = r (|w| <= pi).
inline void RotationLog(const Mat3<double>& r, double w[3]) {
  const double tr = r.m[0][0] + r.m[1][1] + r.m[2][2];
  const double c = std::max(-1.0, std::min(1.0, 0.5 * (tr - 1.0)));
  const double th = std::acos(c);
  const double v[3] = {r.m[2][1] - r.m[1][2], r.m[0][2] - r.m[2][0], r.m[1][0] - r.m[0][1]};
  if (th < 1e-6) {
    for (int i = 0; i < 3; ++i) w[i] = 0.5 * v[i];
    return;
  }
  if (th < kPi - 1e-6) {
    const double f = th / (2.0 * std::sin(th));
    for (int i = 0; i < 3; ++i) w[i] = f * v[i];
    return;
  }
  // Near pi: the axis from the largest diagonal of (r + I) / 2 = n n^T.
  int i = 0;
  if (r.m[1][1] > r.m[i][i]) i = 1;
  if (r.m[2][2] > r.m[i][i]) i = 2;
  double n[3];
  n[i] = std::sqrt(std::max(0.0, 0.5 * (r.m[i][i] + 1.0)));
  for (int j = 0; j < 3; ++j)
    if (j != i) n[j] = 0.5 * (r.m[i][j] + r.m[j][i]) / (2.0 * n[i]);
  for (int j = 0; j < 3; ++j) w[j] = th * n[j];
}

// omega, phi, kappa of r on the branch nearest `previous` (radians): of the two solutions
// (omega, phi, kappa) and (omega + pi, pi - phi, kappa + pi), each angle unwrapped to within pi of
// its previous value, the one closest to previous. At the gimbal lock kappa keeps its previous value.
inline void OpkNearest(const Mat3<double>& r, const double previous[3], double opk[3]) {
  double om, ph, ka;
  OpkFromRotation(r, &om, &ph, &ka);
  if (std::hypot(r.m[2][1], r.m[2][2]) <= 1e-12) {
    // Only omega + kappa (phi = 90) or omega - kappa (phi = -90) is defined: om is that sum.
    ka = previous[2];
    om = ph > 0 ? om - ka : om + ka;
  }
  auto unwrap = [](double a, double ref) { return a + 2.0 * kPi * std::round((ref - a) / (2.0 * kPi)); };
  const double cand[2][3] = {{om, ph, ka}, {om + kPi, kPi - ph, ka + kPi}};
  for (int k = 0; k < 3; ++k) opk[k] = cand[0][k];
  double best = 1e300;
  for (const auto& c : cand) {
    double u[3], d = 0.0;
    for (int k = 0; k < 3; ++k) {
      u[k] = unwrap(c[k], previous[k]);
      d += (u[k] - previous[k]) * (u[k] - previous[k]);
    }
    if (d < best) {
      best = d;
      for (int k = 0; k < 3; ++k) opk[k] = u[k];
    }
  }
}

// x (+) delta for a free image: x, out = (omega, phi, kappa, X0, Y0, Z0); delta = (rotation increment
// about the camera axes (rad), centre increment (m)). out may alias x.
inline void FreeImagePlus(const double* x, const double* delta, double* out) {
  const Mat3<double> r = Multiply(RotationExp(delta), RotationOpk(x[0], x[1], x[2]));
  const double previous[3] = {x[0], x[1], x[2]};
  double opk[3];
  OpkNearest(r, previous, opk);
  for (int k = 0; k < 3; ++k) out[k] = opk[k];
  for (int k = 3; k < 6; ++k) out[k] = x[k] + delta[k];
}

// M = d delta / d(omega, phi, kappa) at these angles: column k is vee(dR/d angle_k R^T). det M = cos phi
// up to sign, so M is singular at the gimbal lock.
inline Eigen::Matrix3d FreeRotationTangent(double omega, double phi, double kappa) {
  using J = ceres::Jet<double, 3>;
  const Mat3<J> rj = RotationOpk(J(omega, 0), J(phi, 1), J(kappa, 2));
  Eigen::Matrix3d m;
  for (int k = 0; k < 3; ++k) {
    // S = dR R^T (skew): vee(S) = (S21, S02, S10).
    double s[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        s[i][j] = 0.0;
        for (int l = 0; l < 3; ++l) s[i][j] += rj.m[i][l].v[k] * rj.m[j][l].a;
      }
    m(0, k) = s[2][1];
    m(1, k) = s[0][2];
    m(2, k) = s[1][0];
  }
  return m;
}

class FreeImageManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 6; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    FreeImagePlus(x, delta, x_plus_delta);
    return true;
  }
  bool PlusJacobian(const double* /*x*/, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(jacobian).setIdentity();
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    const Mat3<double> ry = RotationOpk(y[0], y[1], y[2]), rx = RotationOpk(x[0], x[1], x[2]);
    Mat3<double> rxt;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) rxt.m[i][j] = rx.m[j][i];
    RotationLog(Multiply(ry, rxt), y_minus_x);
    for (int k = 3; k < 6; ++k) y_minus_x[k] = y[k] - x[k];
    return true;
  }
  bool MinusJacobian(const double* /*x*/, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(jacobian).setIdentity();
    return true;
  }
};

}  // namespace cib::adjust

#endif  // CIB_ADJUST_FREE_IMAGE_ROTATION_H
