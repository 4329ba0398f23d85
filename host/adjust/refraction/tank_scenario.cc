// Circular block over a tank (see tank_scenario.h).
#include "tank_scenario.h"

#include <cmath>
#include <cstdio>
#include <random>

#include "adjust/camera_model.h"
#include "interface_io.h"
#include "refraction_jet.h"

namespace cib::adjust::refraction {

TankScenario MakeTankScenario(std::uint64_t seed, double noise_px) {
  TankScenario sc;
  sc.noise_px = noise_px;
  sc.surface = PlaneSurface{Eigen::Vector3d::UnitY(), -0.8, 1.333};
  sc.block_true = {DegToRad(90.0), DegToRad(-120.0), 0.0, kTankRadiusM};
  for (int i = 0; i < 36; ++i) sc.alpha_true_rad.push_back(DegToRad(10.0 * i));
  for (int a = 0; a < 72; ++a) {
    const double az = DegToRad(5.0 * a);
    for (int k = 0; k < 3; ++k) {
      const double R = 1.8 + 0.7 * k, depth = k == 0 ? 0.2 : (k == 1 ? 0.5 : 0.9);
      const bool control = static_cast<int>(sc.targets.size()) % 9 == 0;
      char id[16];
      std::snprintf(id, sizeof id, "%s%03d", control ? "C" : "K", static_cast<int>(sc.targets.size()));
      sc.targets.push_back({id, {R * std::cos(az), sc.surface.offset_m - depth, -R * std::sin(az)}, control});
    }
  }
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  // Initial values: the truth perturbed (0.5 deg, 5 mm; targets 2 cm).
  std::array<double, 4> block = sc.block_true;
  for (int k = 0; k < 3; ++k) block[k] += DegToRad(0.5) * gauss(rng);
  block[3] += 0.005 * gauss(rng);
  std::vector<double> alpha(36);
  for (int i = 0; i < 36; ++i) alpha[i] = sc.alpha_true_rad[i] + (i == 0 ? 0.0 : DegToRad(0.5) * gauss(rng));
  std::vector<std::array<double, 3>> start(sc.targets.size());
  for (size_t p = 0; p < sc.targets.size(); ++p)
    for (int k = 0; k < 3; ++k) start[p][k] = sc.targets[p].xyz_m[k] + (sc.targets[p].control ? 0.0 : 0.02 * gauss(rng));

  const double cx = (kTankWidthPx - 1.0) / 2.0, cy = (kTankHeightPx - 1.0) / 2.0;
  nlohmann::json doc;
  doc["format"] = "cib-project/1";
  doc["camera"] = {{"width", kTankWidthPx}, {"height", kTankHeightPx}, {"c", kTankCameraPx}, {"cx", cx}, {"cy", cy},
                   {"a", 1.0}, {"b", 0.0}, {"k1", 0.0}, {"k2", 0.0}, {"k3", 0.0}, {"p1", 0.0}, {"p2", 0.0}};
  doc["model"] = "basic";
  doc["sigma_px"] = noise_px > 0.0 ? noise_px : 1.0;
  nlohmann::json images = nlohmann::json::array();
  char id[16];
  for (int i = 0; i < 36; ++i) {
    std::snprintf(id, sizeof id, "T-%02d", i);
    images.push_back({{"id", id}, {"alpha", RadToDeg(alpha[i])}});
  }
  doc["blocks"] = nlohmann::json::array({{{"id", "T"}, {"type", "circular"}, {"omega", RadToDeg(block[0])},
                                          {"phi", RadToDeg(block[1])}, {"kappa", RadToDeg(block[2])},
                                          {"radius", block[3]}, {"height", 0.0}, {"images", images}}});
  doc["points"] = nlohmann::json::array();
  for (size_t p = 0; p < sc.targets.size(); ++p) {
    nlohmann::json jp = {{"id", sc.targets[p].id}, {"X", start[p][0]}, {"Y", start[p][1]}, {"Z", start[p][2]},
                         {"medium", "water"}};
    if (sc.targets[p].control) jp["sigma"] = {0.0, 0.0, 0.0};
    doc["points"].push_back(jp);
  }
  doc["observations"] = nlohmann::json::array();
  const PlaneSurface& plane = sc.surface;
  for (int i = 0; i < 36; ++i) {
    const Pose<double> pose = CircularPose(sc.block_true[0], sc.block_true[1], sc.block_true[2], sc.block_true[3], 0.0,
                                           sc.alpha_true_rad[i], 0.0, 0.0);
    std::snprintf(id, sizeof id, "T-%02d", i);
    for (size_t p = 0; p < sc.targets.size(); ++p) {
      // The true image point always comes through the water surface.
      double x, y;
      RefractionStatus st;
      if (!ProjectThroughPlane(pose, sc.targets[p].xyz_m.data(), plane.offset_m, plane.n, plane.normal, kTankCameraPx,
                               &x, &y, &st))
        continue;
      if (std::abs(x) > kTankWidthPx / 2 - 10 || std::abs(y) > kTankHeightPx / 2 - 10) continue;  // outside the frame
      x += noise_px * gauss(rng);
      y += noise_px * gauss(rng);
      doc["observations"].push_back({{"image", id}, {"point", sc.targets[p].id}, {"u", cx + x}, {"v", cy - y}});
      ++sc.observations;
    }
  }
  InterfaceModel model;
  model.type = InterfaceType::kPlane;
  model.plane = plane;
  doc["interface"] = InterfaceToJson(model);
  sc.project = doc;
  return sc;
}

nlohmann::json TankTruthJson(const TankScenario& sc) {
  nlohmann::json t;
  t["format"] = "cib-truth/1";
  nlohmann::json images = nlohmann::json::array();
  char id[16];
  for (size_t i = 0; i < sc.alpha_true_rad.size(); ++i) {
    std::snprintf(id, sizeof id, "T-%02d", static_cast<int>(i));
    images.push_back({{"id", id}, {"alpha", RadToDeg(sc.alpha_true_rad[i])}});
  }
  t["blocks"] = nlohmann::json::array({{{"id", "T"}, {"omega", RadToDeg(sc.block_true[0])},
                                        {"phi", RadToDeg(sc.block_true[1])}, {"kappa", RadToDeg(sc.block_true[2])},
                                        {"radius", sc.block_true[3]}, {"images", images}}});
  t["points"] = nlohmann::json::array();
  for (const TankTarget& p : sc.targets)
    t["points"].push_back({{"id", p.id}, {"X", p.xyz_m[0]}, {"Y", p.xyz_m[1]}, {"Z", p.xyz_m[2]}, {"control", p.control}});
  return t;
}

}  // namespace cib::adjust::refraction
