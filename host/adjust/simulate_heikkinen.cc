#include "simulate_heikkinen.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace cib::adjust {

void HeikkinenScenario::Check() const {
  if (points < 1) throw std::invalid_argument("--points: must be >= 1");
  if (!(min_distance_m > radius_m) || !(max_distance_m > min_distance_m))
    throw std::invalid_argument("--min-distance/--max-distance: need radius < min < max");
  if (!(radius_m > 0.0)) throw std::invalid_argument("--radius: must be > 0");
  if (images_per_block < 3) throw std::invalid_argument("--images-per-block: must be >= 3");
  if (blocks < 1 || blocks > 2) throw std::invalid_argument("--blocks: must be 1 or 2");
  if (!(noise_px >= 0.0)) throw std::invalid_argument("--noise: must be >= 0");
  if (runs < 1) throw std::invalid_argument("--runs: must be >= 1");
  if (!(scale_length_m > 0.0)) throw std::invalid_argument("--scale-length: must be > 0");
  if (!(scale_distance_m > radius_m)) throw std::invalid_argument("--scale-distance: must exceed the radius");
  if (!(alpha_prior_deg >= 0.0)) throw std::invalid_argument("--alpha-prior: must be >= 0");
  if (!(gross_fraction >= 0.0 && gross_fraction < 1.0)) throw std::invalid_argument("--gross-fraction: must be in [0, 1)");
}

namespace {

CameraIntrinsics SceneCamera(const HeikkinenScenario& s) {
  CameraIntrinsics cam;
  cam.width = s.width_px;
  cam.height = s.height_px;
  cam.c = s.c_px;
  cam.cx = 0.5 * (s.width_px - 1);
  cam.cy = 0.5 * (s.height_px - 1);
  return cam;
}

bool Visible(const CameraIntrinsics& cam, const Pose<double>& pose, const double* p, double* u, double* v) {
  if (!ProjectToPixel(cam, pose, p, u, v)) return false;
  return *u >= 0.0 && *u <= cam.width - 1 && *v >= 0.0 && *v <= cam.height - 1;
}

double WrapPi(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

HeikkinenTruth MakeHeikkinenScene(const HeikkinenScenario& s) {
  s.Check();
  HeikkinenTruth t;
  const double phis[2] = {0.0, kPi};
  for (int b = 0; b < s.blocks; ++b) {
    t.blocks.push_back({0.0, phis[b], 0.0, s.radius_m});
    std::vector<double> alphas;
    for (int i = 0; i < s.images_per_block; ++i) alphas.push_back(2.0 * kPi * i / s.images_per_block);
    t.alpha_rad.push_back(alphas);
  }
  const CameraIntrinsics cam = SceneCamera(s);
  std::vector<Pose<double>> poses;
  for (int b = 0; b < s.blocks; ++b)
    for (double a : t.alpha_rad[b])
      poses.push_back(CircularPose(t.blocks[b][0], t.blocks[b][1], t.blocks[b][2], t.blocks[b][3], 0.0, a, 0.0, 0.0,
                                   s.order));
  auto seen_per_block = [&](const double* p, int* min_seen) {
    *min_seen = 1 << 30;
    for (int b = 0; b < s.blocks; ++b) {
      int n = 0;
      for (int i = 0; i < s.images_per_block; ++i) {
        double u, v;
        if (Visible(cam, poses[b * s.images_per_block + i], p, &u, &v)) ++n;
      }
      *min_seen = std::min(*min_seen, n);
    }
  };
  // Points: X and Z normally distributed, kept between the distance bounds; Y inside the vertical
  // field of view at that distance (thesis Chapter 4), visible in at least 2 images of every block.
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double tan_half_v = (0.5 * s.height_px) / s.c_px;
  int guard = 0;
  while (static_cast<int>(t.points.size()) < s.points) {
    if (++guard > 1000000) throw std::runtime_error("simulate: cannot place the points (field of view?)");
    const double x = s.point_spread_m * n01(rng), z = s.point_spread_m * n01(rng);
    const double d = std::hypot(x, z);
    if (d < s.min_distance_m || d > s.max_distance_m) continue;
    const double hmax = 0.9 * (d - s.radius_m) * tan_half_v;
    const double y = 0.5 * hmax * n01(rng);
    if (std::abs(y) > hmax) continue;
    const double p[3] = {x, y, z};
    int seen;
    seen_per_block(p, &seen);
    if (seen < 2) continue;
    t.points.push_back({x, y, z});
    char id[16];
    std::snprintf(id, sizeof id, "P%03d", static_cast<int>(t.points.size()) - 1);
    t.point_ids.push_back(id);
  }
  // The scale bar: horizontal, across the line of sight, midpoint at scale_distance / scale_azimuth.
  const double az = DegToRad(s.scale_azimuth_deg);
  const double m[3] = {s.scale_distance_m * std::cos(az), 0.0, -s.scale_distance_m * std::sin(az)};
  const double dir[3] = {std::sin(az), 0.0, std::cos(az)};
  for (int k = 0; k < 2; ++k) {
    const double sgn = k == 0 ? -0.5 : 0.5;
    t.points.push_back({m[0] + sgn * s.scale_length_m * dir[0], m[1], m[2] + sgn * s.scale_length_m * dir[2]});
    t.point_ids.push_back(k == 0 ? "S1" : "S2");
    int seen;
    seen_per_block(t.points.back().data(), &seen);
    if (seen < 2) throw std::invalid_argument("--scale-distance/--scale-azimuth: a scale point is seen in < 2 images");
  }
  return t;
}

Project MakeHeikkinenProject(const HeikkinenScenario& s, const HeikkinenTruth& truth, std::mt19937_64& rng,
                             HeikkinenTruth* with_gross) {
  Project p;
  p.camera = SceneCamera(s);
  p.model = s.model;
  p.rotation_order = s.order;
  const double sigma_px = s.noise_px > 0.0 ? s.noise_px : 1.0;
  p.sigma_px = sigma_px;
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u11(-1.0, 1.0), u01(0.0, 1.0);
  static const char* kIds[2] = {"I", "II"};
  for (int b = 0; b < s.blocks; ++b) {
    BlockSpec bs;
    bs.id = kIds[b];
    bs.circular = true;
    bs.omega_deg = RadToDeg(truth.blocks[b][0]) + s.perturb_angles_deg * u11(rng);
    bs.phi_deg = RadToDeg(truth.blocks[b][1]) + s.perturb_angles_deg * u11(rng);
    bs.kappa_deg = RadToDeg(truth.blocks[b][2]) + s.perturb_angles_deg * u11(rng);
    bs.radius_m = truth.blocks[b][3] + s.perturb_radius_m * u11(rng);
    if (s.alpha_prior_deg > 0.0) bs.prior.alpha_deg = s.alpha_prior_deg;
    for (int i = 0; i < s.images_per_block; ++i) {
      ImageSpec im;
      char id[16];
      std::snprintf(id, sizeof id, "%s-%02d", kIds[b], i);
      im.id = id;
      im.alpha_deg = RadToDeg(truth.alpha_rad[b][i]);
      if (!(b == 0 && i == 0)) {  // alpha of I-00 is the datum
        im.alpha_deg += s.perturb_angles_deg * u11(rng);
        if (s.alpha_prior_deg > 0.0) im.alpha_deg += s.alpha_prior_deg * n01(rng);
      }
      bs.images.push_back(im);
    }
    p.blocks.push_back(bs);
  }
  for (size_t k = 0; k < truth.points.size(); ++k) {
    PointSpec pt;
    pt.id = truth.point_ids[k];
    pt.has_xyz = true;
    for (int c = 0; c < 3; ++c) pt.xyz_m[c] = truth.points[k][c] + s.perturb_points_m * u11(rng);
    p.points.push_back(pt);
  }
  if (with_gross) with_gross->gross.clear();
  for (int b = 0; b < s.blocks; ++b) {
    for (int i = 0; i < s.images_per_block; ++i) {
      const Pose<double> pose = CircularPose(truth.blocks[b][0], truth.blocks[b][1], truth.blocks[b][2],
                                             truth.blocks[b][3], 0.0, truth.alpha_rad[b][i], 0.0, 0.0, s.order);
      for (size_t k = 0; k < truth.points.size(); ++k) {
        double u, v;
        if (!Visible(p.camera, pose, truth.points[k].data(), &u, &v)) continue;
        ObservationSpec o;
        o.image = p.blocks[b].images[i].id;
        o.point = truth.point_ids[k];
        o.u_px = u + s.noise_px * n01(rng);
        o.v_px = v + s.noise_px * n01(rng);
        o.sigma_px = sigma_px;
        bool gross = false;
        if (s.gross_fraction > 0.0 && u01(rng) < s.gross_fraction) {
          const double mag = (s.gross_min_sigma + (s.gross_max_sigma - s.gross_min_sigma) * u01(rng)) * sigma_px;
          const double ang = 2.0 * kPi * u01(rng);
          o.u_px += mag * std::cos(ang);
          o.v_px += mag * std::sin(ang);
          gross = true;
        }
        if (with_gross) with_gross->gross.push_back(gross);
        p.observations.push_back(o);
      }
    }
  }
  DistanceSpec d;
  d.from = "S1";
  d.to = "S2";
  d.d_m = s.scale_length_m;
  d.sigma_m = s.scale_sigma_m;
  p.distances.push_back(d);
  return p;
}

HeikkinenSummary RunHeikkinen(const HeikkinenScenario& s, bool quiet) {
  s.Check();
  HeikkinenSummary sum;
  sum.scenario = s;
  const HeikkinenTruth truth = MakeHeikkinenScene(s);
  const int nb = s.blocks, ni = s.images_per_block, np = static_cast<int>(truth.points.size());

  // Formal precision at the truth: noise-free observations, cofactors with the observations' sigma.
  {
    HeikkinenScenario clean = s;
    clean.noise_px = 0.0;
    clean.perturb_angles_deg = clean.perturb_radius_m = clean.perturb_points_m = 0.0;
    clean.gross_fraction = 0.0;
    std::mt19937_64 rng0(s.seed);
    Project p = MakeHeikkinenProject(clean, truth, rng0, nullptr);
    const double sig = s.noise_px > 0.0 ? s.noise_px : 1.0;
    for (ObservationSpec& o : p.observations) o.sigma_px = sig;
    p.sigma_px = sig;
    if (s.alpha_prior_deg > 0.0)
      for (BlockSpec& b : p.blocks) b.prior.alpha_deg = s.alpha_prior_deg;
    Adjustment adj(std::move(p));
    adj.ComputeStatistics();
    sum.observations = static_cast<int>(adj.project().observations.size());
    sum.unknowns = adj.statistics().unknowns;
    for (int b = 0; b < nb; ++b) {
      BlockSpread f;
      f.id = adj.project().blocks[b].id;
      double* bp = adj.block_params(b);
      f.omega_deg = RadToDeg(adj.CofactorSigma(bp, 0));
      f.phi_deg = RadToDeg(adj.CofactorSigma(bp, 1));
      f.kappa_deg = RadToDeg(adj.CofactorSigma(bp, 2));
      f.radius_mm = 1000.0 * adj.CofactorSigma(bp, 3);
      double sa = 0.0;
      int na = 0;
      for (int i = 0; i < ni; ++i) {
        if (b == 0 && i == 0) continue;
        sa += RadToDeg(adj.CofactorSigma(adj.image_params(b, i), 0));
        ++na;
      }
      f.alpha_mean_deg = sa / na;
      sum.formal.push_back(f);
    }
    // Formal point precision per distance bin (filled below with the Monte-Carlo bins).
    sum.points_by_distance.clear();
    const double edges[5] = {s.min_distance_m, 5.0, 8.0, 11.0, s.max_distance_m};
    for (int k = 0; k < 4; ++k) {
      HeikkinenSummary::Bin bin;
      bin.from = edges[k];
      bin.to = edges[k + 1];
      sum.points_by_distance.push_back(bin);
    }
    for (int k = 0; k < s.points; ++k) {
      const double d = std::hypot(truth.points[k][0], truth.points[k][2]);
      const Eigen::Matrix3d q = adj.PointCofactor(k);
      const double f = (std::sqrt(q(0, 0)) + std::sqrt(q(1, 1)) + std::sqrt(q(2, 2))) / 3.0;
      for (auto& bin : sum.points_by_distance)
        if (d >= bin.from && d < bin.to + 1e-9) {
          bin.formal_mean_m += f;
          ++bin.n;
          break;
        }
    }
    for (auto& bin : sum.points_by_distance)
      if (bin.n) bin.formal_mean_m /= bin.n;
  }

  // Monte-Carlo.
  std::mt19937_64 rng(s.seed * 1000003ULL + 17);
  std::vector<std::array<double, 4>> sq(nb, {0, 0, 0, 0});
  std::vector<std::vector<double>> sq_alpha(nb, std::vector<double>(ni, 0.0));
  std::vector<std::array<double, 3>> sq_point(np, {0, 0, 0});
  double sigma0_sum = 0.0, seconds = 0.0;
  for (int run = 0; run < s.runs; ++run) {
    HeikkinenTruth gross;
    Project p = MakeHeikkinenProject(s, truth, rng, &gross);
    AdjustOptions opt;
    opt.statistics = s.snoop;
    opt.numeric_rank_check = false;
    opt.staged_fallback = s.staged_fallback;
    const auto t0 = std::chrono::steady_clock::now();
    Adjustment adj(std::move(p), opt);
    SolveReport rep = adj.Solve();
    if (rep.converged && s.snoop) adj.Snoop();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++sum.runs_done;
    if (rep.staged) ++sum.staged;
    if (!rep.converged) continue;
    ++sum.converged;
    // sigma0 from the final cost (cost = 0.5 sum e^2), in pixels (e is whitened by sigma = noise).
    int rows = 0;
    for (const Term& t : adj.terms())
      if (t.active) rows += t.rows;
    double cost = 0.0;
    adj.problem().Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
    const int unknowns = adj.reduced_size() + 3 * adj.num_eliminated_points();
    const double s0 = std::sqrt(2.0 * cost / (rows - unknowns)) * (s.noise_px > 0.0 ? s.noise_px : 1.0);
    sigma0_sum += s0;
    // Right minimum: every block parameter and alpha within 10 formal sigmas (plus 1e-9) of the truth.
    bool right = true;
    for (int b = 0; b < nb; ++b) {
      const double* bp = adj.block_params(b);
      const double tol[4] = {DegToRad(sum.formal[b].omega_deg), DegToRad(sum.formal[b].phi_deg),
                             DegToRad(sum.formal[b].kappa_deg), 1e-3 * sum.formal[b].radius_mm};
      for (int k = 0; k < 4; ++k) {
        const double err = k < 3 ? WrapPi(bp[k] - truth.blocks[b][k]) : bp[k] - truth.blocks[b][k];
        sq[b][k] += err * err;
        if (std::abs(err) > 10.0 * tol[k] + 1e-9) right = false;
      }
      for (int i = 0; i < ni; ++i) {
        const double err = WrapPi(adj.image_params(b, i)[0] - truth.alpha_rad[b][i]);
        sq_alpha[b][i] += err * err;
        if (std::abs(err) > 10.0 * DegToRad(sum.formal[b].alpha_mean_deg) * 3.0 + 1e-9) right = false;
      }
    }
    if (right) ++sum.right_minimum;
    for (int k = 0; k < np; ++k)
      for (int c = 0; c < 3; ++c) {
        const double err = adj.point_params(k)[c] - truth.points[k][c];
        sq_point[k][c] += err * err;
      }
    if (s.snoop) {
      for (const Term& t : adj.terms()) {
        if (t.kind != TermKind::kImage) continue;
        const bool g = gross.gross[t.index];
        if (g) {
          ++sum.gross_total;
          if (!t.active) ++sum.gross_rejected;
        } else {
          ++sum.good_total;
          if (!t.active) ++sum.good_rejected;
        }
      }
    }
    if (!quiet && (run + 1) % 10 == 0) std::cerr << "  run " << run + 1 << "/" << s.runs << "\n";
  }
  const int n = std::max(sum.converged, 1);
  for (int b = 0; b < nb; ++b) {
    BlockSpread sp;
    sp.id = sum.formal[b].id;
    sp.omega_deg = RadToDeg(std::sqrt(sq[b][0] / n));
    sp.phi_deg = RadToDeg(std::sqrt(sq[b][1] / n));
    sp.kappa_deg = RadToDeg(std::sqrt(sq[b][2] / n));
    sp.radius_mm = 1000.0 * std::sqrt(sq[b][3] / n);
    double sa = 0.0;
    int na = 0;
    for (int i = 0; i < ni; ++i) {
      if (b == 0 && i == 0) continue;
      sa += RadToDeg(std::sqrt(sq_alpha[b][i] / n));
      ++na;
    }
    sp.alpha_mean_deg = sa / na;
    sum.spread.push_back(sp);
  }
  sum.sigma0_mean = sigma0_sum / n;
  sum.seconds_per_run = seconds / std::max(sum.runs_done, 1);
  // Point precision against distance: bins and a second-order fit (Fig. 7).
  Eigen::MatrixXd a(s.points, 3);
  Eigen::VectorXd y(s.points);
  for (auto& bin : sum.points_by_distance) bin.std_mean_m = 0.0;
  std::vector<int> counts(sum.points_by_distance.size(), 0);
  for (int k = 0; k < s.points; ++k) {
    const double d = std::hypot(truth.points[k][0], truth.points[k][2]);
    const double st = (std::sqrt(sq_point[k][0] / n) + std::sqrt(sq_point[k][1] / n) + std::sqrt(sq_point[k][2] / n)) / 3.0;
    a(k, 0) = 1.0;
    a(k, 1) = d;
    a(k, 2) = d * d;
    y(k) = st;
    for (size_t bi = 0; bi < sum.points_by_distance.size(); ++bi) {
      auto& bin = sum.points_by_distance[bi];
      if (d >= bin.from && d < bin.to + 1e-9) {
        bin.std_mean_m += st;
        ++counts[bi];
        break;
      }
    }
  }
  for (size_t bi = 0; bi < counts.size(); ++bi)
    if (counts[bi]) sum.points_by_distance[bi].std_mean_m /= counts[bi];
  const Eigen::Vector3d c = a.colPivHouseholderQr().solve(y);
  sum.fit_c0 = c(0);
  sum.fit_c1 = c(1);
  sum.fit_c2 = c(2);
  return sum;
}

namespace {
// Thesis Tables 1 and 2: dω, dφ, dκ (deg), dr (mm), dᾱ (deg) at σ = 0.5, 0.2, 0.05, 0.02 px.
const double kNoise[4] = {0.5, 0.2, 0.05, 0.02};
const double kTable[2][4][5] = {
    {{0.02385, 0.02926, 0.02060, 1.13253, 0.00752},
     {0.01183, 0.01173, 0.01016, 0.47376, 0.00349},
     {0.00314, 0.00349, 0.00269, 0.10728, 0.00080},
     {0.00114, 0.00122, 0.00098, 0.04490, 0.00033}},
    {{0.03340, 0.03202, 0.03001, 1.06836, 0.04481},
     {0.01639, 0.01633, 0.01473, 0.55887, 0.01948},
     {0.00434, 0.00472, 0.00390, 0.13908, 0.00531},
     {0.00158, 0.00164, 0.00142, 0.05589, 0.00189}}};
}  // namespace

std::string SummaryText(const HeikkinenSummary& sum) {
  std::ostringstream o;
  const HeikkinenScenario& s = sum.scenario;
  char line[512];
  std::snprintf(line, sizeof line,
                "heikkinen: %d runs, noise %.3f px, %d points + 2 scale points, %d x %d images, r = %.3f m, model %s, "
                "order %s%s\n",
                s.runs, s.noise_px, s.points, s.blocks, s.images_per_block, s.radius_m, ModelName(s.model),
                s.order == RotationOrder::kBlockThenImage ? "eq28 (R0*M)" : "eq30 (M*R0)",
                s.alpha_prior_deg > 0 ? (" alpha prior " + std::to_string(s.alpha_prior_deg) + " deg").c_str() : "");
  o << line;
  std::snprintf(line, sizeof line, "image points %d, unknowns %d, converged %d/%d (staged %d), right minimum %d/%d\n",
                sum.observations, sum.unknowns, sum.converged, sum.runs_done, sum.staged, sum.right_minimum,
                sum.runs_done);
  o << line;
  int level = -1;
  for (int k = 0; k < 4; ++k)
    if (std::abs(s.noise_px - kNoise[k]) < 1e-9) level = k;
  for (size_t b = 0; b < sum.spread.size(); ++b) {
    const BlockSpread& m = sum.spread[b];
    const BlockSpread& f = sum.formal[b];
    const double ours[5] = {m.omega_deg, m.phi_deg, m.kappa_deg, m.radius_mm, m.alpha_mean_deg};
    const double formal[5] = {f.omega_deg, f.phi_deg, f.kappa_deg, f.radius_mm, f.alpha_mean_deg};
    o << "Block " << m.id << " (Table " << b + 1 << ")   domega(deg)  dphi(deg)  dkappa(deg)  dr(mm)   dalpha(deg)\n";
    auto row = [&](const char* name, const double* v) {
      std::snprintf(line, sizeof line, "  %-16s %10.5f %10.5f %10.5f %10.5f %10.5f\n", name, v[0], v[1], v[2], v[3], v[4]);
      o << line;
    };
    row("Monte-Carlo", ours);
    row("formal", formal);
    double ratio_f[5];
    for (int k = 0; k < 5; ++k) ratio_f[k] = formal[k] > 0 ? ours[k] / formal[k] : 0.0;
    row("MC / formal", ratio_f);
    if (level >= 0 && b < 2) {
      row("thesis", kTable[b][level]);
      double ratio[5];
      for (int k = 0; k < 5; ++k) ratio[k] = ours[k] / kTable[b][level][k];
      row("ours / thesis", ratio);
    }
  }
  std::snprintf(line, sizeof line, "sigma0 mean %.5f px (injected %.5f px, ratio %.4f)\n", sum.sigma0_mean, s.noise_px,
                s.noise_px > 0 ? sum.sigma0_mean / s.noise_px : 0.0);
  o << line;
  o << "point std (mean of X, Y, Z) by horizontal distance from the centre:\n";
  for (const auto& bin : sum.points_by_distance) {
    std::snprintf(line, sizeof line, "  %5.1f-%5.1f m: n %3d  Monte-Carlo %.5f m  formal %.5f m\n", bin.from, bin.to,
                  bin.n, bin.std_mean_m, bin.formal_mean_m);
    o << line;
  }
  std::snprintf(line, sizeof line, "  fit: std(d) = %.3e + %.3e d + %.3e d^2 (m)\n", sum.fit_c0, sum.fit_c1, sum.fit_c2);
  o << line;
  if (s.snoop) {
    std::snprintf(line, sizeof line, "data snooping: gross errors rejected %ld/%ld (%.2f%%), good rejected %ld/%ld (%.3f%%)\n",
                  sum.gross_rejected, sum.gross_total, 100.0 * sum.gross_rejected / std::max(1L, sum.gross_total),
                  sum.good_rejected, sum.good_total, 100.0 * sum.good_rejected / std::max(1L, sum.good_total));
    o << line;
  }
  std::snprintf(line, sizeof line, "seconds per run %.4f\n", sum.seconds_per_run);
  o << line;
  return o.str();
}

std::string SummaryJson(const HeikkinenSummary& sum) {
  using nlohmann::json;
  const HeikkinenScenario& s = sum.scenario;
  json doc;
  doc["format"] = "cib-simulation/1";
  doc["scenario"] = "heikkinen";
  doc["runs"] = s.runs;
  doc["seed"] = s.seed;
  doc["noise_px"] = s.noise_px;
  doc["model"] = ModelName(s.model);
  doc["rotation_order"] = s.order == RotationOrder::kBlockThenImage ? "eq28" : "eq30";
  doc["alpha_prior_deg"] = s.alpha_prior_deg;
  doc["blocks"] = json::array();
  auto spread = [](const BlockSpread& b) {
    return json{{"omega", b.omega_deg}, {"phi", b.phi_deg}, {"kappa", b.kappa_deg}, {"radius_mm", b.radius_mm},
                {"alpha_mean", b.alpha_mean_deg}};
  };
  for (size_t b = 0; b < sum.spread.size(); ++b)
    doc["blocks"].push_back({{"id", sum.spread[b].id}, {"std", spread(sum.spread[b])}, {"formal", spread(sum.formal[b])}});
  doc["sigma0_mean"] = sum.sigma0_mean;
  doc["points_by_distance"] = json::array();
  for (const auto& bin : sum.points_by_distance)
    doc["points_by_distance"].push_back(
        {{"from", bin.from}, {"to", bin.to}, {"std_mean_m", bin.std_mean_m}, {"formal_mean_m", bin.formal_mean_m}, {"n", bin.n}});
  doc["points_fit"] = {sum.fit_c0, sum.fit_c1, sum.fit_c2};
  doc["converged"] = sum.converged;
  doc["right_minimum"] = sum.right_minimum;
  doc["staged"] = sum.staged;
  doc["image_points"] = sum.observations;
  doc["unknowns"] = sum.unknowns;
  if (s.snoop)
    doc["snooping"] = {{"gross_total", sum.gross_total}, {"gross_rejected", sum.gross_rejected},
                       {"good_total", sum.good_total}, {"good_rejected", sum.good_rejected}};
  doc["seconds_per_run"] = sum.seconds_per_run;
  return doc.dump(1);
}

}  // namespace cib::adjust
