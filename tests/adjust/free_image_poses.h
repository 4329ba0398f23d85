// Simulated free-block images for the engine's tests: a camera at a centre looking at a target,
// rolled about its axis, and the image's initial values (that pose perturbed).
#ifndef CIB_TESTS_ADJUST_FREE_IMAGE_POSES_H
#define CIB_TESTS_ADJUST_FREE_IMAGE_POSES_H

#include <cmath>
#include <random>
#include <string>

#include <Eigen/Dense>

#include "camera_model.h"
#include "project.h"

namespace cib::adjust::testing {

// Object-to-camera rotation of a camera at `centre` looking at `target` (camera looks along -z),
// rolled by `roll` (rad) about its optical axis.
inline Mat3<double> LookAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target, double roll) {
  const Eigen::Vector3d back = (centre - target).normalized();  // camera +z
  const Eigen::Vector3d right = Eigen::Vector3d::UnitY().cross(back).normalized();
  const Eigen::Vector3d up = back.cross(right);
  const Eigen::Vector3d r1 = std::cos(roll) * right + std::sin(roll) * up;
  const Eigen::Vector3d r2 = -std::sin(roll) * right + std::cos(roll) * up;
  Mat3<double> m;
  for (int j = 0; j < 3; ++j) {
    m.m[0][j] = r1(j);
    m.m[1][j] = r2(j);
    m.m[2][j] = back(j);
  }
  return m;
}

inline Pose<double> LookAtPose(const Eigen::Vector3d& centre, const Eigen::Vector3d& target, double roll) {
  Pose<double> pose;
  pose.cam_from_object = LookAt(centre, target, roll);
  for (int c = 0; c < 3; ++c) pose.center[c] = centre(c);
  return pose;
}

// The free image `id` with the initial values of `pose` perturbed by angle_sigma_deg (omega, phi,
// kappa) and position_sigma_m (X0, Y0, Z0), drawn in that order from the caller's unit normal
// `gauss` (its state carries on: the caller's sequence of draws is kept).
inline ImageSpec PerturbedImage(const std::string& id, const Pose<double>& pose, double angle_sigma_deg,
                                double position_sigma_m, std::mt19937_64& rng, std::normal_distribution<double>& gauss) {
  double om, ph, ka;
  OpkFromRotation(pose.cam_from_object, &om, &ph, &ka);
  ImageSpec im;
  im.id = id;
  im.omega_deg = RadToDeg(om) + angle_sigma_deg * gauss(rng);
  im.phi_deg = RadToDeg(ph) + angle_sigma_deg * gauss(rng);
  im.kappa_deg = RadToDeg(ka) + angle_sigma_deg * gauss(rng);
  im.x0_m = pose.center[0] + position_sigma_m * gauss(rng);
  im.y0_m = pose.center[1] + position_sigma_m * gauss(rng);
  im.z0_m = pose.center[2] + position_sigma_m * gauss(rng);
  return im;
}

}  // namespace cib::adjust::testing

#endif
