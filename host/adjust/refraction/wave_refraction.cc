// Wave-surface forward model: Newton on grad L = 0, the scan for further roots, validity checks and
// the IFT Jacobian. See wave_refraction.h for the formulation.
#include "wave_refraction.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "flat_refraction.h"

namespace cib::adjust::refraction {
namespace {

// The problem of one observation: fixed frame and end points.
struct Problem {
  const WaveSurface& wave;
  Eigen::Vector3d C, P;
  Eigen::Vector3d N, D, E;  // normal, direction, E = N x D (orthonormal)
  double n;
};

// Surface height and its first two derivatives at u (m, 1, 1/m).
struct Height {
  double h = 0.0, h1 = 0.0, h2 = 0.0;
};

Height HeightAt(const WaveSurface& w, double u) {
  Height r;
  for (int j = 0; j < w.count; ++j) {
    const double k = w.waves[j].k_rad_per_m, s = std::sin(k * u), c = std::cos(k * u);
    const double a = w.waves[j].a_m, b = w.waves[j].b_m;
    r.h += a * s + b * c;
    r.h1 += k * (a * c - b * s);
    r.h2 -= k * k * (a * s + b * c);
  }
  return r;
}

// Everything Newton and the IFT need at (u, v).
struct Eval {
  Height ht;
  Eigen::Vector3d S, Su, e1, e2, a;
  double la = 0.0, lw = 0.0, L = 0.0;
  Eigen::Matrix3d Ma, Mw;  // (I - e1 e1^T)/la and (I - e2 e2^T)/lw
  Eigen::Vector2d G;       // grad L
  Eigen::Matrix2d H;       // Hessian of L
  Eigen::Matrix2d Hpath;   // its positive semidefinite "path" part
};

Eval Evaluate(const Problem& p, double u, double v) {
  Eval e;
  e.ht = HeightAt(p.wave, u);
  e.S = u * p.D + v * p.E + (p.wave.offset_m + e.ht.h) * p.N;
  const Eigen::Vector3d ra = e.S - p.C, rw = p.P - e.S;
  e.la = ra.norm();
  e.lw = rw.norm();
  e.e1 = ra / e.la;
  e.e2 = rw / e.lw;
  e.a = e.e1 - p.n * e.e2;
  e.L = e.la + p.n * e.lw;
  e.Su = p.D + e.ht.h1 * p.N;
  const Eigen::Vector3d& Sv = p.E;
  e.G << e.a.dot(e.Su), e.a.dot(Sv);
  e.Ma = (Eigen::Matrix3d::Identity() - e.e1 * e.e1.transpose()) / e.la;
  e.Mw = (Eigen::Matrix3d::Identity() - e.e2 * e.e2.transpose()) / e.lw;
  const Eigen::Matrix3d M = e.Ma + p.n * e.Mw;
  const Eigen::Vector3d MSu = M * e.Su, MSv = M * Sv;
  e.Hpath << e.Su.dot(MSu), e.Su.dot(MSv), e.Su.dot(MSv), Sv.dot(MSv);
  e.H = e.Hpath;
  e.H(0, 0) += e.a.dot(p.N) * e.ht.h2;
  return e;
}

double PathLength(const Problem& p, double u, double v) {
  const Height ht = HeightAt(p.wave, u);
  const Eigen::Vector3d S = u * p.D + v * p.E + (p.wave.offset_m + ht.h) * p.N;
  return (S - p.C).norm() + p.n * (p.P - S).norm();
}

double ShortestWavelength(const WaveSurface& w) {
  double k_max = 0.0;
  for (int j = 0; j < w.count; ++j) k_max = std::max(k_max, w.waves[j].k_rad_per_m);
  return k_max > 0.0 ? 2.0 * M_PI / k_max : HUGE_VAL;
}

// Height of X above the actual surface (m, > 0 in the air).
double AboveSurface(const WaveSurface& w, const Eigen::Vector3d& X) {
  return w.normal.dot(X) - w.offset_m - HeightAt(w, w.direction.dot(X)).h;
}

// Damped Newton on grad L = 0 from (u, v). Returns true on convergence; *x receives the root.
bool Newton(const Problem& p, Eigen::Vector2d* x, int* iterations) {
  const double max_step = ShortestWavelength(p.wave) / 8.0;
  for (int it = 0; it < 60; ++it) {
    const Eval e = Evaluate(p, (*x)[0], (*x)[1]);
    const double scale = e.la + e.lw;
    Eigen::Vector2d step;
    const bool convex = e.H(0, 0) > 0.0 && e.H.determinant() > 0.0;
    if (convex) {
      step = -e.H.inverse() * e.G;
    } else {
      // Not a descent direction for L here: a gradient step scaled by the path part instead.
      step = Eigen::Vector2d(-e.G[0] / e.Hpath(0, 0), -e.G[1] / e.Hpath(1, 1));
    }
    const double len = step.norm();
    if (!std::isfinite(len)) return false;
    if (len > max_step) step *= max_step / len;
    // Quadratic convergence: a step of 1e-10 of the ray length leaves an error near 1e-20 of it.
    if (len <= 1e-10 * scale) {
      *x += step;
      *iterations = it + 1;
      return true;
    }
    // Line search in the large-step phase only (near the root L differs by rounding).
    double alpha = 1.0;
    if (len > 1e-6 * scale) {
      const double slope = e.G.dot(step);
      if (convex && slope < 0.0) {
        for (int k = 0; k < 30; ++k, alpha *= 0.5) {
          const Eigen::Vector2d trial = *x + alpha * step;
          if (PathLength(p, trial[0], trial[1]) <= e.L + 1e-4 * alpha * slope) break;
        }
      } else {
        const double g2 = e.G.squaredNorm();
        for (int k = 0; k < 30; ++k, alpha *= 0.5) {
          const Eigen::Vector2d trial = *x + alpha * step;
          if (Evaluate(p, trial[0], trial[1]).G.squaredNorm() < g2) break;
        }
      }
    }
    *x += alpha * step;
  }
  return false;
}

// phi(u) = min_v L(u, v) sampled at u: the minimising v, phi'(u) = dL/du there (envelope theorem)
// and phi''(u) = H_uu - H_uv^2 / H_vv (the Schur complement: d/du of dL/du along v*(u)).
struct Sample {
  double u = 0.0, v = 0.0, g = 0.0, s = 0.0;
};

// Minimises L over v at fixed u (convex: L_vv > 0) by Newton from v.
Sample SampleAt(const Problem& p, double u, double v) {
  Eval e = Evaluate(p, u, v);
  for (int it = 0; it < 40; ++it) {
    const double step = -e.G[1] / e.Hpath(1, 1);  // H_vv equals the path part: S_vv = 0
    v += step;
    e = Evaluate(p, u, v);
    if (std::abs(step) <= 1e-10 * (e.la + e.lw)) break;
  }
  return Sample{u, v, e.G[0], e.H(0, 0) - e.H(0, 1) * e.H(0, 1) / e.H(1, 1)};
}

// Validity of a root (see header): arrival from the air side, departure into the water side, no
// second crossing of the surface by either segment.
RefractionStatus CheckRoot(const Problem& p, const Eval& e) {
  const Eigen::Vector3d m = -(p.N - e.ht.h1 * p.D).normalized();  // local normal along the travel
  if (!(e.e1.dot(m) > 0.0) || !(e.e2.dot(m) > 0.0)) return RefractionStatus::kRayOccluded;
  const double slope = WaveMaxSlope(p.wave);
  const double spacing = ShortestWavelength(p.wave) / 16.0;
  // Segment S -> end: its height changes at rate rise per unit run along D; the surface at most at
  // `slope`. Steeper than every wave flank: cannot cross again. Otherwise sample.
  auto crosses = [&](const Eigen::Vector3d& end, double side) {
    const Eigen::Vector3d d = end - e.S;
    const double rise = side * p.N.dot(d), run = std::abs(p.D.dot(d));
    if (rise > slope * run) return false;
    const int samples = std::min(100000, static_cast<int>(std::ceil(run / spacing)) + 2);
    for (int k = 1; k < samples; ++k) {
      if (!(side * AboveSurface(p.wave, e.S + d * (static_cast<double>(k) / samples)) > 0.0)) return true;
    }
    return false;
  };
  if (crosses(p.C, 1.0) || crosses(p.P, -1.0)) return RefractionStatus::kRayOccluded;
  return RefractionStatus::kOk;
}

// Scans phi'(u) over the range where refraction points can lie; returns the number of valid roots
// and the chosen one in *best (least optical path), or a status.
//
// The grid (1/16 of the shortest wavelength) is split further where phi'' changes sign, at the
// extremum of phi', so that phi' is monotone on every piece: two roots closer than the grid spacing
// (a pair about to merge at a caustic) are still both bracketed. Each bracket is solved by the
// Illinois variant of regula falsi on phi' and polished by the 2-D Newton iteration.
RefractionStatus Scan(const Problem& p, double v_guess, const WaveSolveOptions& options, Eigen::Vector2d* best,
                      int* valid_roots) {
  const double uC = p.D.dot(p.C), uP = p.D.dot(p.P);
  const double height = p.N.dot(p.C - p.P);
  double amp = 0.0;
  for (int j = 0; j < p.wave.count; ++j) amp += std::hypot(p.wave.waves[j].a_m, p.wave.waves[j].b_m);
  const double tilt = std::atan(WaveMaxSlope(p.wave));
  const double lambda = ShortestWavelength(p.wave);
  // A local normal tilted by at most `tilt` moves the refraction point off [uC, uP] by less than the
  // height difference times tan(2 tilt); one wavelength more for safety.
  const double margin = (height + 2.0 * amp) * std::tan(std::min(2.0 * tilt, 1.4)) + std::min(lambda, height);
  const double u_lo = std::min(uC, uP) - margin, u_hi = std::max(uC, uP) + margin;
  const double spacing = std::min(lambda / 16.0, (u_hi - u_lo) / 8.0);
  const int steps = std::min(200000, static_cast<int>(std::ceil((u_hi - u_lo) / spacing)));
  const double tol_u = 1e-12 * (1.0 + height + (u_hi - u_lo));

  *valid_roots = 0;
  double best_L = HUGE_VAL;
  bool any_invalid = false;
  Eigen::Vector2d roots[64];
  int n_roots = 0;

  // Root of phi' in [a, b] (signs differ, phi' monotone there), then polish and record it.
  auto solve_bracket = [&](Sample a, Sample b) {
    int side = 0;
    Sample m = a;
    for (int it = 0; it < 100 && std::abs(b.u - a.u) > tol_u; ++it) {
      const double u = (a.u * b.g - b.u * a.g) / (b.g - a.g);
      m = SampleAt(p, std::clamp(u, std::min(a.u, b.u), std::max(a.u, b.u)), 0.5 * (a.v + b.v));
      if ((m.g <= 0.0) == (a.g <= 0.0)) {
        a = m;
        if (side == -1) b.g *= 0.5;  // Illinois: halve the stale end's value
        side = -1;
      } else {
        b = m;
        if (side == 1) a.g *= 0.5;
        side = 1;
      }
      if (m.g == 0.0) break;
    }
    Eigen::Vector2d x(m.u, m.v);
    int its = 0;
    if (!Newton(p, &x, &its)) return;
    for (int r = 0; r < n_roots; ++r)
      if ((roots[r] - x).norm() < 1e-7 * (1.0 + height)) return;  // found before
    if (n_roots == 64) return;
    roots[n_roots++] = x;
    const Eval e = Evaluate(p, x[0], x[1]);
    if (CheckRoot(p, e) == RefractionStatus::kOk) {
      ++*valid_roots;
      if (e.L < best_L) best_L = e.L, *best = x;
    } else {
      any_invalid = true;
    }
  };
  auto piece = [&](const Sample& a, const Sample& b) {
    if ((a.g <= 0.0) != (b.g <= 0.0)) solve_bracket(a, b);
  };

  Sample prev = SampleAt(p, u_lo, v_guess);
  for (int k = 1; k <= steps; ++k) {
    const Sample cur = SampleAt(p, u_lo + (u_hi - u_lo) * k / steps, prev.v);
    if ((prev.s <= 0.0) != (cur.s <= 0.0)) {
      // phi' has an extremum inside: find it by bisection on phi'' and split there.
      Sample a = prev, b = cur, mid = prev;
      for (int it = 0; it < 60 && std::abs(b.u - a.u) > tol_u; ++it) {
        mid = SampleAt(p, 0.5 * (a.u + b.u), 0.5 * (a.v + b.v));
        ((mid.s <= 0.0) == (a.s <= 0.0) ? a : b) = mid;
      }
      piece(prev, mid);
      piece(mid, cur);
    } else {
      piece(prev, cur);
    }
    prev = cur;
  }
  if (*valid_roots == 0) return any_invalid ? RefractionStatus::kRayOccluded : RefractionStatus::kNoConvergence;
  if (*valid_roots > 1 && options.policy == MultipleRootPolicy::kReject)
    return RefractionStatus::kMultipleRefractionPoints;
  return RefractionStatus::kOk;
}

// Fills the IFT derivatives at the root evaluation e.
void Derivatives(const Problem& p, const Eval& e, double u, WaveRefraction* out) {
  const Eigen::Vector3d& Sv = p.E;
  Eigen::Matrix<double, 3, 2> J;  // dS/d(u, v)
  J.col(0) = e.Su;
  J.col(1) = Sv;
  const Eigen::Matrix2d Hinv = e.H.inverse();
  const Eigen::Matrix3d M = e.Ma + p.n * e.Mw;
  // d(grad L)/dC and /dP: rows -S_i^T Ma and -n S_i^T Mw.
  Eigen::Matrix<double, 2, 3> G_C, G_P;
  G_C.row(0) = -(e.Ma * e.Su).transpose();
  G_C.row(1) = -(e.Ma * Sv).transpose();
  G_P.row(0) = -p.n * (e.Mw * e.Su).transpose();
  G_P.row(1) = -p.n * (e.Mw * Sv).transpose();
  out->d_center = J * (-Hinv * G_C);
  out->d_point = J * (-Hinv * G_P);
  const Eigen::Vector3d MN = M * p.N;
  const Eigen::Vector2d G_H(e.Su.dot(MN), Sv.dot(MN));
  out->d_offset = p.N + J * (-Hinv * G_H);
  const Eigen::Vector2d G_n(-e.e2.dot(e.Su), -e.e2.dot(Sv));
  out->d_index = J * (-Hinv * G_n);
  const double aN = e.a.dot(p.N);
  out->d_a.setZero();
  out->d_b.setZero();
  for (int j = 0; j < p.wave.count; ++j) {
    const double k = p.wave.waves[j].k_rad_per_m, s = std::sin(k * u), c = std::cos(k * u);
    // S moves along N by sin/cos(k u); S_u along N by k cos / -k sin (the u-row's a.dS_u term).
    const Eigen::Vector2d G_a(e.Su.dot(MN) * s + aN * k * c, Sv.dot(MN) * s);
    const Eigen::Vector2d G_b(e.Su.dot(MN) * c - aN * k * s, Sv.dot(MN) * c);
    out->d_a.col(j) = s * p.N + J * (-Hinv * G_a);
    out->d_b.col(j) = c * p.N + J * (-Hinv * G_b);
  }
}

}  // namespace

RefractionStatus RefractWave(const Eigen::Vector3d& C, const Eigen::Vector3d& P, const WaveSurface& wave,
                             WaveRefraction* out, const WaveSolveOptions& options) {
  const Problem p{wave, C, P, wave.normal, wave.direction, wave.normal.cross(wave.direction), wave.n};
  const double hC = AboveSurface(wave, C), dP = -AboveSurface(wave, P);
  if (!(hC > 0.0)) return RefractionStatus::kCameraNotInAir;
  if (!(dP > 0.0)) return RefractionStatus::kPointNotInWater;

  // Start: the flat solution at the reference plane, then again at the surface height found there
  // (each plane kept strictly between C and P).
  const double wC = p.N.dot(C), wP = p.N.dot(P);
  auto flat_at = [&](double offset) {
    offset = std::clamp(offset, wP + 0.5 * dP, wC - 0.5 * hC);
    FlatRefraction f;
    RefractFlat(C, P, PlaneSurface{p.N, offset, p.n}, &f, false);
    return f.point;
  };
  Eigen::Vector3d S0 = flat_at(wave.offset_m);
  S0 = flat_at(wave.offset_m + HeightAt(wave, p.D.dot(S0)).h);
  Eigen::Vector2d x(p.D.dot(S0), p.E.dot(S0));

  out->scanned = false;
  out->roots = 0;
  int its = 0;
  const bool converged = Newton(p, &x, &its);
  out->iterations = its;
  bool scan = options.always_scan || !converged;
  if (converged && !scan) {
    const Eval e = Evaluate(p, x[0], x[1]);
    const double curvature_bound = std::abs(e.a.dot(p.N)) * WaveMaxCurvature(wave);
    const Eigen::Matrix2d& A = e.Hpath;  // smallest eigenvalue of the symmetric 2x2
    const double mean = 0.5 * (A(0, 0) + A(1, 1));
    const double lambda_min = mean - std::hypot(0.5 * (A(0, 0) - A(1, 1)), A(0, 1));
    const bool convex = e.H(0, 0) > 0.0 && e.H.determinant() > 0.0;
    scan = !convex || !(curvature_bound < options.uniqueness_margin * lambda_min);
    if (!scan) {
      const RefractionStatus st = CheckRoot(p, e);
      if (st != RefractionStatus::kOk) scan = true;  // perhaps another root is the valid one
      else out->roots = 1;
    }
  }
  if (scan) {
    out->scanned = true;
    int valid = 0;
    const RefractionStatus st = Scan(p, x[1], options, &x, &valid);
    out->roots = valid;
    if (st != RefractionStatus::kOk) return st;
  }
  const Eval e = Evaluate(p, x[0], x[1]);
  out->point = e.S;
  out->optical_path_m = e.L;
  if (options.with_derivatives) Derivatives(p, e, x[0], out);
  return RefractionStatus::kOk;
}

}  // namespace cib::adjust::refraction
