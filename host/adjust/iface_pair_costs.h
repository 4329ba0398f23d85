// Residuals of observations through an interface described by TWO parameter blocks after the point:
//  * non-simultaneous two-media photography (Okamoto Tables 5-7; spec interface `"per_image": true`):
//    every image sees its own wave, so the observation takes the common block [H, n] and its image's
//    wave block [a_1..a_m, b_1..b_m] (refraction/interface_io.h), Ray = refraction::WaveRay;
//  * a plane whose tilt is estimated (`"estimate": ["normal"]`): [H, n] and the two tilt angles,
//    Ray = refraction::TiltedPlaneRay.
// Plus the amplitude constraint that ties the images' waves together (the waves keep their form).
#ifndef CIB_ADJUST_IFACE_PAIR_COSTS_H
#define CIB_ADJUST_IFACE_PAIR_COSTS_H

#include <cmath>

#include <ceres/ceres.h>

#include "refracted_ray.h"
#include "residuals.h"

namespace cib::adjust {

// Circular block: block4, height1, image3, point3, [H, n], second block (kB entries). Camera fixed.
template <typename Ray, int kB>
struct CircularObservationIfacePairCost {
  CircularObservationIfacePairCost(double x_corr, double y_corr, double c_px, double sigma_px, RotationOrder order,
                                   const Ray& ray)
      : x_corr(x_corr), y_corr(y_corr), c_px(c_px), inv_sigma(1.0 / sigma_px), order(order), ray(ray) {}

  template <typename T>
  bool operator()(const T* block, const T* height, const T* image, const T* point, const T* h_n, const T* second,
                  T* residual) const {
    const Pose<T> pose = CircularPoseFromBlocks(block, height, image, order);
    T x, y;
    if (!ray(pose, point, h_n, second, T(c_px), &x, &y)) return false;
    residual[0] = (x - x_corr) * inv_sigma;
    residual[1] = (y - y_corr) * inv_sigma;
    return true;
  }

  static ceres::CostFunction* Create(double x_corr, double y_corr, double c_px, double sigma_px, RotationOrder order,
                                     const Ray& ray) {
    return new ceres::AutoDiffCostFunction<CircularObservationIfacePairCost, 2, 4, 1, 3, 3, 2, kB>(
        new CircularObservationIfacePairCost(x_corr, y_corr, c_px, sigma_px, order, ray));
  }

  double x_corr, y_corr, c_px, inv_sigma;
  RotationOrder order;
  Ray ray;
};

// Free block: pose6, point3, [H, n], second block (kB entries). The columns of omega, phi, kappa are
// those of the rotation increment (FreePoseLocal), as for every free-image cost.
template <typename Ray, int kB>
struct FreeObservationIfacePairCost {
  FreeObservationIfacePairCost(double x_corr, double y_corr, double c_px, double sigma_px, const Ray& ray)
      : x_corr(x_corr), y_corr(y_corr), c_px(c_px), inv_sigma(1.0 / sigma_px), ray(ray) {}

  template <typename T>
  bool operator()(const T* pose6, const T* point, const T* h_n, const T* second, T* residual) const {
    const Pose<T> pose = FreePoseLocal(pose6);
    T x, y;
    if (!ray(pose, point, h_n, second, T(c_px), &x, &y)) return false;
    residual[0] = (x - x_corr) * inv_sigma;
    residual[1] = (y - y_corr) * inv_sigma;
    return true;
  }

  static ceres::CostFunction* Create(double x_corr, double y_corr, double c_px, double sigma_px, const Ray& ray) {
    return new ceres::AutoDiffCostFunction<FreeObservationIfacePairCost, 2, 6, 3, 2, kB>(
        new FreeObservationIfacePairCost(x_corr, y_corr, c_px, sigma_px, ray));
  }

  double x_corr, y_corr, c_px, inv_sigma;
  Ray ray;
};

// Okamoto's constraint for non-simultaneous photography, as a weighted observation:
//   (sqrt(a_ij^2 + b_ij^2) - sqrt(a_1j^2 + b_1j^2)) / sigma,
// blocks: the reference image's wave block, then image i's (2m entries each). Analytic Jacobian.
// sigma is read through a pointer at every evaluation (the engine tightens it between solves).
class AmplitudeConstraintCost : public ceres::CostFunction {
 public:
  AmplitudeConstraintCost(int wave, int count, const double* sigma_m) : j_(wave), m_(count), sigma_m_(sigma_m) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(2 * count);
    mutable_parameter_block_sizes()->push_back(2 * count);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    // The tiny term keeps the derivative finite (zero) at a vanishing amplitude.
    double amp[2];
    for (int k = 0; k < 2; ++k) {
      const double a = parameters[k][j_], b = parameters[k][m_ + j_];
      amp[k] = std::sqrt(a * a + b * b + 1e-30);
    }
    const double inv_sigma = 1.0 / *sigma_m_;
    residuals[0] = (amp[1] - amp[0]) * inv_sigma;
    if (jacobians) {
      for (int k = 0; k < 2; ++k) {
        if (!jacobians[k]) continue;
        for (int l = 0; l < 2 * m_; ++l) jacobians[k][l] = 0.0;
        const double sign = k == 1 ? 1.0 : -1.0;
        jacobians[k][j_] = sign * inv_sigma * parameters[k][j_] / amp[k];
        jacobians[k][m_ + j_] = sign * inv_sigma * parameters[k][m_ + j_] / amp[k];
      }
    }
    return true;
  }

 private:
  int j_, m_;
  const double* sigma_m_;
};

}  // namespace cib::adjust

#endif  // CIB_ADJUST_IFACE_PAIR_COSTS_H
