// Circular block over a tank through the engine (see tank_engine.h).
#include "tank_engine.h"

#include <cmath>
#include <stdexcept>

#include "adjust/adjustment.h"

namespace cib::adjust::refraction {

std::string TankProjectJson(const TankScenario& sc, bool refract) {
  nlohmann::json doc = sc.project;
  if (!refract) doc["interface"] = nullptr;
  return doc.dump();
}

TankEngineResult AdjustTankEngine(const TankScenario& sc, bool refract) {
  Adjustment adj(ParseProject(TankProjectJson(sc, refract)));
  const SolveReport rep = adj.Solve();
  TankEngineResult r;
  r.converged = rep.converged;
  r.iterations = rep.iterations;
  r.seconds = rep.seconds;
  r.observations = static_cast<int>(adj.project().observations.size());
  const bool stats = adj.statistics().valid;
  r.sigma0 = stats ? adj.statistics().sigma0 : 0.0;
  double s2[3] = {0, 0, 0}, s1[3] = {0, 0, 0}, z2 = 0.0;
  int within = 0, coords = 0;
  for (size_t k = 0; k < sc.targets.size(); ++k) {
    const TankTarget& t = sc.targets[k];  // same order as the document's points
    if (t.control) continue;
    const Eigen::Matrix3d cov = stats ? adj.PointCovariance(static_cast<int>(k)) : Eigen::Matrix3d::Zero();
    for (int c = 0; c < 3; ++c) {
      const double e = adj.point_params(static_cast<int>(k))[c] - t.xyz_m[c];
      s2[c] += e * e;
      s1[c] += e;
      const double s = std::sqrt(cov(c, c));
      if (s > 0.0) {
        z2 += (e / s) * (e / s);
        within += std::abs(e) < 3.0 * s;
        ++coords;
      }
    }
    ++r.check_points;
  }
  for (int c = 0; c < 3; ++c) {
    r.check_rms_m[c] = std::sqrt(s2[c] / r.check_points);
    r.check_mean_m[c] = s1[c] / r.check_points;
  }
  r.normalized_rms = coords ? std::sqrt(z2 / coords) : 0.0;
  r.within_3sigma = coords ? static_cast<double>(within) / coords : 0.0;
  r.radius_error_m = adj.block_params(0)[3] - kTankRadiusM;
  return r;
}

nlohmann::json RunTankSimulation(const TankSimulationOptions& o) {
  if (o.runs < 1) throw std::invalid_argument("runs: must be >= 1");
  if (!(o.noise_px > 0.0)) throw std::invalid_argument("noise: must be > 0 px");
  nlohmann::json j = {{"format", "cib-simulation/1"}, {"scenario", "tank"}, {"runs", o.runs},
                      {"seed", o.seed},             {"noise_px", o.noise_px}};
  double sec_per_it[2] = {0, 0};
  for (int model = 0; model < 2; ++model) {
    const bool refract = model == 0;
    double s2[3] = {0, 0, 0}, s1[3] = {0, 0, 0}, s0 = 0.0, z2 = 0.0, within = 0.0, dr = 0.0, secs = 0.0;
    int n = 0, converged = 0, iterations = 0, observations = 0;
    for (int run = 0; run < o.runs; ++run) {
      const TankScenario sc = MakeTankScenario(o.seed * 1000003u + static_cast<std::uint64_t>(run), o.noise_px);
      const TankEngineResult r = AdjustTankEngine(sc, refract);
      converged += r.converged;
      iterations += r.iterations;
      observations = r.observations;
      for (int c = 0; c < 3; ++c) {
        s2[c] += r.check_rms_m[c] * r.check_rms_m[c] * r.check_points;
        s1[c] += r.check_mean_m[c] * r.check_points;
      }
      n += r.check_points;
      s0 += r.sigma0;
      z2 += r.normalized_rms * r.normalized_rms;
      within += r.within_3sigma;
      dr += std::abs(r.radius_error_m);
      secs += r.seconds;
    }
    nlohmann::json sigma = nlohmann::json::array(), mean = nlohmann::json::array();
    for (int c = 0; c < 3; ++c) {
      sigma.push_back(std::sqrt(s2[c] / n));
      mean.push_back(s1[c] / n);
    }
    sec_per_it[model] = iterations > 0 ? secs / iterations : 0.0;
    j[refract ? "with_refraction" : "without_refraction"] = {
        {"check_points", {{"sigma_m", sigma}, {"mean_m", mean}, {"count", n / o.runs}}},
        {"normalized_rms", std::sqrt(z2 / o.runs)},
        {"within_3sigma", within / o.runs},
        {"sigma0_mean", s0 / o.runs},
        {"radius_error_mm", 1e3 * dr / o.runs},
        {"converged_runs", converged},
        {"observations", observations},
        {"iterations_mean", static_cast<double>(iterations) / o.runs},
        {"seconds_per_run", secs / o.runs}};
  }
  j["slowdown_per_iteration"] = sec_per_it[1] > 0.0 ? sec_per_it[0] / sec_per_it[1] : 0.0;
  return j;
}

}  // namespace cib::adjust::refraction
