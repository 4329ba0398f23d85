// The line condition of thesis eq. (42) as a Ceres residual.
//
//   F = x_i cos(alpha_l) + y_i sin(alpha_l) - d_l = 0,
//
// where (x_i, y_i) is the observed centroid corrected with the camera model (eq. 17 and 20, i.e.
// adjust::CorrectObservation, the same code the adjustment and the renderer use). The condition is
// implicit in the observations, so the thesis adjusts it in the general (Gauss-Helmert) model of
// eq. (44), B (l + v) + A dx = f. With one condition per observed point and independent points,
// minimising v^T P v under the condition is, to first order, minimising sum F^2 / (B Q_ll B^T):
// each condition weighted by the variance that the observation's sigma propagates into it. That is
// the residual here: F / sigma_F with sigma_F^2 = (dF/du)^2 sigma_u^2 + (dF/dv)^2 sigma_v^2, B
// evaluated at the current parameters (central differences of 0.5 px: F is a low-order polynomial).
//
// The distortion parameters are scaled to the half-diagonal r0 of the frame for conditioning:
// k1 r0^2, k2 r0^4, k3 r0^6, p1 r0, p2 r0 (each the distortion in px per px of radius at r0).
#ifndef CIB_CALIBRATE_PLUMB_PLUMB_LINE_CONDITION_H
#define CIB_CALIBRATE_PLUMB_PLUMB_LINE_CONDITION_H

#include <ceres/ceres.h>

#include <cmath>

#include "adjust/camera_model.h"

namespace cib::calibrate::plumb {

struct PlumbLineCondition {
  double x_px, y_px;          // observed image coordinates (x = u - cx, y = cy - v)
  double sigma_u, sigma_v;    // a-priori sigma of the observed u and v (px; 0: exact)
  double a, b;                // affinity and skew (held fixed)
  double r0;                  // scale radius (px)

  // F of eq. (42) at the observation shifted by (dx, dy) px, with the scaled distortion.
  template <typename T>
  T Condition(const T* k1, const T* k2, const T* k3, const T* p1, const T* p2, const T* line, double dx,
              double dy) const {
    using std::cos;
    using std::sin;
    const double r2 = r0 * r0;
    const T dist[7] = {T(a), T(b), k1[0] / r2, k2[0] / (r2 * r2), k3[0] / (r2 * r2 * r2), p1[0] / r0, p2[0] / r0};
    T xc, yc;
    adjust::CorrectObservation(dist, T(x_px + dx), T(y_px + dy), &xc, &yc);
    return xc * cos(line[0]) + yc * sin(line[0]) - line[1];
  }

  template <typename T>
  bool operator()(const T* k1, const T* k2, const T* k3, const T* p1, const T* p2, const T* line, T* residual) const {
    using std::sqrt;
    const double h = 0.5;
    const T f = Condition(k1, k2, k3, p1, p2, line, 0.0, 0.0);
    // x = u - cx, y = cy - v: dF/du = dF/dx, dF/dv = -dF/dy (the sign does not matter when squared).
    const T fx = (Condition(k1, k2, k3, p1, p2, line, h, 0.0) - Condition(k1, k2, k3, p1, p2, line, -h, 0.0)) / (2 * h);
    const T fy = (Condition(k1, k2, k3, p1, p2, line, 0.0, h) - Condition(k1, k2, k3, p1, p2, line, 0.0, -h)) / (2 * h);
    const T var = fx * fx * (sigma_u * sigma_u) + fy * fy * (sigma_v * sigma_v);
    residual[0] = f / sqrt(var);
    return true;
  }

  static ceres::CostFunction* Create(const PlumbLineCondition& c) {
    return new ceres::AutoDiffCostFunction<PlumbLineCondition, 1, 1, 1, 1, 1, 1, 2>(new PlumbLineCondition(c));
  }
};

}  // namespace cib::calibrate::plumb

#endif
