// The engine with refraction (spec "Refraction (two media)"): a free block of six images looking
// down into a tank through a flat water surface, targets in air (control, on the rim) and under
// water (check points). Exact observations come from the refraction library's forward projection.
// Adjusted with the interface the points come back and sigma0 ~ 1; without it (straight rays) the
// underwater points come out clearly too shallow; n = 1 is the straight-ray adjustment exactly;
// offset and index estimated as an interface parameter block.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include <nlohmann/json.hpp>

#include "adjustment.h"
#include "project.h"
#include "refraction_jet.h"
#include "residuals.h"

namespace cib::adjust {
namespace {

constexpr double kSurface = 0.0;  // water surface Z = 0 (Z up, normal [0, 0, 1])
constexpr double kIndex = 1.333;

struct Scene {
  Project project;
  std::vector<std::array<double, 3>> truth;  // per point
};

std::string PlaneInterface(double n) {
  nlohmann::json j = {{"type", "plane"}, {"normal", {0.0, 0.0, 1.0}}, {"offset", kSurface}, {"n", n}};
  return j.dump();
}

// noise_px: observation noise (and sigma); n_sim: index used to generate the observations.
// wave: when given (type wave), the observations of water points are generated through it instead.
// least_path: rays with several refraction points are simulated along the principal ray.
// normal: the true surface's normal (a tilted tank).
Scene MakeTankScene(double noise_px, double n_sim, uint64_t seed = 7, const refraction::InterfaceModel* wave = nullptr,
                    bool least_path = false, const Eigen::Vector3d& normal_true = Eigen::Vector3d::UnitZ()) {
  Scene s;
  Project& p = s.project;
  p.camera.width = 1280;
  p.camera.height = 1024;
  p.camera.c = 1400.0;
  p.camera.cx = 639.5;
  p.camera.cy = 511.5;
  p.sigma_px = noise_px > 0.0 ? noise_px : 1.0;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);

  // Points: 8 control targets on the rim (in air, fixed), a 5 x 5 grid of targets on a sloping floor.
  for (int k = 0; k < 8; ++k) {
    const double a = 2.0 * M_PI * k / 8.0;
    PointSpec ps;
    ps.id = "R" + std::to_string(k);
    ps.has_xyz = true;
    ps.control = true;
    const double z = 0.1 + 0.05 * (k % 3);
    s.truth.push_back({0.75 * std::cos(a), 0.75 * std::sin(a), z});
    for (int c = 0; c < 3; ++c) ps.xyz_m[c] = s.truth.back()[c];
    p.points.push_back(ps);
  }
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      PointSpec ps;
      ps.id = "W" + std::to_string(i) + std::to_string(j);
      ps.has_xyz = true;
      ps.medium = "water";
      const double x = -0.5 + 0.25 * i, y = -0.5 + 0.25 * j;
      s.truth.push_back({x, y, -0.4 - 0.3 * (x + 0.5)});  // 0.4 ... 0.7 m deep
      for (int c = 0; c < 3; ++c) ps.xyz_m[c] = s.truth.back()[c] + 0.02 * gauss(rng);  // initial values
      p.points.push_back(ps);
    }
  }
  // Images: a free block of six, 2.2-2.5 m above the water, tilted towards the centre.
  BlockSpec b;
  b.id = "F";
  b.circular = false;
  std::vector<std::array<double, 6>> poses;  // omega, phi, kappa (deg), X0, Y0, Z0 (m): truth
  const double xy[6][2] = {{-0.5, -0.4}, {0.0, -0.5}, {0.5, -0.4}, {-0.5, 0.4}, {0.0, 0.5}, {0.5, 0.4}};
  for (int i = 0; i < 6; ++i) {
    const double x0 = xy[i][0], y0 = xy[i][1], z0 = 2.2 + 0.06 * i;
    // Looking towards the centre: omega turns about X (camera y), phi about Y.
    const double omega = -std::atan2(y0, z0) * 180.0 / M_PI, phi = std::atan2(x0, z0) * 180.0 / M_PI;
    poses.push_back({omega, phi, 10.0 * i, x0, y0, z0});
    ImageSpec im;
    im.id = "F" + std::to_string(i);
    im.omega_deg = omega + 0.3 * gauss(rng);
    im.phi_deg = phi + 0.3 * gauss(rng);
    im.kappa_deg = 10.0 * i + 0.3 * gauss(rng);
    im.x0_m = x0 + 0.01 * gauss(rng);
    im.y0_m = y0 + 0.01 * gauss(rng);
    im.z0_m = z0 + 0.01 * gauss(rng);
    b.images.push_back(im);
  }
  p.blocks.push_back(b);
  // Observations through the surface (the library's forward projection) or straight.
  const Eigen::Vector3d normal = normal_true.normalized();
  for (int i = 0; i < 6; ++i) {
    const std::array<double, 6>& t = poses[i];
    const Pose<double> pose =
        FreePose(DegToRad(t[0]), DegToRad(t[1]), DegToRad(t[2]), t[3], t[4], t[5]);
    for (size_t k = 0; k < p.points.size(); ++k) {
      double x, y;
      bool ok;
      if (p.points[k].medium == "water") {
        refraction::RefractionStatus st;
        if (wave) {
          const refraction::WaveSurface& w = wave->wave;
          double a[refraction::kMaxWaves], bb[refraction::kMaxWaves];
          for (int j = 0; j < w.count; ++j) a[j] = w.waves[j].a_m, bb[j] = w.waves[j].b_m;
          refraction::WaveSolveOptions wo;
          if (least_path) wo.policy = refraction::MultipleRootPolicy::kLeastOpticalPath;
          ok = refraction::ProjectThroughWave(pose, s.truth[k].data(), w.offset_m, w.n, a, bb, w, p.camera.c, &x, &y,
                                              &st, wo);
        } else {
          ok = refraction::ProjectThroughPlane(pose, s.truth[k].data(), kSurface, n_sim, normal, p.camera.c, &x, &y,
                                               &st);
        }
      } else {
        ok = StraightRay()(pose, s.truth[k].data(), p.camera.c, &x, &y);
      }
      if (!ok) continue;
      double u, v;
      ImageToPixel(p.camera, x, y, &u, &v);
      u += noise_px * gauss(rng);
      v += noise_px * gauss(rng);
      if (u < 0 || v < 0 || u > p.camera.width - 1 || v > p.camera.height - 1) continue;
      ObservationSpec ob;
      ob.image = b.images[i].id;
      ob.point = p.points[k].id;
      ob.u_px = u;
      ob.v_px = v;
      ob.sigma_px = p.sigma_px;
      p.observations.push_back(ob);
    }
  }
  return s;
}

// Through the file format: interface_json (or none) parsed by project_io.
Project WithInterface(Project p, const std::string& interface_json) {
  p.interface_json = interface_json;
  return ParseProject(ProjectToJson(p));
}

AdjustOptions Options() {
  AdjustOptions o;
  o.staged_fallback = false;
  return o;
}

TEST(RefractionAdjust, AllObservationsInsideTheFrame) {
  const Scene s = MakeTankScene(0.0, kIndex);
  EXPECT_EQ(s.project.observations.size(), 6u * s.project.points.size());
}

TEST(RefractionAdjust, FlatSurfaceRecoversUnderwaterPoints) {
  const Scene s = MakeTankScene(0.2, kIndex);
  Adjustment adj(WithInterface(s.project, PlaneInterface(kIndex)), Options());
  const SolveReport rep = adj.Solve();
  ASSERT_TRUE(rep.converged) << rep.message;
  EXPECT_GT(adj.statistics().sigma0, 0.8);
  EXPECT_LT(adj.statistics().sigma0, 1.25);
  double worst = 0.0;
  for (size_t k = 0; k < s.truth.size(); ++k)
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(adj.point_params(k)[c] - s.truth[k][c]));
  EXPECT_LT(worst, 0.003);  // m; 0.2 px at 2.5 m is 0.36 mm across the ray
}

TEST(RefractionAdjust, ExactObservationsGiveTheTruth) {
  const Scene s = MakeTankScene(0.0, kIndex);
  Adjustment adj(WithInterface(s.project, PlaneInterface(kIndex)), Options());
  ASSERT_TRUE(adj.Solve().converged);
  for (size_t k = 0; k < s.truth.size(); ++k)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(adj.point_params(k)[c], s.truth[k][c], 1e-7) << s.project.points[k].id;
}

TEST(RefractionAdjust, WithoutTheInterfaceUnderwaterPointsAreBiased) {
  const Scene s = MakeTankScene(0.2, kIndex);
  Adjustment adj(WithInterface(s.project, "null"), Options());
  adj.Solve();
  double mean_dz = 0.0;
  int n = 0;
  for (size_t k = 0; k < s.truth.size(); ++k) {
    if (s.project.points[k].medium != "water") continue;
    mean_dz += adj.point_params(k)[2] - s.truth[k][2];
    ++n;
  }
  mean_dz /= n;
  // Straight rays see the floor too shallow, roughly by (1 - 1/n) of the depth (0.4-0.7 m).
  EXPECT_GT(mean_dz, 0.05) << "mean Z error " << mean_dz;
  // Most of the error goes into the points (a flat surface acts nearly as a depth scale), the rest
  // stays in the residuals: sigma0 clearly above the 0.8-1.25 of the refracted adjustment.
  EXPECT_GT(adj.statistics().sigma0, 1.5);
  std::cout << "straight rays: mean Z error " << mean_dz << " m, sigma0 " << adj.statistics().sigma0 << "\n";
}

TEST(RefractionAdjust, IndexOneIsTheStraightRayAdjustment) {
  const Scene s = MakeTankScene(0.2, 1.0);
  Adjustment with(WithInterface(s.project, PlaneInterface(1.0)), Options());
  Adjustment without(WithInterface(s.project, "null"), Options());
  ASSERT_TRUE(with.Solve().converged);
  ASSERT_TRUE(without.Solve().converged);
  EXPECT_NEAR(with.statistics().sigma0, without.statistics().sigma0, 1e-9);
  for (size_t k = 0; k < s.truth.size(); ++k)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(with.point_params(k)[c], without.point_params(k)[c], 1e-9);
  for (int i = 0; i < 6; ++i)
    for (int c = 0; c < 6; ++c) EXPECT_NEAR(with.image_params(0, i)[c], without.image_params(0, i)[c], 1e-9);
}

TEST(RefractionAdjust, EstimatesOffsetAndIndex) {
  Scene s = MakeTankScene(0.2, kIndex);
  // Four floor targets measured (fixed control), the other 21 unknown.
  for (size_t k = 0; k < s.project.points.size(); ++k) {
    PointSpec& ps = s.project.points[k];
    if (ps.id == "W00" || ps.id == "W04" || ps.id == "W40" || ps.id == "W44") {
      ps.control = true;
      for (int c = 0; c < 3; ++c) ps.xyz_m[c] = s.truth[k][c];
    }
  }
  const std::string iface =
      R"({"type": "plane", "normal": [0, 0, 1], "offset": 0.02, "n": 1.30, "estimate": ["offset", "n"]})";
  Adjustment adj(WithInterface(s.project, iface), Options());
  ASSERT_NE(adj.interface_params(), nullptr);
  const SolveReport rep = adj.Solve();
  ASSERT_TRUE(rep.converged) << rep.message;
  EXPECT_GT(adj.statistics().sigma0, 0.8);
  EXPECT_LT(adj.statistics().sigma0, 1.25);
  const double* f = adj.interface_params();
  const double s_h = adj.Sigma(f, 0), s_n = adj.Sigma(f, 1);
  EXPECT_GT(s_h, 0.0);
  EXPECT_GT(s_n, 0.0);
  EXPECT_LT(std::abs(f[0] - kSurface), std::max(4.0 * s_h, 1e-4)) << "H " << f[0] << " +- " << s_h;
  EXPECT_LT(std::abs(f[1] - kIndex), std::max(4.0 * s_n, 1e-4)) << "n " << f[1] << " +- " << s_n;
  double worst = 0.0;
  for (size_t k = 0; k < s.truth.size(); ++k)
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(adj.point_params(k)[c] - s.truth[k][c]));
  EXPECT_LT(worst, 0.004);
  const nlohmann::json res = project::ResultDocument(adj.MakeResult(rep));
  EXPECT_NEAR(res["interface"]["offset"].get<double>(), f[0], 1e-12);
  EXPECT_NEAR(res["interface"]["sigma"]["n"].get<double>(), s_n, 1e-12);
  std::cout << "estimated H " << f[0] << " +- " << s_h << " m, n " << f[1] << " +- " << s_n << "\n";
}

TEST(RefractionAdjust, ExactObservationsGiveTheTrueInterface) {
  Scene s = MakeTankScene(0.0, kIndex);
  for (size_t k = 0; k < s.project.points.size(); ++k) {
    PointSpec& ps = s.project.points[k];
    if (ps.id == "W00" || ps.id == "W04" || ps.id == "W40" || ps.id == "W44") {
      ps.control = true;
      for (int c = 0; c < 3; ++c) ps.xyz_m[c] = s.truth[k][c];
    }
  }
  const std::string iface =
      R"({"type": "plane", "normal": [0, 0, 1], "offset": 0.02, "n": 1.30, "estimate": ["offset", "n"]})";
  Adjustment adj(WithInterface(s.project, iface), Options());
  ASSERT_TRUE(adj.Solve().converged);
  EXPECT_NEAR(adj.interface_params()[0], kSurface, 1e-7);
  EXPECT_NEAR(adj.interface_params()[1], kIndex, 1e-7);
}

// A wave of 1 m length and 6 mm amplitude across the tank (Okamoto's model at tank scale).
std::string WaveInterface(double a, double b, const char* estimate) {
  nlohmann::json j = {{"type", "wave"},   {"normal", {0.0, 0.0, 1.0}}, {"offset", kSurface}, {"n", kIndex},
                      {"direction", {0.0, 1.0, 0.0}}, {"waves", {{{"k", 2.0 * M_PI}, {"a", a}, {"b", b}}}}};
  if (estimate) j["estimate"] = nlohmann::json::parse(estimate);
  return j.dump();
}

TEST(RefractionAdjust, WaveSurfaceFixedAndEstimated) {
  const refraction::InterfaceModel truth = refraction::ParseInterface(nlohmann::json::parse(WaveInterface(0.002, 0.006, nullptr)));
  Scene s = MakeTankScene(0.0, kIndex, 7, &truth);
  ASSERT_EQ(s.project.observations.size(), 6u * s.project.points.size());
  {  // known wave: exact observations give the truth
    Adjustment adj(WithInterface(s.project, WaveInterface(0.002, 0.006, nullptr)), Options());
    ASSERT_TRUE(adj.Solve().converged);
    for (size_t k = 0; k < s.truth.size(); ++k)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(adj.point_params(k)[c], s.truth[k][c], 1e-7) << s.project.points[k].id;
  }
  {  // a, b estimated from a flat start
    Adjustment adj(WithInterface(s.project, WaveInterface(0.0, 0.0, R"(["a", "b"])")), Options());
    ASSERT_NE(adj.interface_params(), nullptr);
    ASSERT_TRUE(adj.Solve().converged);
    EXPECT_NEAR(adj.interface_params()[2], 0.002, 1e-7);
    EXPECT_NEAR(adj.interface_params()[3], 0.006, 1e-7);
    EXPECT_EQ(adj.interface_params()[0], kSurface);  // offset held
  }
}

TEST(RefractionAdjust, InterfaceErrorsNameTheField) {
  const Scene s = MakeTankScene(0.0, kIndex);
  try {
    WithInterface(s.project, R"({"type": "plane", "normal": [0, 0, 1], "offset": 0, "n": -2})");
    FAIL() << "a negative index must be refused";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field().rfind("interface", 0), 0u) << e.what();
  }
  try {
    WithInterface(s.project, R"({"type": "bowl"})");
    FAIL() << "an unknown type must be refused";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field().rfind("interface", 0), 0u) << e.what();
  }
}

TEST(RefractionAdjust, InterfaceEstimatedTogetherWithTheCamera) {
  // Once refused; now the self-calibrated residual wraps the refracted one with its interface and
  // tilt blocks (tests/refraction/refraction_selfcal_test.cc recovers both within 3 sigma). Noise
  // free, from the true values: the solve stays there.
  Scene s = MakeTankScene(0.0, kIndex);
  s.project.camera_estimate = {"c"};
  const std::string iface =
      R"({"type": "plane", "normal": [0, 0, 1], "offset": 0, "n": 1.333, "estimate": ["offset", "normal"]})";
  Adjustment adj(WithInterface(s.project, iface), Options());
  const SolveReport rep = adj.Solve();
  ASSERT_TRUE(rep.converged) << rep.message;
  EXPECT_NEAR(adj.intrinsics()[0], s.project.camera.c, 1e-6 * s.project.camera.c);
  ASSERT_NE(adj.interface_params(), nullptr);
  EXPECT_NEAR(adj.interface_params()[0], 0.0, 1e-8);
  EXPECT_NEAR(adj.interface_tilt()[0], 0.0, 1e-8);
  EXPECT_NEAR(adj.interface_tilt()[1], 0.0, 1e-8);
}

TEST(RefractionAdjust, PointAboveTheSurfaceInWaterLosesItsRaysAndIsRefusedNamingIt) {
  // Its initial value above the water: none of its rays can be refracted, so all six are rejected
  // and the tie point is left with no observation: the project is refused, naming the point and why.
  Scene s = MakeTankScene(0.0, kIndex);
  for (PointSpec& ps : s.project.points)
    if (ps.id == "W22") ps.xyz_m[2] = 0.3;  // initial value above the water
  try {
    Adjustment adj(WithInterface(s.project, PlaneInterface(kIndex)), Options());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field().rfind("points[", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("W22"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("after rejecting 6 observation(s)"), std::string::npos) << e.what();
  }
}

TEST(RefractionAdjust, RaysThatCannotBeRefractedAreRejectedWithTheirReason) {
  // A rim target (control, in air) marked "water" by mistake: its rays have no refraction point
  // (the point is above the surface). They are rejected with that reason and the adjustment goes on.
  Scene s = MakeTankScene(0.0, kIndex);
  s.project.points[0].medium = "water";
  Adjustment adj(WithInterface(s.project, PlaneInterface(kIndex)), Options());
  const SolveReport rep = adj.Solve();
  ASSERT_TRUE(rep.converged) << rep.message;
  for (size_t k = 0; k < s.truth.size(); ++k)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(adj.point_params(k)[c], s.truth[k][c], 1e-7) << s.project.points[k].id;
  const nlohmann::json res = project::ResultDocument(adj.MakeResult(rep));
  int rejected = 0, kept = 0;
  for (const nlohmann::json& o : res["observations"]) {
    if (o["point"] == s.project.points[0].id) {
      EXPECT_TRUE(o["rejected"].get<bool>());
      EXPECT_EQ(o["reason"], "point-not-in-water");
      EXPECT_TRUE(o["vx"].is_null());
      ++rejected;
    } else {
      EXPECT_FALSE(o["rejected"].get<bool>());
      EXPECT_FALSE(o.contains("reason"));
      ++kept;
    }
  }
  EXPECT_EQ(rejected, 6);
  EXPECT_EQ(kept, static_cast<int>(s.project.observations.size()) - 6);
  // Statistics count only the kept observations: redundancy = 2 kept - unknowns.
  EXPECT_EQ(adj.statistics().rows, 2 * kept);
}

TEST(RefractionAdjust, RaysWithSeveralRefractionPointsAreRejected) {
  // A short steep wave (10 cm long, 3 mm high) focuses light above the floor: beyond the caustic a
  // target is seen along several rays. The observations come from the principal (least optical
  // path) ray; the engine, which cannot tell which ray a measurement belongs to, rejects those with
  // several refraction points and adjusts the rest.
  const double k = 2.0 * M_PI / 0.1, a = 0.0, b = 0.003;
  const refraction::InterfaceModel truth = refraction::ParseInterface(nlohmann::json::parse(
      nlohmann::json({{"type", "wave"}, {"normal", {0.0, 0.0, 1.0}}, {"offset", kSurface}, {"n", kIndex},
                      {"direction", {0.0, 1.0, 0.0}}, {"waves", {{{"k", k}, {"a", a}, {"b", b}}}}})
          .dump()));
  Scene s = MakeTankScene(0.0, kIndex, 7, &truth, true);
  // Nine of the 25 floor targets (W00, W02, ... W44): every evaluation of a ray through so steep a
  // wave scans for further refraction points (about a millisecond each), so the test stays short.
  {
    Scene kept;
    kept.project = s.project;
    kept.project.points.clear();
    kept.project.observations.clear();
    for (size_t p = 0; p < s.truth.size(); ++p) {
      const std::string& id = s.project.points[p].id;
      if (id[0] == 'W' && ((id[1] - '0') % 2 || (id[2] - '0') % 2)) continue;
      kept.project.points.push_back(s.project.points[p]);
      kept.truth.push_back(s.truth[p]);
    }
    for (const ObservationSpec& ob : s.project.observations)
      for (const PointSpec& ps : kept.project.points)
        if (ps.id == ob.point) kept.project.observations.push_back(ob);
    s = kept;
  }
  // Initial values within a few mm (a 10 cm wave leaves the solution's basin beyond a quarter
  // wavelength); the images keep their 0.3 deg / 1 cm start.
  for (size_t p = 0; p < s.truth.size(); ++p)
    if (s.project.points[p].medium == "water")
      for (int c = 0; c < 3; ++c) s.project.points[p].xyz_m[c] = s.truth[p][c] + 0.002 * ((p + c) % 3 - 1.0);
  const std::string iface = nlohmann::json({{"type", "wave"}, {"normal", {0.0, 0.0, 1.0}}, {"offset", kSurface},
                                            {"n", kIndex}, {"direction", {0.0, 1.0, 0.0}},
                                            {"waves", {{{"k", k}, {"a", a}, {"b", b}}}}})
                                .dump();
  Adjustment adj(WithInterface(s.project, iface), Options());
  int multiple = 0;
  for (size_t o = 0; o < s.project.observations.size(); ++o)
    multiple += adj.refraction_status(static_cast<int>(o)) == refraction::RefractionStatus::kMultipleRefractionPoints;
  std::cout << multiple << " of " << s.project.observations.size() << " rays with several refraction points\n";
  EXPECT_GT(multiple, 0);
  const SolveReport rep = adj.Solve();
  ASSERT_TRUE(rep.converged) << rep.message;
  EXPECT_LT(adj.statistics().sigma0, 1e-6);  // exact observations
  for (size_t p = 0; p < s.truth.size(); ++p)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(adj.point_params(p)[c], s.truth[p][c], 1e-6) << s.project.points[p].id;
  const nlohmann::json res = project::ResultDocument(adj.MakeResult(rep));
  // Those found at the initial values and those found at the solution (rays whose point moved
  // beyond the caustic during the iterations), each with its reason.
  int reasons = 0, after = 0;
  for (const nlohmann::json& o : res["observations"]) reasons += o.value("reason", "") == "multiple-refraction-points";
  for (size_t o = 0; o < s.project.observations.size(); ++o)
    after += adj.refraction_status(static_cast<int>(o)) == refraction::RefractionStatus::kMultipleRefractionPoints;
  EXPECT_GE(reasons, multiple);
  EXPECT_EQ(reasons, after);
  std::cout << reasons << " rejected after the adjustment, " << rep.iterations << " iterations, " << rep.seconds << " s\n";
}

TEST(RefractionAdjust, EstimatesTheTiltOfTheSurface) {
  // The true surface tilted by about 1 deg (a station whose axis is not quite along gravity); the
  // project says [0, 0, 1]. "estimate": ["normal"] adjusts two tilt angles; four floor targets are
  // control. Exact observations give the true normal; noisy ones a normal within 4 sigma.
  const Eigen::Vector3d truth_n = Eigen::Vector3d(0.015, -0.008, 1.0).normalized();
  for (double noise : {0.0, 0.2}) {
    Scene s = MakeTankScene(noise, kIndex, 7, nullptr, false, truth_n);
    for (size_t k = 0; k < s.project.points.size(); ++k) {
      PointSpec& ps = s.project.points[k];
      if (ps.id == "W00" || ps.id == "W04" || ps.id == "W40" || ps.id == "W44") {
        ps.control = true;
        for (int c = 0; c < 3; ++c) ps.xyz_m[c] = s.truth[k][c];
      }
    }
    const std::string iface =
        R"({"type": "plane", "normal": [0, 0, 1], "offset": 0, "n": 1.333, "estimate": ["normal"]})";
    Adjustment adj(WithInterface(s.project, iface), Options());
    const SolveReport rep = adj.Solve();
    ASSERT_TRUE(rep.converged) << rep.message;
    const nlohmann::json res = project::ResultDocument(adj.MakeResult(rep));
    const Eigen::Vector3d n(res["interface"]["normal"][0].get<double>(), res["interface"]["normal"][1].get<double>(),
                            res["interface"]["normal"][2].get<double>());
    const double angle = std::acos(std::min(1.0, n.dot(truth_n)));
    if (noise == 0.0) {
      EXPECT_LT(angle, 1e-7) << "normal " << n.transpose();
      for (size_t k = 0; k < s.truth.size(); ++k)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(adj.point_params(k)[c], s.truth[k][c], 1e-7) << s.project.points[k].id;
    } else {
      const double s1 = adj.Sigma(adj.interface_tilt(), 0), s2 = adj.Sigma(adj.interface_tilt(), 1);
      EXPECT_GT(s1, 0.0);
      EXPECT_LT(angle, 4.0 * std::hypot(s1, s2)) << "normal " << n.transpose() << " sigmas " << s1 << " " << s2;
      EXPECT_GT(adj.statistics().sigma0, 0.8);
      EXPECT_LT(adj.statistics().sigma0, 1.25);
      std::cout << "tilt recovered to " << angle * 180.0 / M_PI << " deg, sigma " << std::hypot(s1, s2) * 180.0 / M_PI
                << " deg\n";
    }
  }
}

}  // namespace
}  // namespace cib::adjust
