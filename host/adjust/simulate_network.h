// A simulated network of station set-ups (docs/adjust.md "Set-ups"): targets on the walls of a long
// room, set-ups along it, each with two circular blocks (block II turned by 180 deg), the thesis's
// camera, Gaussian image noise; one scale distance seen from the first set-up. One set-up's tie can
// be made weak on purpose: it keeps its observations of only `weak_targets` of the targets it shares
// with the others (its views of the others become targets of its own, "T12@S3", as if their codes
// had not been read). The project starts from perturbed set-up poses and target coordinates.
#ifndef CIB_ADJUST_SIMULATE_NETWORK_H
#define CIB_ADJUST_SIMULATE_NETWORK_H

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "adjustment.h"

namespace cib::adjust {

struct NetworkScenario {
  int setups = 3;
  double spacing_m = 5.0;           // between consecutive set-ups, along X
  double room_width_m = 8.0;        // walls at Z = +-width/2
  int targets_per_wall_m = 2;       // targets per metre of wall (each wall), heights in +-1.2 m
  double max_range_m = 14.0;        // a set-up sees targets up to this horizontal distance
  int images_per_block = 24;
  double radius_m = 0.5;
  int width_px = 1280, height_px = 1024;
  double c_px = 1400.0;
  double noise_px = 0.2;            // image noise (and the observations' sigma)
  double tilt_deg = 0.3;            // omega, kappa of the non-levelled set-ups (truth)
  bool levelled = false;            // every set-up but the first declares itself levelled (tilt 0)
  int weak_setup = -1;              // >= 1: this set-up keeps only weak_targets common targets
  int weak_targets = 3;
  double perturb_position_m = 0.2;  // initial set-up poses: uniform errors up to these bounds
  double perturb_angle_deg = 2.0;
  double perturb_points_m = 0.05;   // initial target coordinates: the truth with uniform errors up to this
  uint64_t seed = 1;
  void Check() const;               // throws std::invalid_argument naming the option
};

struct NetworkTruth {
  std::vector<std::array<double, 6>> setups;  // omega, phi, kappa (rad), X0, Y0, Z0 (m)
  std::vector<std::string> point_ids;
  std::vector<std::array<double, 3>> points;
};

// The scene and one noisy measurement of it as a project (set-ups "S1".."Sn", blocks "Sk/I",
// "Sk/II", images "Sk/I-00", ...). Deterministic in scenario.seed.
Project MakeNetworkProject(const NetworkScenario& s, NetworkTruth* truth);

}  // namespace cib::adjust

#endif  // CIB_ADJUST_SIMULATE_NETWORK_H
