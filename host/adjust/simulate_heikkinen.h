// The simulation of thesis Chapter 4 ("heikkinen" scenario): 200 random points 2-15 m from the
// centre, a 1280 x 1024 px camera with c = 1400 px, two co-centric circular blocks of 30 images on
// r = 0.5 m (block I omega = phi = kappa = 0, block II phi = 180 deg, optical axis tangential),
// one 2 m scale distance, Gaussian image noise; Monte-Carlo over the noise.
#ifndef CIB_ADJUST_SIMULATE_HEIKKINEN_H
#define CIB_ADJUST_SIMULATE_HEIKKINEN_H

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "adjustment.h"

namespace cib::adjust {

struct HeikkinenScenario {
  int points = 200;                // tie points (the 2 scale-bar points come on top)
  double min_distance_m = 2.0;     // from the centre, horizontal
  double max_distance_m = 15.0;
  double point_spread_m = 6.5;     // sigma of the normal distribution of X and Z (mean distance ~8 m)
  int width_px = 1280, height_px = 1024;
  double c_px = 1400.0;
  double radius_m = 0.5;
  int images_per_block = 30;
  int blocks = 2;                  // 1 or 2 (block II: phi = 180 deg)
  double noise_px = 0.2;           // sigma of the Gaussian image noise
  int runs = 100;
  uint64_t seed = 1;
  double scale_length_m = 2.0;     // the scale distance of eq. (32)
  double scale_distance_m = 5.0;   // horizontal distance of the scale bar's midpoint from the centre
  double scale_azimuth_deg = 0.0;  // azimuth of that midpoint, measured like alpha (from +X towards -Z)
  double scale_sigma_m = 1e-4;     // its sigma (0: hard constraint)
  RotationOrder order = RotationOrder::kBlockThenImage;
  BlockModel model = BlockModel::kBasic;
  double alpha_prior_deg = 0.0;    // > 0: alpha priors with this sigma, initial alphas perturbed by it
  // Initial values (thesis 4.5): uniform errors up to these bounds; 0 = start at the truth.
  double perturb_angles_deg = 0.0;  // omega0, phi0, kappa0 of every block and every alpha
  double perturb_radius_m = 0.0;
  double perturb_points_m = 0.0;
  // Gross errors for data snooping: this fraction of image points gets an error of
  // gross_min..gross_max sigma (random direction).
  double gross_fraction = 0.0;
  double gross_min_sigma = 8.0, gross_max_sigma = 20.0;
  bool snoop = false;
  bool staged_fallback = true;
  void Check() const;  // throws std::invalid_argument naming the option
};

// Ground truth of one generated scene.
struct HeikkinenTruth {
  std::vector<std::array<double, 4>> blocks;          // omega0, phi0, kappa0 (rad), r (m)
  std::vector<std::vector<double>> alpha_rad;          // per block, per image
  std::vector<std::array<double, 3>> points;           // tie points, then the two scale points
  std::vector<std::string> point_ids;
  std::vector<bool> gross;                              // per observation: has a gross error
};

// The fixed scene (points, blocks) for a scenario; deterministic in scenario.seed.
HeikkinenTruth MakeHeikkinenScene(const HeikkinenScenario& s);
// One noisy measurement of the scene as a project (initial values per the perturbation options).
Project MakeHeikkinenProject(const HeikkinenScenario& s, const HeikkinenTruth& truth, std::mt19937_64& rng,
                             HeikkinenTruth* with_gross);

// Monte-Carlo summary (the numbers of thesis Tables 1 and 2 and Fig. 7).
struct BlockSpread {
  std::string id;
  double omega_deg = 0, phi_deg = 0, kappa_deg = 0, radius_mm = 0, alpha_mean_deg = 0;
};
struct HeikkinenSummary {
  HeikkinenScenario scenario;
  int runs_done = 0, converged = 0, right_minimum = 0, staged = 0;
  std::vector<BlockSpread> spread;   // std about the truth over the runs
  std::vector<BlockSpread> formal;   // formal precision at the truth (sigma = noise)
  double sigma0_mean = 0.0;
  int observations = 0, unknowns = 0;  // image points and unknowns of one run
  struct Bin { double from = 0, to = 0, std_mean_m = 0, formal_mean_m = 0; int n = 0; };
  std::vector<Bin> points_by_distance;
  double fit_c0 = 0, fit_c1 = 0, fit_c2 = 0;  // point std (m) = c0 + c1 d + c2 d^2 (Fig. 7)
  double seconds_per_run = 0.0;
  // Data snooping.
  long gross_total = 0, gross_rejected = 0, good_total = 0, good_rejected = 0;
};

HeikkinenSummary RunHeikkinen(const HeikkinenScenario& s, bool quiet = true);
std::string SummaryText(const HeikkinenSummary& summary);
std::string SummaryJson(const HeikkinenSummary& summary);

}  // namespace cib::adjust

#endif
