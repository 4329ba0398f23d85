// Self-calibration residual with an analytic Jacobian: the whole camera model of the spec (c, cx, cy,
// a, b, k1, k2, k3, p1, p2; camera_model.h) as one extra parameter block, for any ray model.
//
// Every ray model ends in the collinearity of eq. (15), linear in c: the ideal image point is
// s = c * (x1, y1) with (x1, y1) the projection of a camera with c = 1. With a fixed camera the
// engine compares s with the corrected observation f(x_obs) (eq. 17, 20). With the camera estimated
// that comparison, whitened by the observation's sigma, would let the parameters rescale the noise
// (the residual's noise is f's Jacobian times the pixel noise, so e.g. a smaller affinity a shrinks
// it: a bias of about -n sigma_a^2 where a is weakly determined). So the residual is measured where
// the noise is, in observed image coordinates:
//   e = (x_pred - x_obs) / sigma,  f(x_pred; a, b, k, p) = s,  x_obs = (u - cx, cy - v),
// i.e. the ideal point distorted by the inverse of the correction (Newton on the 2 x 2 system from
// x_obs), compared with the observation. To first order e = F^-1 (s - f(x_obs)) / sigma with
// F = df/dx: the spec's v = s - f(x_obs) weighted by its propagated covariance F Q F^T.
// Derivatives (implicit function theorem, F and G = df/d(a..p2) at x_pred):
//   de/dq = F^-1 c dx1/dq / sigma (pose, point: the unit-camera cost's Jacobian), de/dc = F^-1 x1 / sigma,
//   de/dcx = (1, 0) / sigma, de/dcy = (0, -1) / sigma, de/d(a..p2) = -F^-1 G / sigma.
#ifndef CIB_ADJUST_SELF_CALIBRATED_COST_H
#define CIB_ADJUST_SELF_CALIBRATED_COST_H

#include <cmath>
#include <memory>

#include <ceres/ceres.h>

#include "camera_model.h"

namespace cib::adjust {

class SelfCalibratedObservationCost : public ceres::CostFunction {
 public:
  // inner: unit-camera projection (2 residuals: x1, y1; c = 1, zero observation, sigma 1), owned.
  // Parameter blocks: inner's, then the camera block intr[10].
  SelfCalibratedObservationCost(ceres::CostFunction* inner, double u_px, double v_px, double sigma_px)
      : inner_(inner), u_px_(u_px), v_px_(v_px), inv_sigma_(1.0 / sigma_px) {
    set_num_residuals(2);
    *mutable_parameter_block_sizes() = inner_->parameter_block_sizes();
    mutable_parameter_block_sizes()->push_back(kCameraParameterCount);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int n_inner = static_cast<int>(inner_->parameter_block_sizes().size());
    const double* intr = parameters[n_inner];
    double unit[2];
    if (!inner_->Evaluate(parameters, unit, jacobians)) return false;
    const double c = intr[0];
    const double s[2] = {c * unit[0], c * unit[1]};
    // x_pred: f(x_pred) = s, Newton from the observation. CorrectPixelWithJacobian takes pixel
    // coordinates: a point x in image coordinates is the pixel (cx + x, cy - y).
    const double x_obs = u_px_ - intr[1], y_obs = intr[2] - v_px_;
    double xp = x_obs, yp = y_obs, jac[2 * kCameraParameterCount], f[2], fi[4];
    bool converged = false;
    for (int it = 0; it < 30 && !converged; ++it) {
      CorrectPixelWithJacobian(intr, intr[1] + xp, intr[2] - yp, &f[0], &f[1], jac);
      // F = df/d(x, y): column x is -d/dcx, column y is d/dcy.
      const double f11 = -jac[1], f12 = jac[2], f21 = -jac[kCameraParameterCount + 1], f22 = jac[kCameraParameterCount + 2];
      const double det = f11 * f22 - f12 * f21;
      if (!(std::abs(det) > 1e-12)) return false;
      fi[0] = f22 / det, fi[1] = -f12 / det, fi[2] = -f21 / det, fi[3] = f11 / det;
      const double ex = f[0] - s[0], ey = f[1] - s[1];
      const double dx = fi[0] * ex + fi[1] * ey, dy = fi[2] * ex + fi[3] * ey;
      xp -= dx;
      yp -= dy;
      converged = std::abs(dx) + std::abs(dy) < 1e-10 * (1.0 + std::abs(xp) + std::abs(yp));
    }
    if (!converged) return false;
    residuals[0] = (xp - x_obs) * inv_sigma_;
    residuals[1] = (yp - y_obs) * inv_sigma_;
    if (!jacobians) return true;
    // F^-1 and G at x_pred (the last Newton step moved it by < 1e-10: refresh for exactness).
    CorrectPixelWithJacobian(intr, intr[1] + xp, intr[2] - yp, &f[0], &f[1], jac);
    {
      const double f11 = -jac[1], f12 = jac[2], f21 = -jac[kCameraParameterCount + 1], f22 = jac[kCameraParameterCount + 2];
      const double det = f11 * f22 - f12 * f21;
      fi[0] = f22 / det, fi[1] = -f12 / det, fi[2] = -f21 / det, fi[3] = f11 / det;
    }
    const double k = c * inv_sigma_;
    for (int b = 0; b < n_inner; ++b) {
      if (!jacobians[b]) continue;
      const int n = inner_->parameter_block_sizes()[b];
      double* j = jacobians[b];
      for (int col = 0; col < n; ++col) {
        const double j0 = j[col], j1 = j[n + col];
        j[col] = k * (fi[0] * j0 + fi[1] * j1);
        j[n + col] = k * (fi[2] * j0 + fi[3] * j1);
      }
    }
    if (jacobians[n_inner]) {
      constexpr int n = kCameraParameterCount;
      double* j = jacobians[n_inner];
      j[0] = (fi[0] * unit[0] + fi[1] * unit[1]) * inv_sigma_;
      j[n] = (fi[2] * unit[0] + fi[3] * unit[1]) * inv_sigma_;
      j[1] = inv_sigma_;
      j[n + 1] = 0.0;
      j[2] = 0.0;
      j[n + 2] = -inv_sigma_;
      for (int col = 3; col < n; ++col) {
        const double g0 = jac[col], g1 = jac[n + col];
        j[col] = -(fi[0] * g0 + fi[1] * g1) * inv_sigma_;
        j[n + col] = -(fi[2] * g0 + fi[3] * g1) * inv_sigma_;
      }
    }
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  double u_px_, v_px_;  // raw pixel observation
  double inv_sigma_;    // 1 / sigma of the observation (1/px)
};

}  // namespace cib::adjust

#endif  // CIB_ADJUST_SELF_CALIBRATED_COST_H
