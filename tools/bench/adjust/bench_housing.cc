// Slowdown of a whole adjustment with a flat-port housing (docs/benchmarks.md, issue 7), side by
// side in one run: the thesis simulation (2 circular blocks of 30 images, 200 points, 0.2 px) seen
// through a flat port (12 mm, 8 mm acrylic, sea water) and adjusted with it, (a) the same points and
// (image, point) pairs observed along straight rays and adjusted without a housing, (b) the housing
// fixed, (c) distance and n_water estimated. Also the residual + Jacobian evaluation per observation
// of each cost.
//   bench_housing [--repeat N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "adjustment.h"
#include "observation_costs.h"
#include "residuals.h"
#include "simulate_housing.h"

using namespace cib::adjust;

namespace {

double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

Project WithHousing(const Project& p, const std::string& housing) {
  nlohmann::json doc = nlohmann::json::parse(ProjectToJson(p));
  doc["housing"] = nlohmann::json::parse(housing);
  return ParseProject(doc.dump());
}

struct Timing {
  double seconds = 1e30, sigma0 = 0.0;
  int iterations = 0;
  bool converged = false;
};

// Best of `repeat` runs: construction (datum checks, problem) + solve + statistics.
Timing TimeAdjustment(const Project& p, int repeat) {
  Timing t;
  for (int r = 0; r < repeat; ++r) {
    const double t0 = Now();
    Adjustment adj(p);
    const SolveReport rep = adj.Solve();
    const double dt = Now() - t0;
    if (dt < t.seconds) t.seconds = dt;
    t.iterations = rep.iterations;
    t.converged = rep.converged;
    t.sigma0 = adj.statistics().sigma0;
  }
  return t;
}

// ns per residual + Jacobian evaluation of every observation's cost at the initial values.
double NsPerObservation(const Project& p, int repeat) {
  Adjustment adj(p);
  const bool estimated = p.housing.estimated();
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<std::vector<const double*>> blocks;
  std::unordered_map<std::string, std::pair<int, int>> image_of;
  for (size_t b = 0; b < p.blocks.size(); ++b)
    for (size_t i = 0; i < p.blocks[b].images.size(); ++i) image_of[p.blocks[b].images[i].id] = {int(b), int(i)};
  std::unordered_map<std::string, int> point_of;
  for (size_t k = 0; k < p.points.size(); ++k) point_of[p.points[k].id] = int(k);
  for (const ObservationSpec& ob : p.observations) {
    const auto [b, i] = image_of.at(ob.image);
    ImageObservationContext ctx;
    ctx.u_px = ob.u_px;
    ctx.v_px = ob.v_px;
    ctx.sigma_px = ob.sigma_px;
    ctx.camera = &p.camera;
    ctx.order = p.rotation_order;
    ctx.housing = p.housing.present ? &p.housing.port : nullptr;
    ctx.housing_block = estimated;
    costs.emplace_back(MakeImageObservationCost(ctx));
    std::vector<const double*> bl = {adj.block_params(b), adj.block_height(b), adj.image_params(b, i),
                                     adj.point_params(point_of.at(ob.point))};
    if (estimated) bl.push_back(adj.housing_params());
    blocks.push_back(bl);
  }
  double best = 1e30;
  double res[2], jac[5][2 * 4];
  double* jacs[5] = {jac[0], jac[1], jac[2], jac[3], jac[4]};
  for (int r = 0; r < repeat; ++r) {
    const double t0 = Now();
    for (size_t o = 0; o < costs.size(); ++o) costs[o]->Evaluate(blocks[o].data(), res, jacs);
    best = std::min(best, (Now() - t0) / costs.size() * 1e9);
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 3;
  for (int a = 1; a < argc; ++a)
    if (std::strcmp(argv[a], "--repeat") == 0 && a + 1 < argc) repeat = std::atoi(argv[++a]);
  HeikkinenScenario s;  // 200 points, 2 x 30 images, c = 1400 px
  s.noise_px = 0.2;
  const HeikkinenTruth truth = MakeHeikkinenScene(s);
  const cib::adjust::refraction::FlatPort port{Eigen::Vector3d(0, 0, -1), 0.012, 0.008, 1.49, 1.337};
  std::mt19937_64 rng(1);
  const Project through = MakeHeikkinenHousingProject(s, truth, port, rng);
  // The same problem with straight rays: the same points and (image, point) pairs, observed along
  // straight rays with the same noise.
  Project plain = through;
  {
    const std::vector<Pose<double>> poses = HeikkinenPoses(s, truth);
    std::unordered_map<std::string, size_t> image_index, point_index;
    for (const BlockSpec& b : plain.blocks)
      for (const ImageSpec& im : b.images) image_index.emplace(im.id, image_index.size());
    for (size_t k = 0; k < plain.points.size(); ++k) point_index[plain.points[k].id] = k;
    std::mt19937_64 noise_rng(2);
    std::normal_distribution<double> gauss(0.0, s.noise_px);
    for (ObservationSpec& o : plain.observations) {
      double x = 0.0, y = 0.0;  // every point is in front of every camera that sees it through the port
      StraightRay()(poses[image_index.at(o.image)], plain.points[point_index.at(o.point)].xyz_m, plain.camera.c, &x, &y);
      ImageToPixel(plain.camera, x, y, &o.u_px, &o.v_px);
      o.u_px += gauss(noise_rng);
      o.v_px += gauss(noise_rng);
    }
  }
  const char* fixed =
      R"({"type": "flat-port", "distance": 0.012, "thickness": 0.008, "n_glass": 1.49, "n_water": 1.337})";
  const char* est = R"({"type": "flat-port", "distance": 0.012, "thickness": 0.008, "n_glass": 1.49, "n_water": 1.337,
                        "estimate": ["distance", "n_water"]})";
  const Project with_fixed = WithHousing(through, fixed), with_est = WithHousing(through, est);

  const Timing ta = TimeAdjustment(plain, repeat), tb = TimeAdjustment(with_fixed, repeat),
               tc = TimeAdjustment(with_est, repeat);
  const double na = NsPerObservation(plain, 5 * repeat), nb = NsPerObservation(with_fixed, 5 * repeat),
               nc = NsPerObservation(with_est, 5 * repeat);
  std::printf("thesis simulation seen through the port: %zu observations, %zu points, 2 x %d images, best of %d\n",
              through.observations.size(), through.points.size(), s.images_per_block, repeat);
  std::printf("%-44s %9s %6s %8s %9s %8s %12s\n", "adjustment", "seconds", "iters", "sigma0", "s/iter", "x",
              "ns/obs(r+J)");
  const Timing* t[3] = {&ta, &tb, &tc};
  const double ns[3] = {na, nb, nc};
  const char* names[3] = {"straight rays, no housing (analytic cost)", "flat-port housing, fixed",
                          "flat-port housing, distance + n_water est."};
  for (int k = 0; k < 3; ++k)
    std::printf("%-44s %9.3f %6d %8.3f %9.4f %8.2f %8.0f (x%.1f)%s\n", names[k], t[k]->seconds, t[k]->iterations,
                t[k]->sigma0, t[k]->seconds / std::max(1, t[k]->iterations), t[k]->seconds / ta.seconds, ns[k],
                ns[k] / na, t[k]->converged ? "" : "  NOT CONVERGED");
  return 0;
}
