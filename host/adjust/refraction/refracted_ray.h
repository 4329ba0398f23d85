// Ray policies for the engine's image residuals (host/adjust/residuals.h, "Ray-model seam"): they map
// a pose and a point in the water to ideal image coordinates (px, y up) through the interface.
//
// Two shapes, for the two ways the engine can hold the interface:
//  * fixed interface: the policy carries the surface; operator()(pose, point, c, x, y) has the
//    StraightRay signature. (The engine's functors then keep the policy as a member instead of
//    default-constructing Ray().)
//  * estimated interface: operator()(pose, point, iface, c, x, y) with iface the parameter block of
//    interface_io.h ([H, n] for a plane, [H, n, a_1..a_m, b_1..b_m] for a wave); for per-image wave
//    coefficients, the (pose, point, h_n, ab, c, x, y) overload takes [H, n] and [a..., b...] apart.
#ifndef CIB_ADJUST_REFRACTION_REFRACTED_RAY_H
#define CIB_ADJUST_REFRACTION_REFRACTED_RAY_H

#include <cmath>

#include "refraction_jet.h"
#include "surfaces.h"

namespace cib::adjust::refraction {

// Through a flat surface normal.X = H.
struct PlaneRay {
  PlaneSurface plane;  // normal fixed; offset and n used by the fixed-interface call only

  template <typename T>
  bool operator()(const Pose<T>& pose, const T* point, const T& c, T* x, T* y) const {
    RefractionStatus st;
    return ProjectThroughPlane(pose, point, T(plane.offset_m), T(plane.n), plane.normal, c, x, y, &st);
  }
  template <typename T>
  bool operator()(const Pose<T>& pose, const T* point, const T* iface, const T& c, T* x, T* y) const {
    RefractionStatus st;
    return ProjectThroughPlane(pose, point, iface[0], iface[1], plane.normal, c, x, y, &st);
  }
  // Estimated tilt: normal[3] is its own block on a ceres::SphereManifold<3> (estimate "normal").
  template <typename T>
  bool operator()(const Pose<T>& pose, const T* point, const T* iface, const T* normal, const T& c, T* x, T* y) const {
    RefractionStatus st;
    return ProjectThroughTiltedPlane(pose, point, iface[0], iface[1], normal, c, x, y, &st);
  }
};

// Through a flat surface whose tilt is estimated as two angles (engine, `"estimate": ["normal"]`):
// normal = N0 + t1 e1 + t2 e2 (then normalised), with e1, e2 a fixed basis of the initial plane
// (TiltBasis) and t1, t2 the tangents of the tilts towards e1 and e2. No manifold is needed, so the
// engine's statistics see two ordinary coordinates.
struct TiltedPlaneRay {
  PlaneSurface plane;  // initial normal N0
  Eigen::Vector3d e1{1.0, 0.0, 0.0}, e2{0.0, 0.0, 1.0};

  template <typename T>
  bool operator()(const Pose<T>& pose, const T* point, const T* iface, const T* tilt, const T& c, T* x, T* y) const {
    T normal[3];
    for (int i = 0; i < 3; ++i) normal[i] = T(plane.normal[i]) + tilt[0] * e1[i] + tilt[1] * e2[i];
    RefractionStatus st;
    return ProjectThroughTiltedPlane(pose, point, iface[0], iface[1], normal, c, x, y, &st);
  }
};

// A right-handed unit basis (e1, e2) of the plane perpendicular to the unit vector n.
inline void TiltBasis(const Eigen::Vector3d& n, Eigen::Vector3d* e1, Eigen::Vector3d* e2) {
  const Eigen::Vector3d any = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  *e1 = n.cross(any).normalized();
  *e2 = n.cross(*e1);
}
// The tilted unit normal of TiltedPlaneRay.
inline Eigen::Vector3d TiltedNormal(const Eigen::Vector3d& n0, const double tilt[2]) {
  Eigen::Vector3d e1, e2;
  TiltBasis(n0, &e1, &e2);
  return (n0 + tilt[0] * e1 + tilt[1] * e2).normalized();
}

// Through a wave surface.
struct WaveRay {
  WaveSurface wave;  // normal, direction, k_j fixed; the rest used by the fixed-interface call only
  WaveSolveOptions options;

  template <typename T>
  bool operator()(const Pose<T>& pose, const T* point, const T& c, T* x, T* y) const {
    T a[kMaxWaves], b[kMaxWaves];
    for (int j = 0; j < wave.count; ++j) a[j] = T(wave.waves[j].a_m), b[j] = T(wave.waves[j].b_m);
    RefractionStatus st;
    return ProjectThroughWave(pose, point, T(wave.offset_m), T(wave.n), a, b, wave, c, x, y, &st, options);
  }
  template <typename T>
  bool operator()(const Pose<T>& pose, const T* point, const T* iface, const T& c, T* x, T* y) const {
    RefractionStatus st;
    return ProjectThroughWave(pose, point, iface[0], iface[1], iface + 2, iface + 2 + wave.count, wave, c, x, y, &st,
                              options);
  }
  template <typename T>
  bool operator()(const Pose<T>& pose, const T* point, const T* h_n, const T* ab, const T& c, T* x, T* y) const {
    RefractionStatus st;
    return ProjectThroughWave(pose, point, h_n[0], h_n[1], ab, ab + wave.count, wave, c, x, y, &st, options);
  }
};

// Status of an observation at given (double) values, for rejecting it before the adjustment.
inline RefractionStatus CheckPlaneObservation(const PlaneSurface& plane, const double center[3], const double point[3]) {
  double s[3];
  return RefractionPointFlat(center, point, plane.offset_m, plane.n, plane.normal, s);
}
inline RefractionStatus CheckWaveObservation(const WaveSurface& wave, const double center[3], const double point[3],
                                             const WaveSolveOptions& options = WaveSolveOptions()) {
  double a[kMaxWaves], b[kMaxWaves], s[3];
  for (int j = 0; j < wave.count; ++j) a[j] = wave.waves[j].a_m, b[j] = wave.waves[j].b_m;
  return RefractionPointWave(center, point, wave.offset_m, wave.n, a, b, wave, s, options);
}

}  // namespace cib::adjust::refraction

#endif
