// Circular block over a tank (see tank_reference.h).
#include "tank_reference.h"

#include <ceres/ceres.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "refracted_ray.h"

namespace cib::adjust::refraction {
namespace {

constexpr double kC = 1400.0, kWidth = 1280.0, kHeight = 1024.0;  // px
constexpr double kRadius = 0.5;                                    // m

// Image residual of a circular block (spec eq. 31 basic model): block4 = (omega0, phi0, kappa0 rad,
// r m), alpha1 (rad); through the flat surface or straight.
struct TankObservationCost {
  PlaneSurface plane;
  bool refract;
  double x_obs, y_obs, inv_sigma;
  template <typename T>
  bool operator()(const T* block, const T* alpha, const T* point, T* residual) const {
    const Pose<T> pose = CircularPose(block[0], block[1], block[2], block[3], T(0.0), alpha[0], T(0.0), T(0.0));
    T x, y;
    if (refract) {
      if (!PlaneRay{plane}(pose, point, T(kC), &x, &y)) return false;
    } else {
      T pc[3];
      PointInCamera(pose, point, pc);
      if (!ProjectCollinear(T(kC), pc, &x, &y)) return false;
    }
    residual[0] = (x - x_obs) * inv_sigma;
    residual[1] = (y - y_obs) * inv_sigma;
    return true;
  }
};

}  // namespace

TankAdjustmentResult AdjustTankReference(bool refract, std::uint64_t seed, double noise_px) {
  const PlaneSurface plane{Eigen::Vector3d::UnitY(), -0.8, 1.333};
  const std::array<double, 4> block_true = {DegToRad(90.0), DegToRad(-120.0), 0.0, kRadius};
  std::vector<double> alpha_true;
  for (int i = 0; i < 36; ++i) alpha_true.push_back(DegToRad(10.0 * i));
  struct Target {
    std::array<double, 3> xyz;
    bool control;
  };
  std::vector<Target> targets;
  for (int a = 0; a < 72; ++a) {
    const double az = DegToRad(5.0 * a);
    for (int k = 0; k < 3; ++k) {
      const double R = 1.8 + 0.7 * k, depth = k == 0 ? 0.2 : (k == 1 ? 0.5 : 0.9);
      targets.push_back({{R * std::cos(az), plane.offset_m - depth, -R * std::sin(az)},
                         static_cast<int>(targets.size()) % 9 == 0});
    }
  }

  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  // Initial values: the truth perturbed (0.5 deg, 5 mm; targets 2 cm).
  std::array<double, 4> block = block_true;
  for (int k = 0; k < 3; ++k) block[k] += DegToRad(0.5) * gauss(rng);
  block[3] += 0.005 * gauss(rng);
  std::vector<std::array<double, 1>> alpha(36);
  for (int i = 0; i < 36; ++i) alpha[i][0] = alpha_true[i] + (i == 0 ? 0.0 : DegToRad(0.5) * gauss(rng));
  std::vector<std::array<double, 3>> points(targets.size());
  for (size_t p = 0; p < targets.size(); ++p)
    for (int k = 0; k < 3; ++k) points[p][k] = targets[p].xyz[k] + (targets[p].control ? 0.0 : 0.02 * gauss(rng));

  ceres::Problem problem;
  TankAdjustmentResult r;
  const double sigma = noise_px > 0.0 ? noise_px : 1.0;
  for (int i = 0; i < 36; ++i) {
    const Pose<double> pose = CircularPose(block_true[0], block_true[1], block_true[2], block_true[3], 0.0,
                                           alpha_true[i], 0.0, 0.0);
    for (size_t p = 0; p < targets.size(); ++p) {
      // The true image point always comes through the water surface.
      double x, y;
      RefractionStatus st;
      if (!ProjectThroughPlane(pose, targets[p].xyz.data(), plane.offset_m, plane.n, plane.normal, kC, &x, &y, &st))
        continue;
      if (std::abs(x) > kWidth / 2 - 10 || std::abs(y) > kHeight / 2 - 10) continue;  // outside the frame
      x += noise_px * gauss(rng);
      y += noise_px * gauss(rng);
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TankObservationCost, 2, 4, 1, 3>(
                                   new TankObservationCost{plane, refract, x, y, 1.0 / sigma}),
                               nullptr, block.data(), alpha[i].data(), points[p].data());
      ++r.observations;
    }
  }
  problem.SetParameterBlockConstant(alpha[0].data());  // datum: alpha of the first image
  for (size_t p = 0; p < targets.size(); ++p)
    if (targets[p].control && problem.HasParameterBlock(points[p].data()))
      problem.SetParameterBlockConstant(points[p].data());

  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_SCHUR;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  const int redundancy = summary.num_residuals_reduced - summary.num_effective_parameters_reduced;
  r.sigma0 = redundancy > 0 ? std::sqrt(2.0 * summary.final_cost / redundancy) : 0.0;
  double s2[3] = {0, 0, 0}, s1[3] = {0, 0, 0};
  for (size_t p = 0; p < targets.size(); ++p) {
    if (targets[p].control || !problem.HasParameterBlock(points[p].data())) continue;
    for (int k = 0; k < 3; ++k) {
      const double e = points[p][k] - targets[p].xyz[k];
      s2[k] += e * e;
      s1[k] += e;
    }
    ++r.check_points;
  }
  for (int k = 0; k < 3; ++k) {
    r.check_rms_m[k] = std::sqrt(s2[k] / r.check_points);
    r.check_mean_m[k] = s1[k] / r.check_points;
  }
  r.radius_error_m = block[3] - kRadius;
  return r;
}

}  // namespace cib::adjust::refraction
