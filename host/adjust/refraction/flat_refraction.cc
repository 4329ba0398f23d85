// Flat-surface forward model: safeguarded Newton on eq. (*) of flat_refraction.h and its IFT Jacobian.
#include "flat_refraction.h"

#include <cmath>

namespace cib::adjust::refraction {

RefractionStatus RefractFlat(const Eigen::Vector3d& C, const Eigen::Vector3d& P, const PlaneSurface& plane,
                             FlatRefraction* out, bool with_derivatives) {
  const Eigen::Vector3d& N = plane.normal;
  const double n = plane.n;
  const double hC = N.dot(C) - plane.offset_m;  // height of the camera above the surface (m)
  const double dP = plane.offset_m - N.dot(P);  // depth of the point below the surface (m)
  if (!(hC > 0.0)) return RefractionStatus::kCameraNotInAir;
  if (!(dP > 0.0)) return RefractionStatus::kPointNotInWater;
  const Eigen::Vector3d PC = P - C;
  const Eigen::Vector3d D = PC - N * N.dot(PC);  // P0 - C0: the horizontal run of the ray (m)
  const double d2 = D.squaredNorm();

  // Safeguarded Newton on g(t) = 0 inside the bracket [lo, hi] (g is increasing).
  double t = n * hC / (dP + n * hC);
  double lo = 0.0, hi = 1.0;
  int it = 0;
  bool converged = false;
  for (; it < 60; ++it) {
    const double A2 = t * t * d2 + hC * hC, B2 = (1.0 - t) * (1.0 - t) * d2 + dP * dP;
    const double A = std::sqrt(A2), B = std::sqrt(B2);
    const double g = t / A - n * (1.0 - t) / B;
    const double gt = hC * hC / (A2 * A) + n * dP * dP / (B2 * B);
    const double step = g / gt;
    // t is in [0, 1]. Newton converges quadratically, so a step of 1e-12 leaves an error near 1e-24:
    // the t we keep is at double resolution. (Tested before the bracket: a rounding-size step may
    // point just outside it.)
    if (std::abs(step) <= 1e-12) {
      t -= step;
      converged = true;
      ++it;
      break;
    }
    if (g > 0.0) hi = t; else lo = t;
    double t_next = t - step;
    if (!(t_next > lo && t_next < hi)) t_next = 0.5 * (lo + hi);  // Newton left the bracket: bisect
    t = t_next;
    if (hi - lo <= 1e-15) {  // a run of bisections has closed the bracket
      converged = true;
      ++it;
      break;
    }
  }
  if (!converged) return RefractionStatus::kNoConvergence;

  const Eigen::Vector3d C0 = C - hC * N;
  out->point = C0 + t * D;
  out->t = t;
  out->iterations = it;
  if (!with_derivatives) return RefractionStatus::kOk;

  // Implicit function theorem on g(t; d^2, hC, dP, n) = 0 at the root.
  const double A2 = t * t * d2 + hC * hC, B2 = (1.0 - t) * (1.0 - t) * d2 + dP * dP;
  const double A3 = A2 * std::sqrt(A2), B3 = B2 * std::sqrt(B2);
  const double u = 1.0 - t;
  const double g_t = hC * hC / A3 + n * dP * dP / B3;
  const double g_d2 = -t * t * t / (2.0 * A3) + n * u * u * u / (2.0 * B3);
  const double g_hC = -t * hC / A3;
  const double g_dP = n * u * dP / B3;
  const double g_n = -u / std::sqrt(B2);
  // d(d^2)/dC = -2 D^T, dhC/dC = N^T; d(d^2)/dP = 2 D^T, ddP/dP = -N^T; dhC/dH = -1, ddP/dH = +1.
  const Eigen::RowVector3d dt_dC = -(g_d2 * (-2.0) * D.transpose() + g_hC * N.transpose()) / g_t;
  const Eigen::RowVector3d dt_dP = -(g_d2 * 2.0 * D.transpose() - g_dP * N.transpose()) / g_t;
  const double dt_dH = -(-g_hC + g_dP) / g_t;
  const double dt_dn = -g_n / g_t;
  // S = C0 + t D with C0 = (I - N N^T) C + H N and D = (I - N N^T)(P - C).
  const Eigen::Matrix3d Pi = Eigen::Matrix3d::Identity() - N * N.transpose();
  out->d_center = (1.0 - t) * Pi + D * dt_dC;
  out->d_point = t * Pi + D * dt_dP;
  out->d_offset = N + D * dt_dH;
  out->d_index = D * dt_dn;
  // Normal: with Delta = P - C and w = N.Delta, d^2 = |Delta|^2 - w^2, hC = N.C - H, dP = H - N.P,
  // S = C - hC N + t (Delta - w N). Then project onto the tangent plane: S depends on N / |N|.
  const double w = N.dot(PC);
  const Eigen::RowVector3d dt_dN = -(g_d2 * (-2.0 * w) * PC.transpose() + g_hC * C.transpose() - g_dP * P.transpose()) / g_t;
  const Eigen::Matrix3d dS_dN = -N * C.transpose() - hC * Eigen::Matrix3d::Identity() + D * dt_dN -
                                t * (N * PC.transpose() + w * Eigen::Matrix3d::Identity());
  out->d_normal = dS_dN * Pi;
  return RefractionStatus::kOk;
}

Eigen::Vector3d ShmutterBonfiglioliDisplacement(const Eigen::Vector3d& q, const Eigen::Vector3d& normal, double n,
                                                double depth_m) {
  const double w = q.dot(normal);
  const Eigen::Vector3d q_tangential = q - w * normal;  // (u, v) of the seed, on the surface
  const double F = std::sqrt(q.squaredNorm() * (n * n - 1.0) + w * w);  // F(w) of eq. (1.7)
  return q_tangential * (depth_m / F);
}

}  // namespace cib::adjust::refraction
