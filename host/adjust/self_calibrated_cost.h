// Self-calibration residual with an analytic Jacobian, for straight rays: the whole camera model of
// the spec (c, cx, cy, a, b, k1, k2, k3, p1, p2; camera_model.h) as one extra parameter block.
//
// The collinearity projection is linear in c: x = c * x1 with x1 = -p0 / p2 the projection of a
// camera with c = 1 (eq. 15). So the residual of an observation with raw pixel (u, v) is
//   e = (c * x1(pose, point) - x_corr(u, v; intr)) / sigma,
// and this cost evaluates a unit-camera projection cost ("inner": any cost function whose residual is
// x1, y1, e.g. CircularObservationAnalyticCost with c = 1, sigma = 1 and a zero observation) once,
// scales its Jacobians by c / sigma, and appends the 2 x 10 camera Jacobian: column c is x1 / sigma, the
// others -d(x_corr, y_corr)/d(intr) / sigma (CorrectPixelWithJacobian). No automatic
// differentiation: the camera adds a few dozen flops to the fixed-camera cost.
#ifndef CIB_ADJUST_SELF_CALIBRATED_COST_H
#define CIB_ADJUST_SELF_CALIBRATED_COST_H

#include <memory>

#include <ceres/ceres.h>

#include "camera_model.h"

namespace cib::adjust {

class SelfCalibratedObservationCost : public ceres::CostFunction {
 public:
  // inner: unit-camera projection (2 residuals: x1, y1), owned. Parameter blocks: inner's, then the
  // camera block intr[10].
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
    double xc, yc, jcorr[2 * kCameraParameterCount];
    const bool want_camera = jacobians && jacobians[n_inner];
    CorrectPixelWithJacobian(intr, u_px_, v_px_, &xc, &yc, want_camera ? jcorr : nullptr);
    const double c = intr[0];
    residuals[0] = (c * unit[0] - xc) * inv_sigma_;
    residuals[1] = (c * unit[1] - yc) * inv_sigma_;
    if (!jacobians) return true;
    const double scale = c * inv_sigma_;
    for (int b = 0; b < n_inner; ++b) {
      if (!jacobians[b]) continue;
      const int n = 2 * inner_->parameter_block_sizes()[b];
      for (int k = 0; k < n; ++k) jacobians[b][k] *= scale;
    }
    if (want_camera) {
      double* j = jacobians[n_inner];
      for (int k = 0; k < 2 * kCameraParameterCount; ++k) j[k] = -jcorr[k] * inv_sigma_;
      j[0] = unit[0] * inv_sigma_;
      j[kCameraParameterCount] = unit[1] * inv_sigma_;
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
