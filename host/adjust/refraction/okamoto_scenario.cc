// Okamoto's simulated stereopair (see okamoto_scenario.h for every choice).
#include "okamoto_scenario.h"

#include <cmath>
#include <random>

#include "adjust/camera_model.h"
#include "interface_io.h"
#include "wave_refraction.h"

namespace cib::adjust::refraction {
namespace {

constexpr double kGravity = 9.80665;  // m/s^2

// Deep-water dispersion relation: wavelength L = g T^2 / (2 pi) (m), wavenumber 2 pi / L.
double Wavenumber(double period_s) { return 2.0 * kPi / (kGravity * period_s * period_s / (2.0 * kPi)); }

// The surface at time t (s) after the left exposure: each harmonic b cos(k q - w t) + a sin(...),
// started with a = 0, b = A, advanced by its angular frequency w = 2 pi / T.
WaveSurface SurfaceAt(const OkamotoOptions& o, double t_s) {
  WaveSurface w;
  w.normal = Eigen::Vector3d::UnitZ();
  const double kd = DegToRad(o.wave_direction_deg);
  w.direction = Eigen::Vector3d(std::cos(kd), std::sin(kd), 0.0);
  w.offset_m = 0.0;
  w.n = o.index;
  w.count = 2;
  const double heights[2] = {o.long_height_m, o.short_height_m}, periods[2] = {o.long_period_s, o.short_period_s};
  for (int j = 0; j < 2; ++j) {
    const double A = o.amplitude_per_height * heights[j];
    const double phase = 2.0 * kPi * t_s / periods[j];
    // A cos(k q - phase) = A cos(phase) cos(k q) + A sin(phase) sin(k q).
    w.waves[j] = {Wavenumber(periods[j]), A * std::sin(phase), A * std::cos(phase)};
  }
  ValidateWave(&w);
  return w;
}

}  // namespace

OkamotoScenario MakeOkamotoScenario(const OkamotoOptions& o) {
  if (!(o.depth_m > 0.0)) throw std::invalid_argument("depth: must be > 0 m");
  OkamotoScenario sc;
  const double h = o.depth_m;
  sc.images = {
      {"L", -4.0, 3.0, -7.0, 30.0, -30.0, 500.0 - h - 25.0, SurfaceAt(o, 0.0)},
      {"R", 5.0, -6.0, 6.0, 310.0, 15.0, 500.0 - h + 10.0, SurfaceAt(o, o.simultaneous ? 0.0 : o.delay_s)},
  };
  // Grid nx (X, along the base) x ny (Y); control: corners, edge midpoints, two beside the centre.
  const int nx = o.grid_nx, ny = o.grid_ny;
  if (nx < 3 || ny < 3 || nx % 2 == 0 || ny % 2 == 0) throw std::invalid_argument("grid: odd sizes >= 3 expected");
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const bool edge_x = ix == 0 || ix == nx - 1, edge_y = iy == 0 || iy == ny - 1;
      const bool mid_x = ix == nx / 2, mid_y = iy == ny / 2;
      // The two inner control points beside the centre, across the base (Y), a third of the way out.
      const bool inner = mid_x && (iy == ny / 2 - (ny / 2) / 3 - 1 || iy == ny / 2 + (ny / 2) / 3 + 1);
      const bool control = (edge_x && edge_y) || (edge_x && mid_y) || (edge_y && mid_x) || inner;
      char id[32];
      std::snprintf(id, sizeof id, "%s%02d%02d", control ? "C" : "K", iy, ix);
      const double x = o.grid_center_m[0] + o.grid_half_m[0] * (2.0 * ix / (nx - 1) - 1.0);
      const double y = o.grid_center_m[1] + o.grid_half_m[1] * (2.0 * iy / (ny - 1) - 1.0);
      sc.points.push_back({id, {x, y, -h}, control});
    }
  }
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double noise_px = o.noise_um / kOkamotoPixelUm;
  const double size_px = 23000.0, cx = (size_px - 1.0) / 2.0, cy = cx;

  nlohmann::json doc;
  doc["format"] = "cib-project/1";
  doc["camera"] = {{"width", 23000}, {"height", 23000}, {"c", kOkamotoFocalPx}, {"cx", cx}, {"cy", cy},
                   {"a", 1.0}, {"b", 0.0}, {"k1", 0.0}, {"k2", 0.0}, {"k3", 0.0}, {"p1", 0.0}, {"p2", 0.0}};
  doc["model"] = "basic";
  doc["sigma_px"] = noise_px > 0.0 ? noise_px : 1.0;
  // Initial values: the truth perturbed (1 m in position, 0.2 deg in angle), so the adjustment has
  // work to do; check points start 1 m off in each coordinate (seeded).
  nlohmann::json images = nlohmann::json::array();
  for (const OkamotoImageTruth& im : sc.images) {
    images.push_back({{"id", im.id}, {"omega", im.omega_deg + 0.2 * gauss(rng)}, {"phi", im.phi_deg + 0.2 * gauss(rng)},
                      {"kappa", im.kappa_deg + 0.2 * gauss(rng)}, {"X0", im.x0_m + gauss(rng)},
                      {"Y0", im.y0_m + gauss(rng)}, {"Z0", im.z0_m + gauss(rng)}});
  }
  doc["blocks"] = nlohmann::json::array({{{"id", "F"}, {"type", "free"}, {"images", images}}});
  doc["points"] = nlohmann::json::array();
  for (const OkamotoPointTruth& p : sc.points) {
    nlohmann::json jp = {{"id", p.id}, {"medium", "water"}};
    if (p.control) {
      jp["X"] = p.xyz_m[0], jp["Y"] = p.xyz_m[1], jp["Z"] = p.xyz_m[2];
      jp["sigma"] = {0.0, 0.0, 0.0};  // error-free control, as in the paper
    } else {
      jp["X"] = p.xyz_m[0] + gauss(rng), jp["Y"] = p.xyz_m[1] + gauss(rng), jp["Z"] = p.xyz_m[2] + gauss(rng);
    }
    doc["points"].push_back(jp);
  }
  // Observations: the forward ray model through each image's surface, collinearity, film noise.
  doc["observations"] = nlohmann::json::array();
  for (const OkamotoImageTruth& im : sc.images) {
    const Pose<double> pose = FreePose(DegToRad(im.omega_deg), DegToRad(im.phi_deg), DegToRad(im.kappa_deg), im.x0_m,
                                       im.y0_m, im.z0_m);
    const Eigen::Vector3d C(pose.center[0], pose.center[1], pose.center[2]);
    for (const OkamotoPointTruth& p : sc.points) {
      WaveRefraction r;
      WaveSolveOptions opts;
      opts.with_derivatives = false;
      if (RefractWave(C, Eigen::Vector3d(p.xyz_m[0], p.xyz_m[1], p.xyz_m[2]), im.wave, &r, opts) != RefractionStatus::kOk) {
        ++sc.rejected;
        continue;
      }
      double pc[3], x, y;
      const double s[3] = {r.point[0], r.point[1], r.point[2]};
      PointInCamera(pose, s, pc);
      if (!ProjectCollinear(kOkamotoFocalPx, pc, &x, &y)) {
        ++sc.rejected;
        continue;
      }
      x += noise_px * gauss(rng);
      y += noise_px * gauss(rng);
      const double u = cx + x, v = cy - y;
      if (u < 0.0 || v < 0.0 || u > size_px - 1.0 || v > size_px - 1.0) {
        ++sc.rejected;
        continue;
      }
      doc["observations"].push_back({{"image", im.id}, {"point", p.id}, {"u", u}, {"v", v}});
      ++sc.observations;
    }
  }
  // The interface: the left image's surface as the (initial) value; per image when non-simultaneous.
  InterfaceModel model;
  model.type = InterfaceType::kWave;
  model.wave = sc.images[0].wave;
  model.per_image = !o.simultaneous;
  model.estimate_a = model.estimate_b = true;
  doc["interface"] = InterfaceToJson(model);
  sc.project = doc;
  return sc;
}

}  // namespace cib::adjust::refraction
