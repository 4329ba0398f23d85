// Analytic Jacobian of the circular-block observation with straight rays and a fixed camera: the
// hot path of every adjustment (tests/adjust/jacobian_test.cc checks it against autodiff and the
// thesis's Appendix I/II). Residual and parameter blocks as CircularObservationCost (residuals.h).
//
// R(omega, phi, kappa) of eq. (16) is the product Rz(kappa) Ry(phi) Rx(omega) of the spec's
// elementary rotations, and M = Rz(theta) Rx(nu) Ry(alpha), so every angle enters R through one
// elementary factor: dR/dangle is the same product with that factor replaced by its derivative.
// With d = P - C, p = R d (camera coordinates), x = -c p0/p2, y = -c p1/p2:
//   dp/dP = R, dp/dC = -R, dp/dangle = (dR/dangle) d - R dC/dangle,
// and the centre terms of alpha and theta.
//   C = (r ca ct, h + r st, -r sa ct) (eq. 46 with the sign of eq. 31).
#ifndef CIB_ADJUST_CIRCULAR_ANALYTIC_COST_H
#define CIB_ADJUST_CIRCULAR_ANALYTIC_COST_H

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <ceres/ceres.h>

#include "camera_model.h"

namespace cib::adjust {

// The part of an observation that depends only on its pose (block, height, image): R, the
// derivative of R by each of the six angles, the projection centre and the centre terms. It is the
// same for every observation of an image, so it is computed once per image and parameter values and
// kept in a small per-thread table (see PoseTermsFor). Angles in the order omega, phi, kappa, alpha,
// theta, nu.
struct CircularPoseTerms {
  double key[8];
  int order = -1;
  bool with_derivatives = false;
  Eigen::Matrix3d rot;
  Eigen::Matrix3d d_rot[6];
  Eigen::Vector3d centre;
  Eigen::Vector3d rot_dc_r, rot_dc_alpha, rot_dc_theta;  // R dC/dr, R dC/dalpha, R dC/dtheta
};

// Computes the pose terms of eq. (46)-(49) (and the derivatives when asked).
inline void ComputeCircularPoseTerms(const double* block, double h, const double* image, RotationOrder order,
                                     bool with_derivatives, CircularPoseTerms* out) {
  using M3 = Eigen::Matrix3d;
  using V3 = Eigen::Vector3d;
  const double r = block[3], al = image[0], th = image[1], nu = image[2];
  // Elementary rotations (spec forms) and their derivatives, written element by element (Eigen's
  // comma initialiser was 12 % of a thesis-size solve).
  auto rx = [](double a, M3* m, M3* dm) {
    const double c = std::cos(a), s = std::sin(a);
    m->setZero();
    (*m)(0, 0) = 1, (*m)(1, 1) = c, (*m)(1, 2) = s, (*m)(2, 1) = -s, (*m)(2, 2) = c;
    dm->setZero();
    (*dm)(1, 1) = -s, (*dm)(1, 2) = c, (*dm)(2, 1) = -c, (*dm)(2, 2) = -s;
  };
  auto ry = [](double a, M3* m, M3* dm) {
    const double c = std::cos(a), s = std::sin(a);
    m->setZero();
    (*m)(0, 0) = c, (*m)(0, 2) = -s, (*m)(1, 1) = 1, (*m)(2, 0) = s, (*m)(2, 2) = c;
    dm->setZero();
    (*dm)(0, 0) = -s, (*dm)(0, 2) = -c, (*dm)(2, 0) = c, (*dm)(2, 2) = -s;
  };
  auto rz = [](double a, M3* m, M3* dm) {
    const double c = std::cos(a), s = std::sin(a);
    m->setZero();
    (*m)(0, 0) = c, (*m)(0, 1) = s, (*m)(1, 0) = -s, (*m)(1, 1) = c, (*m)(2, 2) = 1;
    dm->setZero();
    (*dm)(0, 0) = -s, (*dm)(0, 1) = c, (*dm)(1, 0) = -c, (*dm)(1, 1) = -s;
  };
  // Factors in product order. eq. 28: Rz(k) Ry(p) Rx(o) Rz(t) Rx(n) Ry(a); eq. 30: Rz(t) Rx(n) Ry(a) Rz(k) Ry(p) Rx(o).
  // slot[angle] is the factor's position, angles in the order omega, phi, kappa, alpha, theta, nu.
  static constexpr int kSlot28[6] = {2, 1, 0, 5, 3, 4};
  static constexpr int kSlot30[6] = {5, 4, 3, 2, 0, 1};
  const int* slot = order == RotationOrder::kBlockThenImage ? kSlot28 : kSlot30;
  M3 f[6], df[6];
  rx(block[0], &f[slot[0]], &df[slot[0]]);
  ry(block[1], &f[slot[1]], &df[slot[1]]);
  rz(block[2], &f[slot[2]], &df[slot[2]]);
  ry(al, &f[slot[3]], &df[slot[3]]);
  rz(th, &f[slot[4]], &df[slot[4]]);
  rx(nu, &f[slot[5]], &df[slot[5]]);
  const double ca = std::cos(al), sa = std::sin(al), ct = std::cos(th), st = std::sin(th);
  out->centre = V3(r * ca * ct, h + r * st, -r * sa * ct);
  // Prefix products pre[k] = f[0] ... f[k-1] and suffixes suf[k] = f[k] ... f[5]; R = pre[6], and
  // dR/dangle = pre[k] df[k] suf[k+1] for the angle in factor k.
  M3 pre[7], suf[7];
  pre[0].setIdentity();
  suf[6].setIdentity();
  for (int k = 0; k < 6; ++k) pre[k + 1] = pre[k] * f[k];
  out->rot = pre[6];
  out->with_derivatives = with_derivatives;
  if (!with_derivatives) return;
  for (int k = 5; k >= 0; --k) suf[k] = f[k] * suf[k + 1];
  for (int a = 0; a < 6; ++a) out->d_rot[a] = pre[slot[a]] * df[slot[a]] * suf[slot[a] + 1];
  out->rot_dc_r = out->rot * V3(ca * ct, st, -sa * ct);
  out->rot_dc_alpha = out->rot * V3(-r * sa * ct, 0.0, -r * ca * ct);
  out->rot_dc_theta = out->rot * V3(-r * ca * st, r * ct, r * sa * st);
}

// The pose terms of (block, h, image) from this thread's table, computed on a miss. Entries are
// found by the image block's address and used only when all eight values and the order match, so
// a stale entry is never used; the table only saves the recomputation for the next observation of
// the same image (the Schur LM visits observations by image, Ceres by point).
inline const CircularPoseTerms& PoseTermsFor(const double* block, double h, const double* image, RotationOrder order,
                                              bool with_derivatives) {
  constexpr int kBits = 10;
  thread_local std::vector<CircularPoseTerms> table(size_t{1} << kBits);
  const std::uintptr_t a = reinterpret_cast<std::uintptr_t>(image);
  CircularPoseTerms& e = table[static_cast<size_t>(((a >> 3) * 0x9E3779B97F4A7C15ull) >> (64 - kBits))];
  const double key[8] = {block[0], block[1], block[2], block[3], h, image[0], image[1], image[2]};
  bool hit = e.order == static_cast<int>(order) && (e.with_derivatives || !with_derivatives);
  for (int k = 0; k < 8 && hit; ++k) hit = e.key[k] == key[k];
  if (!hit) {
    ComputeCircularPoseTerms(block, h, image, order, with_derivatives, &e);
    for (int k = 0; k < 8; ++k) e.key[k] = key[k];
    e.order = static_cast<int>(order);
  }
  return e;
}

class CircularObservationAnalyticCost : public ceres::SizedCostFunction<2, 4, 1, 3, 3> {
 public:
  CircularObservationAnalyticCost(double x_corr, double y_corr, double c_px, double sigma_px, RotationOrder order)
      : x_corr_(x_corr), y_corr_(y_corr), c_px_(c_px), inv_sigma_(1.0 / sigma_px), order_(order) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    using V3 = Eigen::Vector3d;
    const double* point = parameters[3];
    const CircularPoseTerms& pose = PoseTermsFor(parameters[0], parameters[1][0], parameters[2], order_, jacobians != nullptr);
    const V3 d = V3(point[0], point[1], point[2]) - pose.centre;
    const V3 p = pose.rot * d;
    if (!(p(2) < 0.0)) return false;
    const double iz = 1.0 / p(2);
    residuals[0] = (-c_px_ * p(0) * iz - x_corr_) * inv_sigma_;
    residuals[1] = (-c_px_ * p(1) * iz - y_corr_) * inv_sigma_;
    if (!jacobians) return true;
    // With d = P - C and p = R d: dp/dangle = (dR/dangle) d - R dC/dangle, dp/dP = R, dp/dC = -R.
    // d(residual)/dp (2 x 3), already divided by sigma.
    const double s = -c_px_ * iz * inv_sigma_;
    Eigen::Matrix<double, 2, 3> dres;
    dres << s, 0, -s * p(0) * iz, 0, s, -s * p(1) * iz;
    if (jacobians[0]) {  // omega, phi, kappa, r
      Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> j(jacobians[0]);
      j.col(0) = dres * (pose.d_rot[0] * d);
      j.col(1) = dres * (pose.d_rot[1] * d);
      j.col(2) = dres * (pose.d_rot[2] * d);
      j.col(3) = -(dres * pose.rot_dc_r);
    }
    if (jacobians[1]) {  // h
      Eigen::Map<Eigen::Matrix<double, 2, 1>> j(jacobians[1]);
      j = dres * (-pose.rot.col(1));
    }
    if (jacobians[2]) {  // alpha, theta, nu
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j(jacobians[2]);
      j.col(0) = dres * (pose.d_rot[3] * d - pose.rot_dc_alpha);
      j.col(1) = dres * (pose.d_rot[4] * d - pose.rot_dc_theta);
      j.col(2) = dres * (pose.d_rot[5] * d);
    }
    if (jacobians[3]) {  // X, Y, Z
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j(jacobians[3]);
      j = dres * pose.rot;
    }
    return true;
  }

 private:
  double x_corr_, y_corr_, c_px_, inv_sigma_;
  RotationOrder order_;
};

}  // namespace cib::adjust

#endif
