// Forward model of a flat water surface (Shmutter & Bonfiglioli, seed 002; spec interface "plane"):
// given the projection centre C in the air and a point P in the water, the refraction point S on the
// surface through which the camera sees P. The engine projects S with the ordinary collinearity
// (camera_model.h), so the residual stays in image space.
//
// The problem is one-dimensional: S lies in the plane of incidence spanned by the normal and P - C,
// on the segment between the feet C0 and P0 of C and P on the surface. Writing S = C0 + t (P0 - C0),
// t in [0, 1], Snell's law sin i = n sin r reads
//   g(t) = t / sqrt(t^2 d^2 + hC^2) - n (1 - t) / sqrt((1 - t)^2 d^2 + dP^2) = 0        (*)
// (divided by d = |P0 - C0|; hC height of C above, dP depth of P below the surface). g is strictly
// increasing, g(0) < 0 < g(1), so the root is unique and bracketed; (*) is smooth in d^2, so the
// nadir ray d = 0 needs no special case. A safeguarded Newton iteration starts from the paraxial
// root t0 = n hC / (dP + n hC), which is exact for n = 1 (the straight line).
//
// Derivatives come from the implicit function theorem at the converged root, dt/dθ = -g_θ / g_t, not
// from differentiating the iteration. The normal's derivative (d_normal) is offered too. Their agreement with eq. (1.6) of the seed and with a ray traced
// by the vector Snell law is tested in tests/refraction/flat_refraction_test.cc.
#ifndef CIB_ADJUST_REFRACTION_FLAT_REFRACTION_H
#define CIB_ADJUST_REFRACTION_FLAT_REFRACTION_H

#include <Eigen/Core>

#include "refraction_status.h"
#include "surfaces.h"

namespace cib::adjust::refraction {

// Refraction point and its derivatives (object frame, metres).
struct FlatRefraction {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();     // S on the surface
  Eigen::Matrix3d d_center = Eigen::Matrix3d::Zero();  // dS/dC
  Eigen::Matrix3d d_point = Eigen::Matrix3d::Zero();   // dS/dP
  Eigen::Vector3d d_offset = Eigen::Vector3d::Zero();  // dS/dH (m/m)
  Eigen::Vector3d d_index = Eigen::Vector3d::Zero();   // dS/dn (m)
  // dS/dnormal: derivative of S(normal / |normal|) at the unit normal, i.e. zero along the normal
  // itself; use it with a sphere manifold (or two tilt angles) when the surface's tilt is estimated
  // (e.g. a station whose rotation axis is not quite along gravity, over a tank).
  Eigen::Matrix3d d_normal = Eigen::Matrix3d::Zero();
  double t = 0.0;                                      // S = C0 + t (P0 - C0), in [0, 1]
  int iterations = 0;                                  // Newton steps taken
};

// Solves (*) for the plane (normal must be unit: ValidatePlane). Derivatives are filled only when
// with_derivatives. Status kCameraNotInAir / kPointNotInWater when C or P is on the wrong side.
RefractionStatus RefractFlat(const Eigen::Vector3d& center, const Eigen::Vector3d& point, const PlaneSurface& plane,
                             FlatRefraction* out, bool with_derivatives = true);

// Shmutter & Bonfiglioli eq. (1.6): horizontal displacement, on the surface, between the refraction
// point of an image ray with object-frame direction q (any length) and the foot of the point at
// depth t below it: Delta = q_tangential t / sqrt(|q|^2 (n^2 - 1) + w^2), w = q.normal. The vector
// form of the seed's Delta X', Delta Y' (they are its components along the surface axes).
// OCR fix: the seed prints the root as sqrt(|q'| 2(n^2 - 1) + w'^2); the "2" is the exponent of |q'|
// (F(w) of eq. 1.7 has |q|^2, and only |q|^2 (n^2 - 1) + w^2 = n^2 |q|^2 - |q_t|^2 makes
// t |q_t| / F the underwater run t tan(r) of Snell's law).
Eigen::Vector3d ShmutterBonfiglioliDisplacement(const Eigen::Vector3d& q, const Eigen::Vector3d& normal, double n,
                                                double depth_m);

}  // namespace cib::adjust::refraction

#endif
