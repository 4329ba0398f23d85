// Circular block over a tank (see tank_reference.h).
#include "tank_reference.h"

#include <ceres/ceres.h>

#include <array>
#include <cmath>
#include <map>
#include <string>

#include "refracted_ray.h"
#include "tank_scenario.h"

namespace cib::adjust::refraction {
namespace {

constexpr double kC = kTankCameraPx;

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
  const TankScenario sc = MakeTankScenario(seed, noise_px);
  const nlohmann::json& doc = sc.project;
  const PlaneSurface& plane = sc.surface;
  const nlohmann::json& jb = doc["blocks"][0];
  std::array<double, 4> block = {DegToRad(jb["omega"].get<double>()), DegToRad(jb["phi"].get<double>()),
                                 DegToRad(jb["kappa"].get<double>()), jb["radius"].get<double>()};
  std::map<std::string, std::array<double, 1>> alpha;
  for (const auto& im : jb["images"]) alpha[im["id"]] = {DegToRad(im["alpha"].get<double>())};
  std::map<std::string, std::array<double, 3>> points;
  for (const auto& p : doc["points"]) points[p["id"]] = {p["X"], p["Y"], p["Z"]};
  const double cx = doc["camera"]["cx"], cy = doc["camera"]["cy"], sigma = doc["sigma_px"];

  ceres::Problem problem;
  TankAdjustmentResult r;
  for (const auto& ob : doc["observations"]) {
    const double x = ob["u"].get<double>() - cx, y = cy - ob["v"].get<double>();
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TankObservationCost, 2, 4, 1, 3>(
                                 new TankObservationCost{plane, refract, x, y, 1.0 / sigma}),
                             nullptr, block.data(), alpha[ob["image"]].data(), points[ob["point"]].data());
    ++r.observations;
  }
  problem.SetParameterBlockConstant(alpha.begin()->second.data());  // datum: alpha of the first image (T-00)
  for (const TankTarget& t : sc.targets)
    if (t.control && problem.HasParameterBlock(points[t.id].data())) problem.SetParameterBlockConstant(points[t.id].data());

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
  for (const TankTarget& t : sc.targets) {
    if (t.control || !problem.HasParameterBlock(points[t.id].data())) continue;
    for (int k = 0; k < 3; ++k) {
      const double e = points[t.id][k] - t.xyz_m[k];
      s2[k] += e * e;
      s1[k] += e;
    }
    ++r.check_points;
  }
  for (int k = 0; k < 3; ++k) {
    r.check_rms_m[k] = std::sqrt(s2[k] / r.check_points);
    r.check_mean_m[k] = s1[k] / r.check_points;
  }
  r.radius_error_m = block[3] - kTankRadiusM;
  return r;
}

}  // namespace cib::adjust::refraction
