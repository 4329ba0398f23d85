#include "simulate_network.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <stdexcept>

#include "setup_frame_cost.h"

namespace cib::adjust {

void NetworkScenario::Check() const {
  if (setups < 1) throw std::invalid_argument("setups: must be >= 1");
  if (!(spacing_m > 0.0)) throw std::invalid_argument("spacing: must be > 0");
  if (!(room_width_m > 2.0)) throw std::invalid_argument("room-width: must be > 2 m");
  if (targets_per_wall_m < 1) throw std::invalid_argument("targets-per-metre: must be >= 1");
  if (!(max_range_m > 2.0)) throw std::invalid_argument("max-range: must be > 2 m");
  if (images_per_block < 4) throw std::invalid_argument("images-per-block: must be >= 4");
  if (!(radius_m > 0.0)) throw std::invalid_argument("radius: must be > 0");
  if (!(noise_px > 0.0)) throw std::invalid_argument("noise: must be > 0");
  if (weak_setup >= setups) throw std::invalid_argument("weak-setup: no such set-up");
  if (weak_setup == 0) throw std::invalid_argument("weak-setup: the first set-up is the datum; name a later one");
  if (weak_targets < 0) throw std::invalid_argument("weak-targets: must be >= 0");
}

namespace {

struct Seen {
  int image = -1, point = -1;  // global image index (setup, block, image flattened), point index
  double u = 0, v = 0;
};

std::array<double, 6> TrueSetup(const NetworkScenario& s, int k, std::mt19937_64& rng) {
  if (k == 0) return {0, 0, 0, 0, 0, 0};
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double tilt = s.levelled ? 0.0 : DegToRad(s.tilt_deg);
  const double omega = tilt * (u(rng) < 0 ? -1 : 1), kappa = tilt * (u(rng) < 0 ? -1 : 1);
  return {omega, DegToRad(40.0 * u(rng)), kappa, k * s.spacing_m, 0.1 * u(rng), 0.5 * u(rng)};
}

}  // namespace

Project MakeNetworkProject(const NetworkScenario& s, NetworkTruth* truth) {
  s.Check();
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, s.noise_px);
  Project p;
  p.camera.width = s.width_px;
  p.camera.height = s.height_px;
  p.camera.c = s.c_px;
  p.camera.cx = 0.5 * (s.width_px - 1);
  p.camera.cy = 0.5 * (s.height_px - 1);
  p.sigma_px = s.noise_px;
  // Targets on both walls along the row of set-ups.
  const double x_min = -0.8 * s.max_range_m, x_max = (s.setups - 1) * s.spacing_m + 0.8 * s.max_range_m;
  const int per_wall = static_cast<int>(std::ceil((x_max - x_min) * s.targets_per_wall_m));
  for (int wall = 0; wall < 2; ++wall)
    for (int i = 0; i < per_wall; ++i) {
      const double x = x_min + (x_max - x_min) * (0.5 + 0.5 * uni(rng));
      truth->points.push_back({x, 1.2 * uni(rng), (wall ? 0.5 : -0.5) * s.room_width_m});
      truth->point_ids.push_back("T" + std::to_string(truth->points.size()));
    }
  // Set-ups, their blocks and what each image sees.
  std::vector<Seen> seen;
  std::vector<int> setup_of_image;
  for (int k = 0; k < s.setups; ++k) {
    truth->setups.push_back(TrueSetup(s, k, rng));
    SetupSpec su;
    su.id = "S" + std::to_string(k + 1);
    su.levelled = s.levelled && k > 0;
    p.setups.push_back(su);
    for (int b = 0; b < 2; ++b) {
      BlockSpec bs;
      bs.id = su.id + (b ? "/II" : "/I");
      bs.setup = k;
      bs.phi_deg = b ? 180.0 : 0.0;
      bs.radius_m = s.radius_m;
      for (int i = 0; i < s.images_per_block; ++i) {
        ImageSpec im;
        im.id = bs.id + "-" + (i < 10 ? "0" : "") + std::to_string(i);
        im.alpha_deg = 360.0 * i / s.images_per_block;
        const Pose<double> pose = PoseInProject(
            CircularPose(0.0, DegToRad(bs.phi_deg), 0.0, s.radius_m, 0.0, DegToRad(im.alpha_deg), 0.0, 0.0),
            truth->setups[k].data());
        for (size_t t = 0; t < truth->points.size(); ++t) {
          const auto& x = truth->points[t];
          const double dx = x[0] - truth->setups[k][3], dz = x[2] - truth->setups[k][5];
          const double range = std::hypot(dx, dz);
          double u, v;
          if (range < 1.5 || range > s.max_range_m || !ProjectToPixel(p.camera, pose, x.data(), &u, &v)) continue;
          if (u < 10 || v < 10 || u > s.width_px - 11 || v > s.height_px - 11) continue;
          seen.push_back({static_cast<int>(setup_of_image.size()), static_cast<int>(t), u, v});
        }
        setup_of_image.push_back(k);
        bs.images.push_back(im);
      }
      p.blocks.push_back(bs);
    }
  }
  std::vector<std::string> image_ids;
  for (const BlockSpec& b : p.blocks)
    for (const ImageSpec& im : b.images) image_ids.push_back(im.id);
  // A set-up keeps a target only if two of its images see it; images looking along the room see
  // no wall within range and are left out (as a session would skip them).
  std::vector<bool> keep(seen.size(), true);
  std::vector<std::vector<int>> count;
  auto recount = [&] {
    count.assign(s.setups, std::vector<int>(truth->points.size(), 0));
    for (size_t i = 0; i < seen.size(); ++i)
      if (keep[i]) ++count[setup_of_image[seen[i].image]][seen[i].point];
    for (size_t i = 0; i < seen.size(); ++i)
      if (keep[i] && count[setup_of_image[seen[i].image]][seen[i].point] < 2) keep[i] = false;
  };
  recount();
  std::vector<int> per_image(image_ids.size(), 0);
  for (size_t i = 0; i < seen.size(); ++i) per_image[seen[i].image] += keep[i];
  for (size_t i = 0; i < seen.size(); ++i)
    if (per_image[seen[i].image] < 5) keep[i] = false;
  recount();
  // The weak set-up keeps weak_targets of the targets it shares: those it sees in most images. Its
  // views of the others become targets of its own (as if their codes were not read), so that its
  // geometry stays whole and only its tie is cut.
  std::set<int> relabelled;
  if (s.weak_setup > 0) {
    std::vector<int> common;
    for (size_t t = 0; t < truth->points.size(); ++t) {
      if (count[s.weak_setup][t] < 2) continue;
      for (int k = 0; k < s.setups; ++k)
        if (k != s.weak_setup && count[k][t] >= 2) {
          common.push_back(static_cast<int>(t));
          break;
        }
    }
    std::stable_sort(common.begin(), common.end(), [&](int a, int b) { return count[s.weak_setup][a] > count[s.weak_setup][b]; });
    relabelled.insert(common.begin() + std::min<size_t>(s.weak_targets, common.size()), common.end());
  }
  std::set<std::string> empty;
  for (size_t i = 0; i < image_ids.size(); ++i)
    if (per_image[i] < 5) empty.insert(image_ids[i]);
  for (BlockSpec& b : p.blocks)
    b.images.erase(std::remove_if(b.images.begin(), b.images.end(), [&](const ImageSpec& im) { return empty.count(im.id) > 0; }),
                   b.images.end());
  std::map<std::string, int> used;  // point id -> truth index
  for (size_t i = 0; i < seen.size(); ++i) {
    if (!keep[i]) continue;
    const Seen& o = seen[i];
    const bool own = setup_of_image[o.image] == s.weak_setup && relabelled.count(o.point);
    const std::string id = truth->point_ids[o.point] + (own ? "@" + p.setups[s.weak_setup].id : "");
    p.observations.push_back({image_ids[o.image], id, o.u + noise(rng), o.v + noise(rng), s.noise_px});
    used[id] = o.point;
  }
  std::vector<int> first;  // targets of the first set-up
  for (const auto& [id, t] : used) {
    PointSpec pt;
    pt.id = id;
    pt.has_xyz = true;
    for (int c = 0; c < 3; ++c) pt.xyz_m[c] = truth->points[t][c] + s.perturb_points_m * uni(rng);
    p.points.push_back(pt);
    if (count[0][t] >= 2 && id.find('@') == std::string::npos) first.push_back(t);
  }
  for (const auto& [id, t] : used)
    if (id.find('@') != std::string::npos) {
      truth->point_ids.push_back(id);
      truth->points.push_back(truth->points[t]);
    }
  // The scale: the two targets of the first set-up farthest apart (a tape or a scale bar).
  if (first.size() < 2) throw std::invalid_argument("the first set-up sees fewer than 2 targets: no scale");
  auto dist = [&](int a, int b) {
    const auto &x = truth->points[a], &y = truth->points[b];
    return std::sqrt((x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) + (x[2] - y[2]) * (x[2] - y[2]));
  };
  const auto far = std::minmax_element(first.begin(), first.end(), [&](int a, int b) {
    return truth->points[a][0] < truth->points[b][0];
  });
  p.distances.push_back({truth->point_ids[*far.first], truth->point_ids[*far.second], dist(*far.first, *far.second), 1e-4});
  // Initial set-up poses: the truth perturbed (the first is the datum, exact).
  for (int k = 1; k < s.setups; ++k) {
    SetupSpec& su = p.setups[k];
    const auto& t = truth->setups[k];
    const double da = s.perturb_angle_deg;
    su.omega_deg = su.levelled ? 0.0 : RadToDeg(t[0]) + da * uni(rng);
    su.phi_deg = RadToDeg(t[1]) + da * uni(rng);
    su.kappa_deg = su.levelled ? 0.0 : RadToDeg(t[2]) + da * uni(rng);
    su.x0_m = t[3] + s.perturb_position_m * uni(rng);
    su.y0_m = t[4] + s.perturb_position_m * uni(rng);
    su.z0_m = t[5] + s.perturb_position_m * uni(rng);
  }
  project::ValidateProject(p);
  return p;
}

}  // namespace cib::adjust
