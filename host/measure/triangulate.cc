#include "measure/triangulate.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace cib::measure {

Ray PixelRay(const adjust::CameraIntrinsics& cam, const adjust::Pose<double>& pose, double u, double v) {
  double dist[7], x, y, xc, yc;
  adjust::DistortionArray(cam, dist);
  adjust::PixelToImage(cam, u, v, &x, &y);
  adjust::CorrectObservation(dist, x, y, &xc, &yc);
  const double d[3] = {xc, yc, -cam.c};
  Ray r;
  double n = 0;
  for (int i = 0; i < 3; ++i) {
    r.origin[i] = pose.center[i];
    r.direction[i] = pose.cam_from_object.m[0][i] * d[0] + pose.cam_from_object.m[1][i] * d[1] +
                     pose.cam_from_object.m[2][i] * d[2];
    n += r.direction[i] * r.direction[i];
  }
  n = std::sqrt(n);
  for (double& c : r.direction) c /= n;
  return r;
}

bool Triangulate(const std::vector<Ray>& rays, double point[3], double min_angle_deg) {
  if (rays.size() < 2) return false;
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double max_angle = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const Eigen::Vector3d d(rays[i].direction), o(rays[i].origin);
    const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - d * d.transpose();
    a += p;
    b += p * o;
    for (size_t j = 0; j < i; ++j) {
      const double c = std::clamp(d.dot(Eigen::Vector3d(rays[j].direction)), -1.0, 1.0);
      max_angle = std::max(max_angle, std::acos(c));
    }
  }
  if (max_angle < min_angle_deg * M_PI / 180.0) return false;
  const Eigen::Vector3d x = a.ldlt().solve(b);
  if (!x.allFinite()) return false;
  for (int i = 0; i < 3; ++i) point[i] = x(i);
  return true;
}

}  // namespace cib::measure
