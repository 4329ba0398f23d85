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

#include <Eigen/Core>
#include <ceres/ceres.h>

#include "camera_model.h"

namespace cib::adjust {

class CircularObservationAnalyticCost : public ceres::SizedCostFunction<2, 4, 1, 3, 3> {
 public:
  CircularObservationAnalyticCost(double x_corr, double y_corr, double c_px, double sigma_px, RotationOrder order)
      : x_corr_(x_corr), y_corr_(y_corr), c_px_(c_px), inv_sigma_(1.0 / sigma_px), order_(order) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    using M3 = Eigen::Matrix3d;
    using V3 = Eigen::Vector3d;
    const double* block = parameters[0];
    const double h = parameters[1][0];
    const double* image = parameters[2];
    const double* point = parameters[3];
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
    M3 f[6], df[6];
    int idx_omega, idx_phi, idx_kappa, idx_alpha, idx_theta, idx_nu;
    if (order_ == RotationOrder::kBlockThenImage) {
      idx_kappa = 0, idx_phi = 1, idx_omega = 2, idx_theta = 3, idx_nu = 4, idx_alpha = 5;
    } else {
      idx_theta = 0, idx_nu = 1, idx_alpha = 2, idx_kappa = 3, idx_phi = 4, idx_omega = 5;
    }
    rz(block[2], &f[idx_kappa], &df[idx_kappa]);
    ry(block[1], &f[idx_phi], &df[idx_phi]);
    rx(block[0], &f[idx_omega], &df[idx_omega]);
    rz(th, &f[idx_theta], &df[idx_theta]);
    rx(nu, &f[idx_nu], &df[idx_nu]);
    ry(al, &f[idx_alpha], &df[idx_alpha]);
    const double ca = std::cos(al), sa = std::sin(al), ct = std::cos(th), st = std::sin(th);
    const V3 centre(r * ca * ct, h + r * st, -r * sa * ct);
    const V3 d = V3(point[0], point[1], point[2]) - centre;
    V3 v[7];
    v[6] = d;
    for (int k = 5; k >= 0; --k) v[k] = f[k] * v[k + 1];
    const V3& p = v[0];
    if (!(p(2) < 0.0)) return false;
    const double iz = 1.0 / p(2);
    residuals[0] = (-c_px_ * p(0) * iz - x_corr_) * inv_sigma_;
    residuals[1] = (-c_px_ * p(1) * iz - y_corr_) * inv_sigma_;
    if (!jacobians) return true;
    // Prefix products pre[k] = f[0] ... f[k-1]; R = pre[6]. The suffix acts on d only:
    // v[k] = f[k] ... f[5] d, so p = v[0] and dp/dangle_k = pre[k] df[k] v[k+1] (matrix-vector work).
    M3 pre[7];
    pre[0].setIdentity();
    for (int k = 0; k < 6; ++k) pre[k + 1] = pre[k] * f[k];
    const M3& rot = pre[6];
    // d(residual)/dp (2 x 3), already divided by sigma.
    const double s = -c_px_ * iz * inv_sigma_;
    Eigen::Matrix<double, 2, 3> dres;
    dres << s, 0, -s * p(0) * iz, 0, s, -s * p(1) * iz;
    auto dp_dangle = [&](int k) -> V3 { return pre[k] * (df[k] * v[k + 1]); };
    if (jacobians[0]) {  // omega, phi, kappa, r
      Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> j(jacobians[0]);
      j.col(0) = dres * dp_dangle(idx_omega);
      j.col(1) = dres * dp_dangle(idx_phi);
      j.col(2) = dres * dp_dangle(idx_kappa);
      j.col(3) = dres * (-(rot * V3(ca * ct, st, -sa * ct)));
    }
    if (jacobians[1]) {  // h
      Eigen::Map<Eigen::Matrix<double, 2, 1>> j(jacobians[1]);
      j = dres * (-rot.col(1));
    }
    if (jacobians[2]) {  // alpha, theta, nu
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j(jacobians[2]);
      j.col(0) = dres * (dp_dangle(idx_alpha) - rot * V3(-r * sa * ct, 0.0, -r * ca * ct));
      j.col(1) = dres * (dp_dangle(idx_theta) - rot * V3(-r * ca * st, r * ct, r * sa * st));
      j.col(2) = dres * dp_dangle(idx_nu);
    }
    if (jacobians[3]) {  // X, Y, Z
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j(jacobians[3]);
      j = dres * rot;
    }
    return true;
  }

 private:
  double x_corr_, y_corr_, c_px_, inv_sigma_;
  RotationOrder order_;
};

}  // namespace cib::adjust

#endif
