// Helpers shared by the refraction tests: central finite differences and a camera looking at the water.
#ifndef CIB_TESTS_REFRACTION_TEST_UTIL_H
#define CIB_TESTS_REFRACTION_TEST_UTIL_H

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>

#include "adjust/camera_model.h"

namespace cib::adjust::refraction::testing {

// Central difference of a vector function of one scalar: (f(x + h) - f(x - h)) / 2h.
inline Eigen::Vector3d CentralDiff(const std::function<Eigen::Vector3d(double)>& f, double h) {
  return (f(h) - f(-h)) / (2.0 * h);
}

// Image-ray direction in the object frame for image coordinates (x, y) (px, y up), camera constant c:
// the camera looks along -z, so the camera-frame direction is (x, y, -c) (inverse of eq. 15).
inline Eigen::Vector3d RayDirection(const Pose<double>& pose, double c, double x, double y) {
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = pose.cam_from_object.m[i][j];
  return R.transpose() * Eigen::Vector3d(x, y, -c);
}

// Collinearity projection of an object point (px).
inline Eigen::Vector2d Project(const Pose<double>& pose, double c, const Eigen::Vector3d& X) {
  double pc[3], x = 0, y = 0;
  const double p[3] = {X[0], X[1], X[2]};
  PointInCamera(pose, p, pc);
  ProjectCollinear(c, pc, &x, &y);
  return {x, y};
}

// Eigen vector -> Pose-compatible centre.
inline Eigen::Vector3d Center(const Pose<double>& pose) {
  return {pose.center[0], pose.center[1], pose.center[2]};
}

// A unit vector obtained by tilting `base` by small angles (rad) about two axes.
inline Eigen::Vector3d Tilted(const Eigen::Vector3d& base, double ax, double az) {
  return (Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(az, Eigen::Vector3d::UnitZ()) * base)
      .normalized();
}

}  // namespace cib::adjust::refraction::testing

#endif
