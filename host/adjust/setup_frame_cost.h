// An image observation of a circular block in a set-up other than the datum (docs/adjust.md
// "Set-ups"): any observation cost whose point block is given in the set-up's frame, wrapped so
// that it takes the point in the project frame and the set-up's pose as one more parameter block.
//   P_s = R(omega, phi, kappa) (P - X0)          (R of eq. 16; pose [omega, phi, kappa, X0, Y0, Z0])
//   de/dP = de/dP_s R,   de/dpose = de/dP_s dP_s/dpose
// The inner cost sees P_s in place of P; its Jacobian for P_s gives both by the chain rule, so every
// ray model (analytic, autodiff, self-calibrated, through a housing) works in a set-up unchanged.
// dP_s/dpose is the 3 x 6 Jacobian of that small transform (Ceres jets).
#ifndef CIB_ADJUST_SETUP_FRAME_COST_H
#define CIB_ADJUST_SETUP_FRAME_COST_H

#include <array>
#include <memory>
#include <stdexcept>

#include <ceres/ceres.h>
#include <ceres/jet.h>

#include "camera_model.h"

namespace cib::adjust {

constexpr int kSetupBlockSize = 6;  // omega, phi, kappa (rad), X0, Y0, Z0 (m)

// The set-up frame of a project point, and (optionally) its 3 x 9 Jacobian, row-major, columns
// (X, Y, Z, omega, phi, kappa, X0, Y0, Z0).
inline void PointInSetup(const double pose[kSetupBlockSize], const double point[3], double out[3], double* jac = nullptr) {
  using J = ceres::Jet<double, 9>;
  if (!jac) {
    const Mat3<double> r = RotationOpk(pose[0], pose[1], pose[2]);
    const double d[3] = {point[0] - pose[3], point[1] - pose[4], point[2] - pose[5]};
    for (int i = 0; i < 3; ++i) out[i] = r.m[i][0] * d[0] + r.m[i][1] * d[1] + r.m[i][2] * d[2];
    return;
  }
  J p[3], q[6];
  for (int k = 0; k < 3; ++k) p[k] = J(point[k], k);
  for (int k = 0; k < 6; ++k) q[k] = J(pose[k], 3 + k);
  const Mat3<J> r = RotationOpk(q[0], q[1], q[2]);
  const J d[3] = {p[0] - q[3], p[1] - q[4], p[2] - q[5]};
  for (int i = 0; i < 3; ++i) {
    const J v = r.m[i][0] * d[0] + r.m[i][1] * d[1] + r.m[i][2] * d[2];
    out[i] = v.a;
    for (int k = 0; k < 9; ++k) jac[9 * i + k] = v.v[k];
  }
}

// An image pose given in a set-up's frame, in the project frame: cam_from_project = cam_from_setup R,
// centre X0 + R^T C.
inline Pose<double> PoseInProject(const Pose<double>& in_setup, const double pose[kSetupBlockSize]) {
  const Mat3<double> r = RotationOpk(pose[0], pose[1], pose[2]);
  Pose<double> out;
  out.cam_from_object = Multiply(in_setup.cam_from_object, r);
  for (int k = 0; k < 3; ++k)
    out.center[k] = pose[3 + k] + r.m[0][k] * in_setup.center[0] + r.m[1][k] * in_setup.center[1] + r.m[2][k] * in_setup.center[2];
  return out;
}

class SetupFrameCost : public ceres::CostFunction {
 public:
  // inner: the observation cost in the set-up frame (owned); point_block: the index of its point
  // block. Parameter blocks: inner's, then the set-up pose.
  SetupFrameCost(ceres::CostFunction* inner, int point_block) : inner_(inner), point_block_(point_block) {
    set_num_residuals(inner_->num_residuals());
    *mutable_parameter_block_sizes() = inner_->parameter_block_sizes();
    mutable_parameter_block_sizes()->push_back(kSetupBlockSize);
    if (inner_->parameter_block_sizes().size() > kMaxInnerBlocks || inner_->num_residuals() > kMaxRows)
      throw std::logic_error("SetupFrameCost: inner cost too large");
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int n_inner = static_cast<int>(inner_->parameter_block_sizes().size());
    const double* pose = parameters[n_inner];
    const bool need_point = jacobians && (jacobians[point_block_] || jacobians[n_inner]);
    double ps[3], dps[27];
    PointInSetup(pose, parameters[point_block_], ps, need_point ? dps : nullptr);
    std::array<const double*, kMaxInnerBlocks> params;
    std::array<double*, kMaxInnerBlocks> inner_jac{};
    for (int b = 0; b < n_inner; ++b) {
      params[b] = b == point_block_ ? ps : parameters[b];
      if (jacobians) inner_jac[b] = jacobians[b];
    }
    const int rows = num_residuals();
    std::array<double, 3 * kMaxRows> jp;
    if (jacobians) inner_jac[point_block_] = need_point ? jp.data() : nullptr;
    if (!inner_->Evaluate(params.data(), residuals, jacobians ? inner_jac.data() : nullptr)) return false;
    if (!need_point) return true;
    for (int r = 0; r < rows; ++r) {
      for (int k = 0; k < 9; ++k) {
        const double v = jp[3 * r] * dps[k] + jp[3 * r + 1] * dps[9 + k] + jp[3 * r + 2] * dps[18 + k];
        if (k < 3 && jacobians[point_block_]) jacobians[point_block_][3 * r + k] = v;
        if (k >= 3 && jacobians[n_inner]) jacobians[n_inner][kSetupBlockSize * r + (k - 3)] = v;
      }
    }
    return true;
  }

 private:
  static constexpr size_t kMaxInnerBlocks = 12;
  static constexpr int kMaxRows = 3;
  std::unique_ptr<ceres::CostFunction> inner_;
  int point_block_;
};

}  // namespace cib::adjust

#endif  // CIB_ADJUST_SETUP_FRAME_COST_H
