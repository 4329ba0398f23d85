// Ceres-friendly entry points: the refraction point for double or ceres::Jet inputs, so a templated
// cost functor (AutoDiffCostFunction) can call the ray models like any other function.
//
// The documented Ceres pattern for an implicitly defined function (Ceres "Interfacing with Automatic
// Differentiation"): solve with the scalar parts (Jet::a) only, then fill the derivative parts (Jet::v)
// with the chain rule through the Jacobian of the implicit function theorem,
//   S.v = dS/dC C.v + dS/dP P.v + dS/dH H.v + dS/dn n.v (+ dS/da_j a_j.v + dS/db_j b_j.v),
// so AutoDiff never differentiates the iteration. Overloads: a plain-double one and one per Jet size.
//
// On a status other than kOk the outputs are untouched; a cost functor should then return false
// (Ceres treats the step as infeasible). The engine should reject such observations up front, at the
// initial values, with the status name as the reason.
#ifndef CIB_ADJUST_REFRACTION_REFRACTION_JET_H
#define CIB_ADJUST_REFRACTION_REFRACTION_JET_H

#include <ceres/jet.h>

#include <Eigen/Core>

#include "adjust/camera_model.h"
#include "flat_port.h"
#include "flat_refraction.h"
#include "refraction_status.h"
#include "wave_refraction.h"

namespace cib::adjust::refraction {

// --- flat surface -------------------------------------------------------------------------------

// Refraction point S (object frame, m) of the point P in water seen from C, plane normal.X = H
// (normal: unit, fixed, into the air), water index n.
inline RefractionStatus RefractionPointFlat(const double C[3], const double P[3], const double& H, const double& n,
                                            const Eigen::Vector3d& normal, double S[3]) {
  const PlaneSurface plane{normal, H, n};
  FlatRefraction r;
  const RefractionStatus st =
      RefractFlat(Eigen::Vector3d(C[0], C[1], C[2]), Eigen::Vector3d(P[0], P[1], P[2]), plane, &r, false);
  if (st != RefractionStatus::kOk) return st;
  for (int i = 0; i < 3; ++i) S[i] = r.point[i];
  return st;
}

template <int N>
RefractionStatus RefractionPointFlat(const ceres::Jet<double, N> C[3], const ceres::Jet<double, N> P[3],
                                     const ceres::Jet<double, N>& H, const ceres::Jet<double, N>& n,
                                     const Eigen::Vector3d& normal, ceres::Jet<double, N> S[3]) {
  const PlaneSurface plane{normal, H.a, n.a};
  FlatRefraction r;
  const RefractionStatus st = RefractFlat(Eigen::Vector3d(C[0].a, C[1].a, C[2].a),
                                          Eigen::Vector3d(P[0].a, P[1].a, P[2].a), plane, &r, true);
  if (st != RefractionStatus::kOk) return st;
  for (int i = 0; i < 3; ++i) {
    S[i].a = r.point[i];
    S[i].v = r.d_offset[i] * H.v + r.d_index[i] * n.v;
    for (int j = 0; j < 3; ++j) S[i].v += r.d_center(i, j) * C[j].v + r.d_point(i, j) * P[j].v;
  }
  return st;
}

// The same with the normal as a parameter (a 3-vector kept unit by a ceres::SphereManifold<3>, for a
// surface whose tilt is estimated): S depends on normal / |normal|.
inline RefractionStatus RefractionPointFlatNormal(const double C[3], const double P[3], const double& H,
                                                  const double& n, const double normal[3], double S[3]) {
  return RefractionPointFlat(C, P, H, n, Eigen::Vector3d(normal[0], normal[1], normal[2]).normalized(), S);
}

template <int N>
RefractionStatus RefractionPointFlatNormal(const ceres::Jet<double, N> C[3], const ceres::Jet<double, N> P[3],
                                           const ceres::Jet<double, N>& H, const ceres::Jet<double, N>& n,
                                           const ceres::Jet<double, N> normal[3], ceres::Jet<double, N> S[3]) {
  const Eigen::Vector3d raw(normal[0].a, normal[1].a, normal[2].a);
  const double len = raw.norm();
  const PlaneSurface plane{raw / len, H.a, n.a};
  FlatRefraction r;
  const RefractionStatus st = RefractFlat(Eigen::Vector3d(C[0].a, C[1].a, C[2].a),
                                          Eigen::Vector3d(P[0].a, P[1].a, P[2].a), plane, &r, true);
  if (st != RefractionStatus::kOk) return st;
  const Eigen::Matrix3d d_raw = r.d_normal / len;  // d(N/|N|)/dN = (I - N N^T) / |N|; d_normal has it
  for (int i = 0; i < 3; ++i) {
    S[i].a = r.point[i];
    S[i].v = r.d_offset[i] * H.v + r.d_index[i] * n.v;
    for (int j = 0; j < 3; ++j) S[i].v += r.d_center(i, j) * C[j].v + r.d_point(i, j) * P[j].v + d_raw(i, j) * normal[j].v;
  }
  return st;
}

// Image coordinates (pixels, y up; camera constant c in px) of a point in water seen through a flat
// surface: refraction point, then the collinearity of eq. (15). False (with *status) when the ray
// model has no answer or S is behind the camera (then *status stays kOk).
template <typename T>
bool ProjectThroughPlane(const Pose<T>& pose, const T point_in_object[3], const T& H, const T& n,
                         const Eigen::Vector3d& normal, const T& c, T* x, T* y, RefractionStatus* status) {
  T s[3], pc[3];
  *status = RefractionPointFlat(pose.center, point_in_object, H, n, normal, s);
  if (*status != RefractionStatus::kOk) return false;
  PointInCamera(pose, s, pc);
  return ProjectCollinear(c, pc, x, y);
}

// ProjectThroughPlane with the normal as a parameter (see RefractionPointFlatNormal).
template <typename T>
bool ProjectThroughTiltedPlane(const Pose<T>& pose, const T point_in_object[3], const T& H, const T& n,
                               const T normal[3], const T& c, T* x, T* y, RefractionStatus* status) {
  T s[3], pc[3];
  *status = RefractionPointFlatNormal(pose.center, point_in_object, H, n, normal, s);
  if (*status != RefractionStatus::kOk) return false;
  PointInCamera(pose, s, pc);
  return ProjectCollinear(c, pc, x, y);
}

// --- wave surface ------------------------------------------------------------------------------

// Refraction point through a wave surface. `geometry` supplies what is known and fixed (normal,
// direction, count and wavenumbers k_j); H, n and the coefficients a[j], b[j] (j < geometry.count)
// come as scalars so they can be estimated. The a_m, b_m, offset_m and n stored in `geometry` are
// ignored.
inline RefractionStatus RefractionPointWave(const double C[3], const double P[3], const double& H, const double& n,
                                            const double* a, const double* b, const WaveSurface& geometry,
                                            double S[3], const WaveSolveOptions& options = WaveSolveOptions()) {
  WaveSurface w = geometry;
  w.offset_m = H;
  w.n = n;
  for (int j = 0; j < w.count; ++j) w.waves[j].a_m = a[j], w.waves[j].b_m = b[j];
  WaveSolveOptions o = options;
  o.with_derivatives = false;
  WaveRefraction r;
  const RefractionStatus st =
      RefractWave(Eigen::Vector3d(C[0], C[1], C[2]), Eigen::Vector3d(P[0], P[1], P[2]), w, &r, o);
  if (st != RefractionStatus::kOk) return st;
  for (int i = 0; i < 3; ++i) S[i] = r.point[i];
  return st;
}

template <int N>
RefractionStatus RefractionPointWave(const ceres::Jet<double, N> C[3], const ceres::Jet<double, N> P[3],
                                     const ceres::Jet<double, N>& H, const ceres::Jet<double, N>& n,
                                     const ceres::Jet<double, N>* a, const ceres::Jet<double, N>* b,
                                     const WaveSurface& geometry, ceres::Jet<double, N> S[3],
                                     const WaveSolveOptions& options = WaveSolveOptions()) {
  WaveSurface w = geometry;
  w.offset_m = H.a;
  w.n = n.a;
  for (int j = 0; j < w.count; ++j) w.waves[j].a_m = a[j].a, w.waves[j].b_m = b[j].a;
  WaveSolveOptions o = options;
  o.with_derivatives = true;
  WaveRefraction r;
  const RefractionStatus st = RefractWave(Eigen::Vector3d(C[0].a, C[1].a, C[2].a),
                                          Eigen::Vector3d(P[0].a, P[1].a, P[2].a), w, &r, o);
  if (st != RefractionStatus::kOk) return st;
  for (int i = 0; i < 3; ++i) {
    S[i].a = r.point[i];
    S[i].v = r.d_offset[i] * H.v + r.d_index[i] * n.v;
    for (int j = 0; j < 3; ++j) S[i].v += r.d_center(i, j) * C[j].v + r.d_point(i, j) * P[j].v;
    for (int j = 0; j < w.count; ++j) S[i].v += r.d_a(i, j) * a[j].v + r.d_b(i, j) * b[j].v;
  }
  return st;
}

// Image coordinates (px, y up) of a point in water seen through a wave surface (see
// ProjectThroughPlane).
template <typename T>
bool ProjectThroughWave(const Pose<T>& pose, const T point_in_object[3], const T& H, const T& n, const T* a,
                        const T* b, const WaveSurface& geometry, const T& c, T* x, T* y, RefractionStatus* status,
                        const WaveSolveOptions& options = WaveSolveOptions()) {
  T s[3], pc[3];
  *status = RefractionPointWave(pose.center, point_in_object, H, n, a, b, geometry, s, options);
  if (*status != RefractionStatus::kOk) return false;
  PointInCamera(pose, s, pc);
  return ProjectCollinear(c, pc, x, y);
}

// --- flat-port housing ---------------------------------------------------------------------------

// Inner-glass crossing S1 (camera frame) of the ray to the point X (camera frame) through a flat port
// whose normal is fixed; distance, thickness and the two indices come as scalars (estimable).
inline RefractionStatus RefractionPointFlatPort(const double X[3], const double& distance, const double& thickness,
                                                const double& n_glass, const double& n_water,
                                                const Eigen::Vector3d& normal_cam, double S1[3]) {
  const FlatPort port{normal_cam, distance, thickness, n_glass, n_water};
  FlatPortRefraction r;
  const RefractionStatus st = RefractFlatPort(Eigen::Vector3d(X[0], X[1], X[2]), port, &r, false);
  if (st != RefractionStatus::kOk) return st;
  for (int i = 0; i < 3; ++i) S1[i] = r.inner_point[i];
  return st;
}

template <int N>
RefractionStatus RefractionPointFlatPort(const ceres::Jet<double, N> X[3], const ceres::Jet<double, N>& distance,
                                         const ceres::Jet<double, N>& thickness, const ceres::Jet<double, N>& n_glass,
                                         const ceres::Jet<double, N>& n_water, const Eigen::Vector3d& normal_cam,
                                         ceres::Jet<double, N> S1[3]) {
  const FlatPort port{normal_cam, distance.a, thickness.a, n_glass.a, n_water.a};
  FlatPortRefraction r;
  const RefractionStatus st = RefractFlatPort(Eigen::Vector3d(X[0].a, X[1].a, X[2].a), port, &r, true);
  if (st != RefractionStatus::kOk) return st;
  for (int i = 0; i < 3; ++i) {
    S1[i].a = r.inner_point[i];
    S1[i].v = r.d_distance[i] * distance.v + r.d_thickness[i] * thickness.v + r.d_n_glass[i] * n_glass.v +
              r.d_n_water[i] * n_water.v;
    for (int j = 0; j < 3; ++j) S1[i].v += r.d_point(i, j) * X[j].v;
  }
  return st;
}

// Image coordinates (px, y up) of an object point seen by a camera in a flat-port housing: camera
// coordinates R (P - C), the port's inner-glass point, collinearity.
template <typename T>
bool ProjectThroughFlatPort(const Pose<T>& pose, const T point_in_object[3], const T& distance, const T& thickness,
                            const T& n_glass, const T& n_water, const Eigen::Vector3d& normal_cam, const T& c, T* x,
                            T* y, RefractionStatus* status) {
  T pc[3], s1[3];
  PointInCamera(pose, point_in_object, pc);
  *status = RefractionPointFlatPort(pc, distance, thickness, n_glass, n_water, normal_cam, s1);
  if (*status != RefractionStatus::kOk) return false;
  return ProjectCollinear(c, s1, x, y);
}

}  // namespace cib::adjust::refraction

#endif
