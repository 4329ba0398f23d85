// Forward model of a harmonic wave surface (Okamoto, seed 001, eq. 9-15; spec interface "wave"):
// given the projection centre C in the air and a point P in the water, the refraction point S on
//   normal.X - H = h(q) = sum_j a_j sin(k_j q) + b_j cos(k_j q),   q = direction.X.
//
// Okamoto solves the ray (eq. 12: intersection of the image ray with the surface) together with the
// orientation, carrying the ray parameters rho_i as extra unknowns (eq. 18, 30). Here, instead, the
// engine gets S as a function of (C, P, surface), so the residual stays the ordinary image residual.
//
// Formulation. With the orthonormal frame (direction, e = normal x direction, normal) a surface point
// is S(u, v) = u direction + v e + (H + h(u)) normal. The refraction points are the stationary points
// of the optical path (Fermat)
//   L(u, v) = |S - C| + n |P - S|,
// because grad L = 0 says the tangential parts of the unit ray directions satisfy e1_t = n e2_t: both
// Snell's law sin i = n sin r and the coplanarity of incident ray, refracted ray and local normal
// (the normal of eq. 14 and the refraction vector of eq. 15, tested against each other in
// wave_refraction_test.cc). A damped 2-D Newton iteration on grad L = 0 (exact Hessian, steps limited
// to 1/8 of the shortest wavelength so no crest is jumped, line search on L) starts from the flat
// solution at the local height.
//
// Several refraction points. L(u, v) is convex in v for fixed u (the surface is straight along e), so
// every stationary point is a stationary point of phi(u) = min_v L(u, v). Its Hessian is
//   H = [S_i^T M S_j] + (a.normal) h''(u) [u-u entry],  M = (I - e1 e1^T)/|S-C| + n (I - e2 e2^T)/|P-S|,
// a positive definite "path" part plus a curvature part bounded by |a| max|h''|. When the curvature
// bound is below `uniqueness_margin` times the smallest eigenvalue of the path part at the solution
// (a short wave focusing light within the depth is what breaks it: the caustic), the solution is
// taken as the only one. Otherwise phi'(u) is scanned over the whole range where a refraction point
// can lie, in steps of 1/16 of the shortest wavelength, every sign change is refined, and the valid
// roots are counted. Several valid roots are either rejected (kMultipleRefractionPoints, default) or
// the one of least optical path is taken (Fermat's minimum: the principal image) by option.
// A root is valid when the ray arrives from the air side of the local surface and leaves into the
// water side (cos i > 0, cos r > 0 with the normal along the travel), and neither the ray in air nor
// the ray in water crosses the surface again (kRayOccluded when the only root fails this).
//
// Derivatives come from the implicit function theorem on grad L(u, v; θ) = 0 at the root,
// d(u, v)/dθ = -H^{-1} d(grad L)/dθ, for θ = C, P, H, n, a_j, b_j (the wavenumbers k_j and the
// direction are known: the paper shows they must be given).
#ifndef CIB_ADJUST_REFRACTION_WAVE_REFRACTION_H
#define CIB_ADJUST_REFRACTION_WAVE_REFRACTION_H

#include <Eigen/Core>

#include "refraction_status.h"
#include "surfaces.h"

namespace cib::adjust::refraction {

// What to do when a ray has several refraction points.
enum class MultipleRootPolicy {
  kReject,              // status kMultipleRefractionPoints: the observation is ambiguous
  kLeastOpticalPath,    // take the root of least optical path (global minimum of L)
};

struct WaveSolveOptions {
  MultipleRootPolicy policy = MultipleRootPolicy::kReject;
  double uniqueness_margin = 0.25;  // see header comment; smaller scans more often (safer, slower)
  bool with_derivatives = true;
  bool always_scan = false;         // scan for every observation (tests, diagnostics)
};

// Refraction point and derivatives (object frame, metres).
struct WaveRefraction {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();     // S on the surface
  Eigen::Matrix3d d_center = Eigen::Matrix3d::Zero();  // dS/dC
  Eigen::Matrix3d d_point = Eigen::Matrix3d::Zero();   // dS/dP
  Eigen::Vector3d d_offset = Eigen::Vector3d::Zero();  // dS/dH
  Eigen::Vector3d d_index = Eigen::Vector3d::Zero();   // dS/dn (m)
  Eigen::Matrix<double, 3, kMaxWaves> d_a = Eigen::Matrix<double, 3, kMaxWaves>::Zero();  // column j: dS/da_j
  Eigen::Matrix<double, 3, kMaxWaves> d_b = Eigen::Matrix<double, 3, kMaxWaves>::Zero();  // column j: dS/db_j
  double optical_path_m = 0.0;  // L at S
  int iterations = 0;           // Newton steps of the main solve
  int roots = 0;                // valid refraction points found (1 unless the scan ran)
  bool scanned = false;         // the scan for further roots ran
};

// Solves for S (wave must be validated: ValidateWave). Status kCameraNotInAir / kPointNotInWater
// when C or P lies on the wrong side of the actual surface.
RefractionStatus RefractWave(const Eigen::Vector3d& center, const Eigen::Vector3d& point, const WaveSurface& wave,
                             WaveRefraction* out, const WaveSolveOptions& options = WaveSolveOptions());

}  // namespace cib::adjust::refraction

#endif
