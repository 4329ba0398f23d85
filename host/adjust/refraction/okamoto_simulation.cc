// cib-simulation/1 summary of Monte-Carlo runs of Okamoto's test.
#include "okamoto_simulation.h"

#include <cmath>
#include <stdexcept>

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

  double sum2[3] = {0, 0, 0}, sigma0 = 0.0, seconds = 0.0;
  int n = 0, converged = 0;
  OkamotoOptions o;
  o.depth_m = s.depth_m;
  o.simultaneous = s.simultaneous;
  if (s.heights_from_captions && paper) o.long_height_m = paper->long_hw_m, o.short_height_m = paper->short_hw_m;
  for (int run = 0; run < s.runs; ++run) {
    o.seed = s.seed * 1000003u + static_cast<std::uint64_t>(run);
    const OkamotoAdjustmentResult r = AdjustOkamotoReference(MakeOkamotoScenario(o));
    converged += r.converged;
    for (int k = 0; k < 3; ++k) sum2[k] += r.check_rms_m[k] * r.check_rms_m[k] * r.check_points;
    n += r.check_points;
    sigma0 += r.sigma0;
    seconds += r.seconds;
  }
  nlohmann::json sigma_m = nlohmann::json::array(), sigma_um = nlohmann::json::array();
  for (int k = 0; k < 3; ++k) {
    const double v = std::sqrt(sum2[k] / n);
    sigma_m.push_back(v);
    sigma_um.push_back(v * kPictureScale * 1e6);
  }
  nlohmann::json j = {{"format", "cib-simulation/1"},
                      {"scenario", "okamoto"},
                      {"runs", s.runs},
                      {"seed", s.seed},
                      {"noise_px", o.noise_um / kOkamotoPixelUm},
                      {"depth_m", s.depth_m},
                      {"photography", s.simultaneous ? "simultaneous" : "non-simultaneous"},
                      {"check_points", {{"sigma_m", sigma_m}, {"sigma_um", sigma_um}}},
                      {"sigma0_mean", sigma0 / s.runs},
                      {"converged_runs", converged},
                      {"seconds_per_run", seconds / s.runs},
                      {"wave_heights_m", {o.long_height_m, o.short_height_m}}};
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
