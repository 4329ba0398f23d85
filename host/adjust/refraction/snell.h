// Snell's law in vector form, and tracing an image ray from the camera into the water: the inverse of
// the forward models, used by the tests, by the simulators and by whoever needs "where does this pixel
// look at depth t".
#ifndef CIB_ADJUST_REFRACTION_SNELL_H
#define CIB_ADJUST_REFRACTION_SNELL_H

#include <Eigen/Core>

#include "surfaces.h"

namespace cib::adjust::refraction {

// Refracted direction of a ray (Okamoto eq. 15):
//   N t = d - m [cos i - sqrt(N^2 - 1 + cos^2 i)],  cos i = d.m,
// d the unit direction of travel, m the unit surface normal ORIENTED ALONG THE TRAVEL (d.m > 0, i.e.
// pointing into the second medium), N = n_to / n_from. Eq. 15 as printed holds only with this
// orientation: Okamoto's own normal of eq. 14 points up (into the air), against a ray that travels
// down; with that normal cos i < 0 and the printed bracket would have to read cos i + sqrt(...).
// A normal given the other way is flipped here. Returns false on total internal reflection.
bool RefractDirection(const Eigen::Vector3d& d, const Eigen::Vector3d& normal, double n_from, double n_to,
                      Eigen::Vector3d* t);

// Traces the ray C + s dir (dir need not be unit) down to the plane, refracts it and goes on in the
// water until the point lies `depth_m` below the surface (along the normal). Returns false if the ray
// does not go down to the surface or C is not above it. *surface_point receives the refraction point.
bool TraceThroughPlane(const Eigen::Vector3d& center, const Eigen::Vector3d& dir, const PlaneSurface& plane,
                       double depth_m, Eigen::Vector3d* point, Eigen::Vector3d* surface_point = nullptr);

// First intersection of the ray C + s dir (s > 0) with the wave surface (Okamoto eq. 12-13), found by
// marching in steps short against the shortest wavelength and refining by bisection+Newton.
bool IntersectWave(const Eigen::Vector3d& center, const Eigen::Vector3d& dir, const WaveSurface& wave,
                   Eigen::Vector3d* surface_point);

// Unit normal of the wave surface at the surface point S, pointing into the air (Okamoto eq. 14, 25):
// gradient of normal.X - H - h(direction.X), i.e. normal - h'(q) direction, normalised.
Eigen::Vector3d WaveNormal(const WaveSurface& wave, const Eigen::Vector3d& surface_point);

// Like TraceThroughPlane for a wave surface: intersect, refract with eq. 15 at the local normal and
// go on in the water for the ray length `water_path_m` (m) after the refraction point.
bool TraceThroughWave(const Eigen::Vector3d& center, const Eigen::Vector3d& dir, const WaveSurface& wave,
                      double water_path_m, Eigen::Vector3d* point, Eigen::Vector3d* surface_point = nullptr);

// Traces a ray from the projection centre (camera frame origin) with direction dir_cam through the
// flat port (air -> glass -> water) for `water_path_m` metres in the water. *inner_point receives the
// crossing of the inner glass surface. Returns false if the ray does not go towards the port.
bool TraceThroughFlatPort(const Eigen::Vector3d& dir_cam, const FlatPort& port, double water_path_m,
                          Eigen::Vector3d* point_cam, Eigen::Vector3d* inner_point = nullptr);

}  // namespace cib::adjust::refraction

#endif
