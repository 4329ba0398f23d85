#include "render/default_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "render/coded_marker.h"

namespace cib::render {

Scene DefaultScene() {
  Scene s;
  s.name = "experiment1";
  auto& cam = s.camera;
  cam.width = 1280, cam.height = 1024;
  cam.c = 1400.0;
  cam.cx = 641.3, cam.cy = 510.2;
  cam.k1 = -2.5e-8, cam.k2 = 1.0e-14, cam.p1 = 1.0e-7, cam.p2 = -0.8e-7;

  BlockPlan b1;
  b1.id = "I";
  b1.omega_deg = 0.4, b1.phi_deg = -0.7, b1.kappa_deg = 0.3, b1.radius_m = 0.483, b1.height_m = 0.0;
  b1.stops = 30, b1.start_deg = 0, b1.step_deg = 12, b1.alpha_jitter_deg = 0.01;
  b1.nominal = {0, 0, 0, 0.48};
  BlockPlan b2 = b1;
  b2.id = "II";
  b2.omega_deg = -0.5, b2.phi_deg = 180.6, b2.kappa_deg = -0.2, b2.radius_m = 0.487, b2.height_m = 0.003;
  b2.nominal = {0, 180, 0, 0.49};
  s.blocks = {b1, b2};

  std::mt19937 rng(20050101);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const std::vector<int>& codes = UsableCodes();
  size_t next_code = 0;
  constexpr int kPoles = 15;
  constexpr int kTargets = 43;
  int made = 0;
  for (int j = 0; j < kPoles; ++j) {
    const int n = j < kTargets - 2 * kPoles ? 3 : 2;  // 13 poles with 3 targets, 2 with 2
    // Distances evenly spread over 2..22 m; azimuths by the golden angle so every sector has
    // near and far poles.
    const double d = 2.0 + 20.0 * (j + 0.5) / kPoles;
    const double az = std::fmod(40.0 + j * 137.508, 360.0) * adjust::kPi / 180.0;
    const double pole_x = d * std::cos(az), pole_z = -d * std::sin(az);
    const double pole_r = 0.02 + 0.002 * d;
    const double board_d = d - pole_r - 0.01;  // boards in front of the pole, facing the centre
    std::vector<double> diam(n);
    double board_max = 0;
    for (int k = 0; k < n; ++k) {
      diam[k] = board_d * (14.0 + 10.0 * uni(rng)) / cam.c;
      board_max = std::max(board_max, diam[k] / kCircleCells * kBoardCells);
    }
    const double spacing = std::max(1.25 * board_max, 0.12 * d);
    const double lo = -1.45 + 0.5 * board_max + 0.5 * (n - 1) * spacing;
    const double hi = 0.18 * d - 0.5 * (n - 1) * spacing;
    const double centre = std::clamp(-0.1 * d + 0.2 * d * uni(rng), lo, std::max(lo, hi));
    double top = -1.0;
    for (int k = 0; k < n; ++k) {
      Target t;
      char id[16];
      std::snprintf(id, sizeof id, "P%02d", ++made);
      t.id = id;
      t.kind = TargetKind::kCoded;
      t.code = codes[next_code++];
      t.center[0] = board_d * std::cos(az);
      t.center[1] = centre + (k - 0.5 * (n - 1)) * spacing;
      t.center[2] = -board_d * std::sin(az);
      t.normal[0] = -std::cos(az), t.normal[1] = 0, t.normal[2] = std::sin(az);
      t.diameter_m = diam[k];
      top = std::max(top, t.center[1] + 0.5 * board_max);
      s.field.targets.push_back(t);
    }
    s.poles.push_back({pole_x, pole_z, pole_r, -1.5, top + 0.3});
  }
  // Scale bar: horizontal, 6 m from the centre, perpendicular to the line of sight, on a tripod.
  const double az = 95.0 * adjust::kPi / 180.0, d = 6.0, half = 0.5 * 1.9987;
  const double ux = std::cos(az), uz = -std::sin(az);  // radial direction
  const double tx = -uz, tz = ux;                      // along the bar
  for (int k = 0; k < 2; ++k) {
    Target t;
    t.id = k == 0 ? "SB1" : "SB2";
    t.kind = TargetKind::kCoded;
    t.code = codes[next_code++];
    const double sgn = k == 0 ? -1.0 : 1.0;
    t.center[0] = d * ux + sgn * half * tx;
    t.center[1] = -0.2;
    t.center[2] = d * uz + sgn * half * tz;
    t.normal[0] = -ux, t.normal[1] = 0, t.normal[2] = -uz;
    t.diameter_m = d * 18.0 / cam.c;
    s.field.targets.push_back(t);
  }
  s.poles.push_back({d * ux, d * uz, 0.02, -1.5, -0.35});  // the scale bar's tripod
  s.field.distances.push_back({"SB1", "SB2", 1.9987, 0.0001});
  CheckScene(s);
  return s;
}

}  // namespace cib::render
