// Forward model of a flat-port underwater housing (beyond the seeds): the camera looks through a
// plane-parallel glass window fixed in the camera frame into the water. Air inside (n = 1), glass
// (n_glass, thickness), water (n_water). Given the point in camera coordinates, the model returns the
// point S1 where its ray crosses the inner glass surface; S1 lies on the ray through the projection
// centre, so the ordinary collinearity of S1 gives the image point.
//
// All interfaces are parallel, so the ray stays in the plane of the port normal m and the point, and
// the ray invariant p = sin(theta_air) = n_glass sin(theta_glass) = n_water sin(theta_water) (Snell,
// three times) fixes it. With the axial distances d0 (centre to glass), tg (glass), dw = z - d0 - tg
// (water) and the radial distance rho of the point from the axis:
//   d0 tan(theta_a) + tg tan(theta_g) + dw tan(theta_w) = rho.
// Writing p = tau rho (smooth at rho = 0) this is
//   F(tau) = d0 tau / sqrt(1 - q) + tg tau / sqrt(ng^2 - q) + dw tau / sqrt(nw^2 - q) - 1 = 0,  q = tau^2 rho^2,
// increasing and convex in tau, with F >= 0 at the paraxial root tau0 = 1 / (d0 + tg/ng + dw/nw):
// Newton from tau0 descends monotonically onto the root (kept inside the domain by a safeguard).
// Derivatives by the implicit function theorem at the root.
#ifndef CIB_ADJUST_REFRACTION_FLAT_PORT_H
#define CIB_ADJUST_REFRACTION_FLAT_PORT_H

#include <Eigen/Core>

#include "refraction_status.h"
#include "surfaces.h"

namespace cib::adjust::refraction {

struct FlatPortRefraction {
  Eigen::Vector3d inner_point = Eigen::Vector3d::Zero();  // S1 on the inner glass surface (camera frame, m)
  Eigen::Matrix3d d_point = Eigen::Matrix3d::Zero();      // dS1 / d(point in camera frame)
  Eigen::Vector3d d_distance = Eigen::Vector3d::Zero();   // dS1 / d(distance_m)
  Eigen::Vector3d d_thickness = Eigen::Vector3d::Zero();  // dS1 / d(glass_thickness_m)
  Eigen::Vector3d d_n_glass = Eigen::Vector3d::Zero();    // dS1 / d(n_glass) (m)
  Eigen::Vector3d d_n_water = Eigen::Vector3d::Zero();    // dS1 / d(n_water) (m)
  int iterations = 0;
};

// Port must be validated (ValidateFlatPort). kPointBehindPort when the point is not beyond the outer
// glass surface.
RefractionStatus RefractFlatPort(const Eigen::Vector3d& point_in_camera, const FlatPort& port,
                                 FlatPortRefraction* out, bool with_derivatives = true);

}  // namespace cib::adjust::refraction

#endif
