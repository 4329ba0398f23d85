#include "block_adjuster.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "adjust/adjustment.h"
#include "adjust/report.h"

namespace cib::station {

namespace {

// Sigma of a radius measured with a tape on the bar (m): the scale when no distance is seen.
constexpr double kRadiusPriorSigmaM = 0.002;

// The project restricted to some blocks (project::Restrict), with the station's knowledge added:
// every alpha to the drive's accuracy (WithAlphaPriors), and the radius taped on the bar when nothing
// else gives the scale.
project::Project Restricted(const project::Project& p, const std::vector<std::string>& block_ids,
                            double alpha_prior_deg) {
  project::Project out = WithAlphaPriors(project::Restrict(p, block_ids), alpha_prior_deg);
  // A block seen alone may not see the scale bar: then its scale comes from the radius measured on
  // the station (its initial value as a weighted observation, thesis 7.2), and the result says so.
  bool control = false;
  for (const project::PointSpec& pt : out.points) control |= pt.control;
  if (out.distances.empty() && !control)
    for (project::BlockSpec& b : out.blocks)
      if (b.circular && !b.prior.radius_m) b.prior.radius_m = kRadiusPriorSigmaM;
  return out;
}

// Why a block adjusted alone has few points, in words: its camera moves along its own lines of sight
// (the bar turns it tangentially and it looks tangentially), so the rays of a target farther than a
// few metres meet at a fraction of a degree, and the measurement left those targets out (its
// points_left_out); the other block sees them from across the station.
std::string WeakIntersections(const nlohmann::json& measurement, const std::vector<std::string>& block_ids) {
  if (block_ids.size() != 1 || !measurement.is_object()) return "";
  int weak = 0;
  for (const nlohmann::json& p : measurement.value("points_left_out", nlohmann::json::array()))
    weak += p.value("why", "").rfind("rays meet at less than", 0) == 0;
  if (weak == 0) return "";
  std::ostringstream m;
  m << "; block " << block_ids[0] << " alone cannot fix the scene: its camera moves along its own lines of sight, so "
    << "the rays of " << weak << " farther targets meet at less than 1 deg and wait for the other block, which sees "
    << "them from across the station";
  return m.str();
}

}  // namespace

project::Project WithoutAlphaPriors(project::Project project) {
  for (project::BlockSpec& b : project.blocks) b.prior.alpha_deg.reset();
  return project;
}

project::Project WithAlphaPriors(project::Project project, double sigma_deg) {
  if (sigma_deg <= 0) return project;
  for (project::BlockSpec& b : project.blocks)
    if (b.circular) b.prior.alpha_deg = sigma_deg;
  return project;
}

BlockSolution AdjustBlocks(const project::Project& project, const std::vector<std::string>& block_ids,
                           const project::Result* warm_start, double alpha_prior_deg, const AdjustProgress& progress,
                           const std::string& report_dir, const nlohmann::json& measurement, bool alpha_covariance) {
  using namespace cib::adjust;
  const auto t0 = std::chrono::steady_clock::now();
  const int kSteps = report_dir.empty() ? 4 : 5;
  auto step = [&](int k, const char* what) {
    if (progress) progress(k, kSteps, what);
  };
  BlockSolution s;
  for (const std::string& b : block_ids) s.blocks += (s.blocks.empty() ? "" : "+") + b;
  step(0, "building the problem");
  Project p = Restricted(project, block_ids, alpha_prior_deg);
  // Say what is missing rather than what the project format refuses ("blocks: must not be empty").
  if (p.blocks.empty() || p.observations.empty())
    throw std::runtime_error(s.blocks + ": nothing to adjust: no target was measured in two or more of its images "
                             "with rays that intersect (a far target seen in one block only is adjusted once "
                             "block II is complete)");
  const bool scale_from_radius = p.distances.empty();
  project::ValidateProject(p);
  if (warm_start) project::ApplyWarmStart(*warm_start, &p);
  AdjustOptions options;
  options.snooping = true;
  Adjustment adj(std::move(p), options);
  step(1, "solving");
  SolveReport rep = adj.Solve();
  step(2, "data snooping");
  if (rep.converged) adj.Snoop();
  step(3, "statistics and result");
  s.result = adj.MakeResult(rep);
  if (alpha_covariance) {
    std::vector<std::pair<const double*, int>> coords;
    const Project& pr = adj.project();
    for (size_t b = 0; b < pr.blocks.size(); ++b)
      if (pr.blocks[b].circular)
        for (size_t i = 0; i < pr.blocks[b].images.size(); ++i) {
          s.alpha_images.push_back(pr.blocks[b].images[i].id);
          coords.push_back({adj.image_params(static_cast<int>(b), static_cast<int>(i)), 0});
        }
    const Eigen::MatrixXd c = adj.ReducedCovariance(coords) * (RadToDeg(1.0) * RadToDeg(1.0));
    s.alpha_covariance_deg2.assign(coords.size(), std::vector<double>(coords.size()));
    for (size_t i = 0; i < coords.size(); ++i)
      for (size_t j = 0; j < coords.size(); ++j) s.alpha_covariance_deg2[i][j] = c(static_cast<int>(i), static_cast<int>(j));
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.converged = s.result.converged;
  s.iterations = s.result.iterations;
  s.sigma0 = s.result.sigma0;
  s.redundancy = s.result.redundancy;
  double sum = 0;
  for (const project::PointResult& pt : s.result.points) {
    const double q = std::sqrt(pt.sigma_m[0] * pt.sigma_m[0] + pt.sigma_m[1] * pt.sigma_m[1] + pt.sigma_m[2] * pt.sigma_m[2]);
    sum += q;
    s.max_point_sigma_m = std::max(s.max_point_sigma_m, q);
  }
  s.n_points = static_cast<int>(s.result.points.size());
  if (s.n_points) s.mean_point_sigma_m = sum / s.n_points;
  for (const project::ObservationResult& o : s.result.observations) {
    ++s.n_observations;
    if (o.rejected) ++s.n_rejected;
  }
  std::ostringstream m;
  m << s.blocks << ": " << (s.converged ? "converged" : "NOT converged") << " in " << s.iterations << " iterations, sigma0 "
    << s.sigma0 << ", " << s.n_points << " points, " << s.n_observations << " observations, " << s.n_rejected
    << " rejected, mean point sigma " << s.mean_point_sigma_m * 1000.0 << " mm"
    << (scale_from_radius ? " (scale from the radius prior: no distance seen)" : "") << WeakIntersections(measurement, block_ids);
  if (!report_dir.empty()) {
    step(4, "report and plots");
    const auto t_report = std::chrono::steady_clock::now();
    try {
      s.report_files = WriteReport(adj, rep, report_dir);
    } catch (const std::exception& e) {
      s.report_error = e.what();
      m << "; plots not written: " << e.what();
    }
    s.report_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_report).count();
  }
  s.message = m.str();
  if (progress) progress(kSteps, kSteps, "done");
  return s;
}

}  // namespace cib::station
