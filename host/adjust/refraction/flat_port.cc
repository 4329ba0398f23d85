// Flat-port housing: Newton on F(tau) of flat_port.h and its IFT Jacobian.
#include "flat_port.h"

#include <algorithm>
#include <cmath>

namespace cib::adjust::refraction {
namespace {

// One medium's term c tau / sqrt(n^2 - q) and its partial derivatives.
struct Term {
  double value, d_tau, d_rho2, d_c, d_n;
};

Term TermAt(double c, double n, double tau, double rho2) {
  const double r2 = n * n - tau * tau * rho2;
  const double r = std::sqrt(r2), r3 = r2 * r;
  return Term{c * tau / r, c * n * n / r3, c * tau * tau * tau / (2.0 * r3), tau / r, -c * tau * n / r3};
}

}  // namespace

RefractionStatus RefractFlatPort(const Eigen::Vector3d& X, const FlatPort& port, FlatPortRefraction* out,
                                 bool with_derivatives) {
  const Eigen::Vector3d& m = port.normal_cam;
  const double d0 = port.distance_m, tg = port.glass_thickness_m, ng = port.n_glass, nw = port.n_water;
  const double z = m.dot(X);
  const double dw = z - d0 - tg;  // axial water path (m)
  if (!(dw > 0.0)) return RefractionStatus::kPointBehindPort;
  const Eigen::Vector3d R = X - z * m;  // radial vector from the axis
  const double rho2 = R.squaredNorm();

  // Domain: q = tau^2 rho^2 < 1 (the air term; 1 <= ng, nw). Newton from the paraxial root, which
  // lies right of the root; a step that leaves the domain is replaced by bisection towards the last
  // point known to be left of the root.
  const double tau_max = rho2 > 0.0 ? 1.0 / std::sqrt(rho2) : HUGE_VAL;
  double tau = std::min(1.0 / (d0 + tg / ng + dw / nw), 0.5 * tau_max);
  double lo = 0.0, hi = tau_max;
  bool converged = false;
  int it = 0;
  for (; it < 60; ++it) {
    const Term a = TermAt(d0, 1.0, tau, rho2), g = TermAt(tg, ng, tau, rho2), w = TermAt(dw, nw, tau, rho2);
    const double F = a.value + g.value + w.value - 1.0;
    const double Ft = a.d_tau + g.d_tau + w.d_tau;
    const double step = F / Ft;
    if (std::abs(step) <= 1e-13 * tau) {
      tau -= step;
      converged = true;
      ++it;
      break;
    }
    if (F > 0.0) hi = tau; else lo = tau;
    double next = tau - step;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + (std::isfinite(hi) ? hi : 2.0 * tau + 1.0));
    tau = next;
  }
  if (!converged) return RefractionStatus::kNoConvergence;

  const Term a = TermAt(d0, 1.0, tau, rho2);
  const double gamma = a.value;  // S1 = d0 m + gamma R  (gamma = d0 tan(theta_a) / rho)
  out->inner_point = d0 * m + gamma * R;
  out->iterations = it;
  if (!with_derivatives) return RefractionStatus::kOk;

  const Term g = TermAt(tg, ng, tau, rho2), w = TermAt(dw, nw, tau, rho2);
  const double F_tau = a.d_tau + g.d_tau + w.d_tau;
  const double F_rho2 = a.d_rho2 + g.d_rho2 + w.d_rho2;
  // dw = z - d0 - tg: F_z = w.d_c, F_d0 = a.d_c - w.d_c, F_tg = g.d_c - w.d_c.
  const Eigen::RowVector3d dtau_dX = -(F_rho2 * 2.0 * R.transpose() + w.d_c * m.transpose()) / F_tau;
  const double dtau_dd0 = -(a.d_c - w.d_c) / F_tau;
  const double dtau_dtg = -(g.d_c - w.d_c) / F_tau;
  const double dtau_dng = -g.d_n / F_tau;
  const double dtau_dnw = -w.d_n / F_tau;
  // gamma = d0 T(tau, rho2): dgamma = a.d_tau dtau + a.d_rho2 drho2 (+ a.d_c dd0).
  const Eigen::RowVector3d dgamma_dX = a.d_tau * dtau_dX + a.d_rho2 * 2.0 * R.transpose();
  const Eigen::Matrix3d Pi = Eigen::Matrix3d::Identity() - m * m.transpose();
  out->d_point = gamma * Pi + R * dgamma_dX;
  out->d_distance = m + R * (a.d_c + a.d_tau * dtau_dd0);
  out->d_thickness = R * (a.d_tau * dtau_dtg);
  out->d_n_glass = R * (a.d_tau * dtau_dng);
  out->d_n_water = R * (a.d_tau * dtau_dnw);
  return RefractionStatus::kOk;
}

}  // namespace cib::adjust::refraction
