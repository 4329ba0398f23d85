// Analytic Jacobian of the free-block observation with straight rays and a fixed camera (the free
// counterpart of circular_analytic_cost.h). Parameter blocks as FreeObservationCost (residuals.h):
// pose6 = (omega, phi, kappa, X0, Y0, Z0), point (X, Y, Z). The columns of omega, phi, kappa are
// derivatives with respect to the local rotation increment delta about the camera axes
// (free_image_rotation.h): with p = R (P - C), dp/d delta = -[p]x, dp/dC = -R, dp/dP = R.
#ifndef CIB_ADJUST_FREE_ANALYTIC_COST_H
#define CIB_ADJUST_FREE_ANALYTIC_COST_H

#include <Eigen/Core>
#include <ceres/ceres.h>

#include "camera_model.h"

namespace cib::adjust {

class FreeObservationAnalyticCost : public ceres::SizedCostFunction<2, 6, 3> {
 public:
  FreeObservationAnalyticCost(double x_corr, double y_corr, double c_px, double sigma_px)
      : x_corr_(x_corr), y_corr_(y_corr), c_px_(c_px), inv_sigma_(1.0 / sigma_px) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* pose6 = parameters[0];
    const double* point = parameters[1];
    const Mat3<double> rm = RotationOpk(pose6[0], pose6[1], pose6[2]);
    Eigen::Matrix3d rot;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) rot(i, j) = rm.m[i][j];
    const Eigen::Vector3d d(point[0] - pose6[3], point[1] - pose6[4], point[2] - pose6[5]);
    const Eigen::Vector3d p = rot * d;
    if (!(p(2) < 0.0)) return false;
    const double iz = 1.0 / p(2);
    residuals[0] = (-c_px_ * p(0) * iz - x_corr_) * inv_sigma_;
    residuals[1] = (-c_px_ * p(1) * iz - y_corr_) * inv_sigma_;
    if (!jacobians) return true;
    // d(residual)/dp (2 x 3), divided by sigma.
    const double s = -c_px_ * iz * inv_sigma_;
    Eigen::Matrix<double, 2, 3> dres;
    dres << s, 0, -s * p(0) * iz, 0, s, -s * p(1) * iz;
    const Eigen::Matrix<double, 2, 3> dres_rot = dres * rot;
    if (jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 2, 6, Eigen::RowMajor>> j(jacobians[0]);
      Eigen::Matrix3d minus_px;  // -[p]x
      minus_px << 0, p(2), -p(1), -p(2), 0, p(0), p(1), -p(0), 0;
      j.leftCols<3>() = dres * minus_px;
      j.rightCols<3>() = -dres_rot;
    }
    if (jacobians[1]) {
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j(jacobians[1]);
      j = dres_rot;
    }
    return true;
  }

 private:
  double x_corr_, y_corr_, c_px_, inv_sigma_;
};

}  // namespace cib::adjust

#endif  // CIB_ADJUST_FREE_ANALYTIC_COST_H
