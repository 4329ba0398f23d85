// cib-simulation/1 summary of Monte-Carlo runs of Okamoto's test.
#include "okamoto_simulation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "interface_io.h"
#include "okamoto_engine.h"
#include "okamoto_reference.h"

namespace cib::adjust::refraction {
namespace {

struct PaperTable {
  const char* table;
  double depth_m;
  bool simultaneous;
  double long_hw_m, short_hw_m;  // captions
  double sigma_m[3];
};

// Tables 2-7 (check points, object scale); Table 3's sigma_Z from its picture-scale value (see
// docs/refraction.md).
const PaperTable kTables[] = {
    {"2", 5.0, true, 1.33, 0.14, {0.032, 0.042, 0.140}},  {"3", 10.0, true, 1.14, 0.15, {0.037, 0.046, 0.135}},
    {"4", 20.0, true, 1.00, 0.15, {0.032, 0.042, 0.140}}, {"5", 5.0, false, 1.33, 0.14, {0.034, 0.045, 0.155}},
    {"6", 10.0, false, 1.14, 0.15, {0.037, 0.046, 0.141}}, {"7", 20.0, false, 1.00, 0.15, {0.034, 0.045, 0.151}},
};

constexpr double kPictureScale = 0.15 / 500.0;  // f / (H + h)

}  // namespace

nlohmann::json RunOkamotoSimulation(const OkamotoSimulationOptions& s) {
  if (!(s.depth_m > 0.0) || !(s.depth_m < 100.0)) throw std::invalid_argument("depth: must be in (0, 100) m");
  if (s.runs < 1) throw std::invalid_argument("runs: must be >= 1");
  const PaperTable* paper = nullptr;
  for (const PaperTable& t : kTables)
    if (t.depth_m == s.depth_m && t.simultaneous == s.simultaneous) paper = &t;

  // Per ray model / adjustment: the engine through the wave (the result), the reference adjustment
  // of the same data (a cross-check), and the engine with straight rays (the slowdown's baseline).
  struct Sum {
    double sum2[3] = {0, 0, 0}, sigma0 = 0.0, seconds = 0.0;
    int n = 0, converged = 0, iterations = 0;
    void Add(const OkamotoAdjustmentResult& r) {
      converged += r.converged;
      for (int k = 0; k < 3; ++k) sum2[k] += r.check_rms_m[k] * r.check_rms_m[k] * r.check_points;
      n += r.check_points;
      sigma0 += r.sigma0;
      seconds += r.seconds;
      iterations += r.iterations;
    }
    nlohmann::json Sigma() const {
      nlohmann::json v = nlohmann::json::array();
      for (int k = 0; k < 3; ++k) v.push_back(n ? std::sqrt(sum2[k] / n) : 0.0);
      return v;
    }
  } engine, reference, straight;
  double max_point_diff = 0.0, max_amplitude_gap = 0.0;
  // The reference has no continuation for a (nearly) hard amplitude constraint (the engine solves at
  // 1 mm first): below 1 mm it is left out of non-simultaneous runs.
  const bool with_reference = s.with_reference && (s.simultaneous || s.amplitude_sigma_m >= kSoftAmplitudeSigma);
  OkamotoOptions o;
  o.depth_m = s.depth_m;
  o.simultaneous = s.simultaneous;
  if (s.heights_from_captions && paper) o.long_height_m = paper->long_hw_m, o.short_height_m = paper->short_hw_m;
  for (int run = 0; run < s.runs; ++run) {
    o.seed = s.seed * 1000003u + static_cast<std::uint64_t>(run);
    const OkamotoScenario sc = MakeOkamotoScenario(o);
    const OkamotoAdjustmentResult e = AdjustOkamotoEngine(sc, OkamotoRayModel::kWave, s.amplitude_sigma_m);
    engine.Add(e);
    for (int j = 0; j < 2; ++j)
      max_amplitude_gap = std::max(max_amplitude_gap, std::abs(std::hypot(e.ab_estimate[0][j], e.ab_estimate[0][2 + j]) -
                                                               std::hypot(e.ab_estimate[1][j], e.ab_estimate[1][2 + j])));
    if (with_reference) {
      const OkamotoAdjustmentResult r = AdjustOkamotoReference(sc, s.amplitude_sigma_m);
      reference.Add(r);
      for (size_t k = 0; k < r.points_m.size() && k < e.points_m.size(); ++k)
        max_point_diff = std::max(max_point_diff, std::abs(r.points_m[k] - e.points_m[k]));
    }
    if (s.with_straight) straight.Add(AdjustOkamotoEngine(sc, OkamotoRayModel::kStraight));
  }
  const nlohmann::json sigma_m = engine.Sigma();
  nlohmann::json sigma_um = nlohmann::json::array();
  for (int k = 0; k < 3; ++k) sigma_um.push_back(sigma_m[k].get<double>() * kPictureScale * 1e6);
  nlohmann::json j = {{"format", "cib-simulation/1"},
                      {"scenario", "okamoto"},
                      {"adjustment", "engine"},
                      {"runs", s.runs},
                      {"seed", s.seed},
                      {"noise_px", o.noise_um / kOkamotoPixelUm},
                      {"depth_m", s.depth_m},
                      {"photography", s.simultaneous ? "simultaneous" : "non-simultaneous"},
                      {"check_points", {{"sigma_m", sigma_m}, {"sigma_um", sigma_um}}},
                      {"sigma0_mean", engine.sigma0 / s.runs},
                      {"converged_runs", engine.converged},
                      {"iterations_mean", static_cast<double>(engine.iterations) / s.runs},
                      {"seconds_per_run", engine.seconds / s.runs},
                      {"wave_heights_m", {o.long_height_m, o.short_height_m}}};
  if (!s.simultaneous) {
    j["amplitude_sigma_m"] = s.amplitude_sigma_m;
    j["max_amplitude_difference_m"] = max_amplitude_gap;  // |A_Lj - A_Rj| after the adjustment, worst run
  }
  if (with_reference)
    j["reference"] = {{"check_points", {{"sigma_m", reference.Sigma()}}},
                      {"sigma0_mean", reference.sigma0 / s.runs},
                      {"converged_runs", reference.converged},
                      {"seconds_per_run", reference.seconds / s.runs},
                      {"max_point_difference_m", max_point_diff}};
  if (s.with_straight && straight.iterations > 0 && engine.iterations > 0)
    j["straight_rays"] = {{"check_points", {{"sigma_m", straight.Sigma()}}},
                          {"seconds_per_run", straight.seconds / s.runs},
                          {"iterations_mean", static_cast<double>(straight.iterations) / s.runs},
                          {"slowdown_per_iteration", (engine.seconds / engine.iterations) /
                                                         (straight.seconds / straight.iterations)}};
  if (paper) {
    nlohmann::json ratio = nlohmann::json::array();
    for (int k = 0; k < 3; ++k) ratio.push_back(sigma_m[k].get<double>() / paper->sigma_m[k]);
    j["paper"] = {{"table", paper->table},
                  {"sigma_m", {paper->sigma_m[0], paper->sigma_m[1], paper->sigma_m[2]}},
                  {"ratio", ratio}};
  }
  return j;
}

}  // namespace cib::adjust::refraction
