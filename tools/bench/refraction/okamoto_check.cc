// Okamoto's simulated test (seed 001, Tables 2-7) adjusted with the ray models of host/adjust/refraction
// (okamoto_reference.h): check-point RMS errors per depth and photography against the paper.
//
//   build/<dir>/tools/bench/refraction/okamoto_check [runs] [seed]
//
// Each run draws new photo noise (10 um) and initial values; the figure per case is the RMS over all
// runs and the 221 check points. Wave heights per table as printed in the captions of Tables 2-7.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "okamoto_reference.h"
#include "tank_reference.h"

using namespace cib::adjust::refraction;

namespace {

struct PaperCase {
  const char* table;
  double depth_m;
  bool simultaneous;
  double long_hw_m, short_hw_m;  // captions
  double sigma_m[3];             // printed check-point sigma X, Y, Z (m)
  double sigma_um[3];            // printed picture-scale values (um)
};

// Table 3 prints sigma_Z = 0.105 m but 40.4 um at picture scale; 40.4 um x (500 m / 0.15 m) = 0.135 m.
// The picture-scale value is the consistent one (every other table agrees with its own), so the
// comparison uses 0.135 m for Table 3.
const PaperCase kCases[] = {
    {"2", 5.0, true, 1.33, 0.14, {0.032, 0.042, 0.140}, {9.6, 12.7, 43.5}},
    {"3", 10.0, true, 1.14, 0.15, {0.037, 0.046, 0.135}, {11.1, 13.8, 40.4}},
    {"4", 20.0, true, 1.00, 0.15, {0.032, 0.042, 0.140}, {9.5, 12.7, 41.9}},
    {"5", 5.0, false, 1.33, 0.14, {0.034, 0.045, 0.155}, {10.3, 13.6, 46.5}},
    {"6", 10.0, false, 1.14, 0.15, {0.037, 0.046, 0.141}, {11.2, 13.7, 42.2}},
    {"7", 20.0, false, 1.00, 0.15, {0.034, 0.045, 0.151}, {10.1, 13.5, 45.4}},
};

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::atoi(argv[1]) : 10;
  const unsigned seed = argc > 2 ? static_cast<unsigned>(std::atoi(argv[2])) : 1u;
  std::printf("runs per case: %d, seed %u, photo noise 10 um, 221 check points\n", runs, seed);
  std::printf("%-5s %5s %-17s | %-23s | %-23s | %-17s | %6s %5s %7s\n", "table", "depth", "photography",
              "ours sX sY sZ (m)", "paper sX sY sZ (m)", "ours/paper", "sigma0", "conv", "s/run");
  for (const PaperCase& pc : kCases) {
    double sum[3] = {0, 0, 0}, s0 = 0.0, secs = 0.0;
    int n = 0, converged = 0;
    for (int run = 0; run < runs; ++run) {
      OkamotoOptions o;
      o.depth_m = pc.depth_m;
      o.simultaneous = pc.simultaneous;
      o.long_height_m = pc.long_hw_m;
      o.short_height_m = pc.short_hw_m;
      o.seed = seed * 1000u + static_cast<unsigned>(run);
      const OkamotoScenario sc = MakeOkamotoScenario(o);
      const OkamotoAdjustmentResult r = AdjustOkamotoReference(sc);
      converged += r.converged;
      for (int k = 0; k < 3; ++k) sum[k] += r.check_rms_m[k] * r.check_rms_m[k] * r.check_points;
      n += r.check_points;
      s0 += r.sigma0;
      secs += r.seconds;
    }
    double rms[3];
    for (int k = 0; k < 3; ++k) rms[k] = std::sqrt(sum[k] / n);
    std::printf("%-5s %5.0f %-17s | %7.3f %7.3f %7.3f | %7.3f %7.3f %7.3f | %5.2f %5.2f %5.2f | %6.3f %2d/%-2d %7.3f\n",
                pc.table, pc.depth_m, pc.simultaneous ? "simultaneous" : "non-simultaneous", rms[0], rms[1], rms[2],
                pc.sigma_m[0], pc.sigma_m[1], pc.sigma_m[2], rms[0] / pc.sigma_m[0], rms[1] / pc.sigma_m[1],
                rms[2] / pc.sigma_m[2], s0 / runs, converged, runs, secs / runs);
  }

  // The paper's motivation: the flat-surface approximation (and no refraction at all) leave errors
  // far above the noise. Same data (through the true wave), other ray models; one case per depth.
  std::printf("\nwrong ray models, simultaneous photography, %d runs: check-point RMS (mean) in m\n", runs);
  std::printf("%5s | %-40s | %-40s | %-40s\n", "depth", "wave (Okamoto)  [s/run]", "flat surface at H  [s/run]",
              "straight rays  [s/run]");
  for (const PaperCase& pc : kCases) {
    if (!pc.simultaneous) continue;
    std::printf("%5.0f", pc.depth_m);
    for (OkamotoRayModel model : {OkamotoRayModel::kWave, OkamotoRayModel::kFlat, OkamotoRayModel::kStraight}) {
      double sum[3] = {0, 0, 0}, mean[3] = {0, 0, 0}, secs = 0.0;
      int n = 0, iterations = 0;
      for (int run = 0; run < runs; ++run) {
        OkamotoOptions o;
        o.depth_m = pc.depth_m;
        o.long_height_m = pc.long_hw_m;
        o.short_height_m = pc.short_hw_m;
        o.seed = seed * 1000u + static_cast<unsigned>(run);
        const OkamotoAdjustmentResult r = AdjustOkamotoReference(MakeOkamotoScenario(o), 0.001, model);
        secs += r.seconds;
        iterations += r.iterations;
        for (int k = 0; k < 3; ++k) {
          sum[k] += r.check_rms_m[k] * r.check_rms_m[k] * r.check_points;
          mean[k] += r.check_mean_m[k] * r.check_points;
        }
        n += r.check_points;
      }
      std::printf(" | %5.3f %5.3f %5.3f (%+6.3f) [%5.3f, %4.1f it]", std::sqrt(sum[0] / n), std::sqrt(sum[1] / n),
                  std::sqrt(sum[2] / n), mean[2] / n, secs / runs, static_cast<double>(iterations) / runs);
    }
    std::printf("\n");
  }

  // The station's own case: a circular block over a tank (tank_reference.h), 0.2 px noise.
  std::printf("\ncircular block over a tank, %d runs: check points (m), sigma0, bar radius error (mm)\n", runs);
  for (bool refract : {true, false}) {
    double s2[3] = {0, 0, 0}, mean[3] = {0, 0, 0}, s0 = 0.0, dr = 0.0;
    int n = 0;
    for (int run = 0; run < runs; ++run) {
      const TankAdjustmentResult r = AdjustTankReference(refract, seed * 1000u + static_cast<unsigned>(run));
      for (int k = 0; k < 3; ++k) {
        s2[k] += r.check_rms_m[k] * r.check_rms_m[k] * r.check_points;
        mean[k] += r.check_mean_m[k] * r.check_points;
      }
      n += r.check_points;
      s0 += r.sigma0;
      dr += std::abs(r.radius_error_m);
    }
    std::printf("%-22s RMS %6.4f %6.4f %6.4f  mean %+7.4f %+7.4f %+7.4f  sigma0 %6.3f  |dr| %6.2f\n",
                refract ? "flat refraction model" : "straight rays", std::sqrt(s2[0] / n), std::sqrt(s2[1] / n),
                std::sqrt(s2[2] / n), mean[0] / n, mean[1] / n, mean[2] / n, s0 / runs, 1e3 * dr / runs);
  }
  return 0;
}
