// Residual families of the adjustment, one functor each (Ceres style: templated operator() and a
// static Create()). Every residual is whitened: (model - observation) / sigma, so the Jacobian
// Ceres hands to the statistics is the weighted design matrix P^(1/2) A of eq. (1).
//
// Ray-model seam: the image observation functors are templated on a Ray policy that maps a point
// in the object frame and an image pose to ideal image coordinates (pixels, y up). StraightRay is
// the collinearity of eq. (15). A refracted ray (host/adjust/refraction/, another module) plugs in
// as a second policy, chosen per observation in observation_costs.cc from the point's medium. The
// functors hold the policy as a member (a refracted ray carries its surface).
#ifndef CIB_ADJUST_RESIDUALS_H
#define CIB_ADJUST_RESIDUALS_H

#include <cmath>

#include <ceres/ceres.h>

#include "camera_model.h"

namespace cib::adjust {

// Ray policy: straight line from the point through the projection centre (eq. 15).
struct StraightRay {
  template <typename T>
  bool operator()(const Pose<T>& pose, const T* point_in_object, const T& c, T* x, T* y) const {
    T pc[3];
    PointInCamera(pose, point_in_object, pc);
    return ProjectCollinear(c, pc, x, y);
  }
};

// Pose of an image of a circular block from its parameter blocks.
//   block[4] = (omega0, phi0, kappa0 (rad), r (m)); height[1] = h (m); image[3] = (alpha, theta, nu) (rad).
template <typename T>
Pose<T> CircularPoseFromBlocks(const T* block, const T* height, const T* image, RotationOrder order) {
  return CircularPose(block[0], block[1], block[2], block[3], height[0], image[0], image[1], image[2], order);
}

// Image observation in a circular block, camera fixed: the observation was corrected once (eq. 17,
// 20) into (x_corr, y_corr) because no camera parameter is estimated. Residual (2): eq. (31)/(49).
// With the camera estimated, these costs for a unit camera are wrapped by self_calibrated_cost.h.
template <typename Ray = StraightRay>
struct CircularObservationCost {
  CircularObservationCost(double x_corr, double y_corr, double c_px, double sigma_px, RotationOrder order,
                          const Ray& ray = Ray())
      : x_corr(x_corr), y_corr(y_corr), c_px(c_px), inv_sigma(1.0 / sigma_px), order(order), ray(ray) {}

  template <typename T>
  bool operator()(const T* block, const T* height, const T* image, const T* point, T* residual) const {
    const Pose<T> pose = CircularPoseFromBlocks(block, height, image, order);
    T x, y;
    if (!ray(pose, point, T(c_px), &x, &y)) return false;
    residual[0] = (x - x_corr) * inv_sigma;
    residual[1] = (y - y_corr) * inv_sigma;
    return true;
  }

  static ceres::CostFunction* Create(double x_corr, double y_corr, double c_px, double sigma_px, RotationOrder order,
                                     const Ray& ray = Ray()) {
    return new ceres::AutoDiffCostFunction<CircularObservationCost, 2, 4, 1, 3, 3>(
        new CircularObservationCost(x_corr, y_corr, c_px, sigma_px, order, ray));
  }

  double x_corr, y_corr;  // corrected observation (px, y up)
  double c_px;            // camera constant (px)
  double inv_sigma;       // 1 / sigma of the observation (1/px)
  RotationOrder order;
  Ray ray;                // ray policy (a refracted ray carries its surface)
};

// Image observation in a free block: pose[6] = (omega, phi, kappa (rad), X0, Y0, Z0 (m)).
template <typename Ray = StraightRay>
struct FreeObservationCost {
  FreeObservationCost(double x_corr, double y_corr, double c_px, double sigma_px, const Ray& ray = Ray())
      : x_corr(x_corr), y_corr(y_corr), c_px(c_px), inv_sigma(1.0 / sigma_px), ray(ray) {}

  template <typename T>
  bool operator()(const T* pose6, const T* point, T* residual) const {
    const Pose<T> pose = FreePose(pose6[0], pose6[1], pose6[2], pose6[3], pose6[4], pose6[5]);
    T x, y;
    if (!ray(pose, point, T(c_px), &x, &y)) return false;
    residual[0] = (x - x_corr) * inv_sigma;
    residual[1] = (y - y_corr) * inv_sigma;
    return true;
  }

  static ceres::CostFunction* Create(double x_corr, double y_corr, double c_px, double sigma_px, const Ray& ray = Ray()) {
    return new ceres::AutoDiffCostFunction<FreeObservationCost, 2, 6, 3>(
        new FreeObservationCost(x_corr, y_corr, c_px, sigma_px, ray));
  }

  double x_corr, y_corr, c_px, inv_sigma;
  Ray ray;
};

// Image observation of a point in water through an interface whose parameters are estimated: the
// extra block iface of refraction/interface_io.h ([H, n] for a plane, [H, n, a..., b...] for a wave;
// kIface entries) goes to the Ray's iface call. Camera fixed (corrected observation).
template <typename Ray, int kIface>
struct CircularObservationIfaceCost {
  CircularObservationIfaceCost(double x_corr, double y_corr, double c_px, double sigma_px, RotationOrder order,
                               const Ray& ray)
      : x_corr(x_corr), y_corr(y_corr), c_px(c_px), inv_sigma(1.0 / sigma_px), order(order), ray(ray) {}

  template <typename T>
  bool operator()(const T* block, const T* height, const T* image, const T* point, const T* iface,
                  T* residual) const {
    const Pose<T> pose = CircularPoseFromBlocks(block, height, image, order);
    T x, y;
    if (!ray(pose, point, iface, T(c_px), &x, &y)) return false;
    residual[0] = (x - x_corr) * inv_sigma;
    residual[1] = (y - y_corr) * inv_sigma;
    return true;
  }

  static ceres::CostFunction* Create(double x_corr, double y_corr, double c_px, double sigma_px, RotationOrder order,
                                     const Ray& ray) {
    return new ceres::AutoDiffCostFunction<CircularObservationIfaceCost, 2, 4, 1, 3, 3, kIface>(
        new CircularObservationIfaceCost(x_corr, y_corr, c_px, sigma_px, order, ray));
  }

  double x_corr, y_corr, c_px, inv_sigma;
  RotationOrder order;
  Ray ray;
};

template <typename Ray, int kIface>
struct FreeObservationIfaceCost {
  FreeObservationIfaceCost(double x_corr, double y_corr, double c_px, double sigma_px, const Ray& ray)
      : x_corr(x_corr), y_corr(y_corr), c_px(c_px), inv_sigma(1.0 / sigma_px), ray(ray) {}

  template <typename T>
  bool operator()(const T* pose6, const T* point, const T* iface, T* residual) const {
    const Pose<T> pose = FreePose(pose6[0], pose6[1], pose6[2], pose6[3], pose6[4], pose6[5]);
    T x, y;
    if (!ray(pose, point, iface, T(c_px), &x, &y)) return false;
    residual[0] = (x - x_corr) * inv_sigma;
    residual[1] = (y - y_corr) * inv_sigma;
    return true;
  }

  static ceres::CostFunction* Create(double x_corr, double y_corr, double c_px, double sigma_px, const Ray& ray) {
    return new ceres::AutoDiffCostFunction<FreeObservationIfaceCost, 2, 6, 3, kIface>(
        new FreeObservationIfaceCost(x_corr, y_corr, c_px, sigma_px, ray));
  }

  double x_corr, y_corr, c_px, inv_sigma;
  Ray ray;
};

// Scale, eq. (32): |P_i - P_j| - d over sigma (m).
struct DistanceCost {
  DistanceCost(double d_m, double sigma_m) : d_m(d_m), inv_sigma(1.0 / sigma_m) {}
  template <typename T>
  bool operator()(const T* p, const T* q, T* residual) const {
    using std::sqrt;
    const T dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
    residual[0] = (sqrt(dx * dx + dy * dy + dz * dz) - T(d_m)) * inv_sigma;
    return true;
  }
  static ceres::CostFunction* Create(double d_m, double sigma_m) {
    return new ceres::AutoDiffCostFunction<DistanceCost, 1, 3, 3>(new DistanceCost(d_m, sigma_m));
  }
  double d_m, inv_sigma;
};

// Prior (weighted observation of an initial value, thesis 7.2) on one coordinate of a parameter
// block of size N: (p[index] - value) / sigma. Analytic: the Jacobian is one constant entry.
template <int N>
class ParameterPriorCost : public ceres::SizedCostFunction<1, N> {
 public:
  ParameterPriorCost(int index, double value, double sigma) : index_(index), value_(value), inv_sigma_(1.0 / sigma) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    residuals[0] = (parameters[0][index_] - value_) * inv_sigma_;
    if (jacobians && jacobians[0]) {
      for (int k = 0; k < N; ++k) jacobians[0][k] = 0.0;
      jacobians[0][index_] = inv_sigma_;
    }
    return true;
  }

 private:
  int index_;
  double value_, inv_sigma_;
};

}  // namespace cib::adjust

#endif  // CIB_ADJUST_RESIDUALS_H
