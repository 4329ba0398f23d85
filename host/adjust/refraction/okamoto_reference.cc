// Reference bundle adjustment of the Okamoto stereopair (see okamoto_reference.h).
#include "okamoto_reference.h"

#include <ceres/ceres.h>

#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <vector>

#include "interface_io.h"
#include "refracted_ray.h"

namespace cib::adjust::refraction {
namespace {

constexpr int kWaves = 2;  // Okamoto's superposed wave: a long and a short harmonic

// Image residual through the wave: pose6 (omega, phi, kappa rad; X0, Y0, Z0 m), point (m),
// h_n = [H, n] (held constant), ab = [a_1..a_m, b_1..b_m] (m). Whitened by sigma (px).
struct WaveObservationCost {
  WaveRay ray;
  double x_obs, y_obs, c_px, inv_sigma;
  template <typename T>
  bool operator()(const T* pose6, const T* point, const T* h_n, const T* ab, T* residual) const {
    const Pose<T> pose = FreePose(pose6[0], pose6[1], pose6[2], pose6[3], pose6[4], pose6[5]);
    T x, y;
    if (!ray(pose, point, h_n, ab, T(c_px), &x, &y)) return false;
    residual[0] = (x - x_obs) * inv_sigma;
    residual[1] = (y - y_obs) * inv_sigma;
    return true;
  }
};

// The same observation through a flat surface at H, or along a straight line (the wrong models).
struct SimpleObservationCost {
  PlaneSurface plane;
  bool refract;
  double x_obs, y_obs, c_px, inv_sigma;
  template <typename T>
  bool operator()(const T* pose6, const T* point, T* residual) const {
    const Pose<T> pose = FreePose(pose6[0], pose6[1], pose6[2], pose6[3], pose6[4], pose6[5]);
    T x, y;
    if (refract) {
      if (!PlaneRay{plane}(pose, point, T(c_px), &x, &y)) return false;
    } else {
      T pc[3];
      PointInCamera(pose, point, pc);
      if (!ProjectCollinear(T(c_px), pc, &x, &y)) return false;
    }
    residual[0] = (x - x_obs) * inv_sigma;
    residual[1] = (y - y_obs) * inv_sigma;
    return true;
  }
};

// Okamoto's constraint for non-simultaneous photography: the amplitudes of harmonic j are equal in
// both photographs (the waves propagate with their form unchanged), as a weighted observation.
struct AmplitudeConstraintCost {
  int j, count;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* ab1, const T* ab2, T* residual) const {
    using std::sqrt;
    const T A1 = sqrt(ab1[j] * ab1[j] + ab1[count + j] * ab1[count + j]);
    const T A2 = sqrt(ab2[j] * ab2[j] + ab2[count + j] * ab2[count + j]);
    residual[0] = (A1 - A2) * inv_sigma;
    return true;
  }
};

}  // namespace

OkamotoAdjustmentResult AdjustOkamotoReference(const OkamotoScenario& sc, double amplitude_sigma_m,
                                               OkamotoRayModel model) {
  const auto t0 = std::chrono::steady_clock::now();
  const nlohmann::json& doc = sc.project;
  const InterfaceModel iface = ParseInterface(doc["interface"]);
  const int m = iface.wave.count;
  if (m != kWaves) throw std::invalid_argument("interface.waves: the reference adjustment expects 2 harmonics");
  const double cx = doc["camera"]["cx"], cy = doc["camera"]["cy"], c = doc["camera"]["c"];
  const double sigma_px = doc["sigma_px"];

  ceres::Problem problem;
  std::map<std::string, std::array<double, 6>> poses;
  for (const auto& im : doc["blocks"][0]["images"]) {
    poses[im["id"]] = {DegToRad(im["omega"].get<double>()), DegToRad(im["phi"].get<double>()),
                       DegToRad(im["kappa"].get<double>()), im["X0"], im["Y0"], im["Z0"]};
  }
  std::map<std::string, std::array<double, 3>> points;
  std::map<std::string, bool> control;
  for (const auto& p : doc["points"]) {
    points[p["id"]] = {p["X"], p["Y"], p["Z"]};
    control[p["id"]] = p.contains("sigma");
  }
  std::array<double, 2> h_n = {iface.wave.offset_m, iface.wave.n};
  // Wave coefficient blocks: one common block, or one per image (both start at the listed values).
  const std::vector<double> ab0 = InterfaceWaveBlock(iface);
  std::map<std::string, std::vector<double>> ab;
  for (const auto& [id, pose] : poses) ab[iface.per_image ? id : std::string("common")] = ab0;

  for (const auto& ob : doc["observations"]) {
    const std::string image = ob["image"], point = ob["point"];
    if (model != OkamotoRayModel::kWave) {
      const PlaneSurface plane{iface.wave.normal, iface.wave.offset_m, iface.wave.n};
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SimpleObservationCost, 2, 6, 3>(new SimpleObservationCost{
                                   plane, model == OkamotoRayModel::kFlat, ob["u"].get<double>() - cx,
                                   cy - ob["v"].get<double>(), c, 1.0 / sigma_px}),
                               nullptr, poses[image].data(), points[point].data());
      continue;
    }
    auto* cost = new ceres::AutoDiffCostFunction<WaveObservationCost, 2, 6, 3, 2, 2 * kWaves>(new WaveObservationCost{
        WaveRay{iface.wave, {}}, ob["u"].get<double>() - cx, cy - ob["v"].get<double>(), c, 1.0 / sigma_px});
    std::vector<double>& block = ab[iface.per_image ? image : std::string("common")];
    problem.AddResidualBlock(cost, nullptr, {poses[image].data(), points[point].data(), h_n.data(), block.data()});
  }
  if (model == OkamotoRayModel::kWave) problem.SetParameterBlockConstant(h_n.data());
  for (auto& [id, xyz] : points)
    if (control[id]) problem.SetParameterBlockConstant(xyz.data());
  if (model == OkamotoRayModel::kWave && iface.per_image && ab.size() == 2) {
    auto first = ab.begin(), second = std::next(ab.begin());
    for (int j = 0; j < m; ++j) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<AmplitudeConstraintCost, 1, 2 * kWaves, 2 * kWaves>(
                                   new AmplitudeConstraintCost{j, m, 1.0 / amplitude_sigma_m}),
                               nullptr, first->second.data(), second->second.data());
    }
  }

  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_SCHUR;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  OkamotoAdjustmentResult r;
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.iterations = static_cast<int>(summary.iterations.size()) - 1;
  const int redundancy = summary.num_residuals_reduced - summary.num_effective_parameters_reduced;
  r.sigma0 = redundancy > 0 ? std::sqrt(2.0 * summary.final_cost / redundancy) : 0.0;
  double sum[3] = {0, 0, 0}, sum1[3] = {0, 0, 0};
  for (const OkamotoPointTruth& t : sc.points) {
    if (t.control) continue;
    const auto& e = points[t.id];
    for (int k = 0; k < 3; ++k) sum[k] += (e[k] - t.xyz_m[k]) * (e[k] - t.xyz_m[k]), sum1[k] += e[k] - t.xyz_m[k];
    ++r.check_points;
  }
  for (int k = 0; k < 3; ++k) {
    r.check_rms_m[k] = r.check_points ? std::sqrt(sum[k] / r.check_points) : 0.0;
    r.check_mean_m[k] = r.check_points ? sum1[k] / r.check_points : 0.0;
  }
  for (const auto& jp : doc["points"])
    for (int k = 0; k < 3; ++k) r.points_m.push_back(points[jp["id"]][k]);
  int i = 0;
  for (const auto& [id, block] : ab) {
    for (int k = 0; k < 2 * m; ++k) r.ab_estimate[i][k] = block[k];
    if (++i == 2) break;
  }
  if (i == 1)
    for (int k = 0; k < 2 * m; ++k) r.ab_estimate[1][k] = r.ab_estimate[0][k];
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace cib::adjust::refraction
