#include "block_adjuster.h"

#include <chrono>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include "adjust/adjustment.h"
#include "adjust/report.h"

namespace cib::station {
using nlohmann::json;

namespace {

// Sigma of a radius measured with a tape on the bar (m): the scale when no distance is seen.
constexpr double kRadiusPriorSigmaM = 0.002;

// The project restricted to some blocks: their images, the observations of those images, the
// points those observations see, and the distances between such points.
json Restrict(const json& project, const std::vector<std::string>& block_ids, double alpha_prior_deg) {
  json out = project;
  const std::set<std::string> keep(block_ids.begin(), block_ids.end());
  std::set<std::string> images;
  out["blocks"] = json::array();
  for (const json& b : project.at("blocks")) {
    if (!keep.count(b.at("id").get<std::string>())) continue;
    if (b.value("images", json::array()).empty()) continue;
    for (const json& im : b.at("images")) images.insert(im.at("id").get<std::string>());
    out["blocks"].push_back(b);
    if (alpha_prior_deg > 0 && b.value("type", "circular") == "circular") out["blocks"].back()["prior"]["alpha"] = alpha_prior_deg;
  }
  out["observations"] = json::array();
  std::set<std::string> points;
  for (const json& o : project.value("observations", json::array()))
    if (images.count(o.at("image").get<std::string>())) {
      out["observations"].push_back(o);
      points.insert(o.at("point").get<std::string>());
    }
  out["points"] = json::array();
  for (const json& p : project.value("points", json::array()))
    if (points.count(p.at("id").get<std::string>()) || p.contains("sigma")) out["points"].push_back(p);
  out["distances"] = json::array();
  for (const json& d : project.value("distances", json::array()))
    if (points.count(d.at("from").get<std::string>()) && points.count(d.at("to").get<std::string>()))
      out["distances"].push_back(d);
  out.erase("measurement");  // per-frame quality records are not part of the adjustment's input
  // A block seen alone may not see the scale bar: then its scale comes from the radius measured on
  // the station (its initial value as a weighted observation, thesis 7.2), and the result says so.
  bool control = false;
  for (const json& p : out["points"]) control |= p.contains("sigma");
  if (out["distances"].empty() && !control)
    for (json& b : out["blocks"])
      if (b.value("type", "circular") == "circular" && !(b.contains("prior") && b["prior"].contains("radius")))
        b["prior"]["radius"] = kRadiusPriorSigmaM;
  return out;
}

// Why a block adjusted alone has few points, in words: its camera moves along its own lines of sight
// (the bar turns it tangentially and it looks tangentially), so the rays of a target farther than a
// few metres meet at a fraction of a degree, and the measurement left those targets out (its
// points_left_out); the other block sees them from across the station.
std::string WeakIntersections(const json& project, const std::vector<std::string>& block_ids) {
  if (block_ids.size() != 1 || !project.contains("measurement")) return "";
  int weak = 0;
  for (const json& p : project["measurement"].value("points_left_out", json::array()))
    weak += p.value("why", "").rfind("rays meet at less than", 0) == 0;
  if (weak == 0) return "";
  std::ostringstream m;
  m << "; block " << block_ids[0] << " alone cannot fix the scene: its camera moves along its own lines of sight, so "
    << "the rays of " << weak << " farther targets meet at less than 1 deg and wait for the other block, which sees "
    << "them from across the station";
  return m.str();
}

}  // namespace

BlockSolution AdjustBlocks(const json& project, const std::vector<std::string>& block_ids, const json* warm_start,
                           double alpha_prior_deg, const AdjustProgress& progress, const std::string& report_dir) {
  using namespace cib::adjust;
  const auto t0 = std::chrono::steady_clock::now();
  const int kSteps = report_dir.empty() ? 4 : 5;
  auto step = [&](int k, const char* what) {
    if (progress) progress(k, kSteps, what);
  };
  BlockSolution s;
  for (const std::string& b : block_ids) s.blocks += (s.blocks.empty() ? "" : "+") + b;
  step(0, "building the problem");
  const json restricted = Restrict(project, block_ids, alpha_prior_deg);
  // Say what is missing rather than what the project format refuses ("blocks: must not be empty").
  if (restricted["blocks"].empty() || restricted["observations"].empty())
    throw std::runtime_error(s.blocks + ": nothing to adjust: no target was measured in two or more of its images "
                             "with rays that intersect (a far target seen in one block only is adjusted once "
                             "block II is complete)");
  const bool scale_from_radius = restricted["distances"].empty();
  Project p = ParseProject(restricted.dump());
  if (warm_start) Adjustment::ApplyWarmStart(&p, warm_start->dump());
  AdjustOptions options;
  options.snooping = true;
  Adjustment adj(std::move(p), options);
  step(1, "solving");
  SolveReport rep = adj.Solve();
  step(2, "data snooping");
  if (rep.converged) adj.Snoop();
  step(3, "statistics and result");
  s.result = json::parse(adj.ResultJson(rep));
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.converged = s.result.value("converged", false);
  s.iterations = s.result.value("iterations", 0);
  s.sigma0 = s.result.value("sigma0", 0.0);
  s.redundancy = s.result.value("redundancy", 0);
  double sum = 0;
  for (const json& pt : s.result.value("points", json::array())) {
    ++s.n_points;
    if (pt.contains("sigma") && pt["sigma"].is_array() && pt["sigma"].size() == 3) {
      double q = 0;
      for (const json& v : pt["sigma"]) q += v.get<double>() * v.get<double>();
      sum += std::sqrt(q);
    }
  }
  if (s.n_points) s.mean_point_sigma_m = sum / s.n_points;
  for (const json& o : s.result.value("observations", json::array())) {
    ++s.n_observations;
    if (o.value("rejected", false)) ++s.n_rejected;
  }
  std::ostringstream m;
  m << s.blocks << ": " << (s.converged ? "converged" : "NOT converged") << " in " << s.iterations << " iterations, sigma0 "
    << s.sigma0 << ", " << s.n_points << " points, " << s.n_observations << " observations, " << s.n_rejected
    << " rejected, mean point sigma " << s.mean_point_sigma_m * 1000.0 << " mm"
    << (scale_from_radius ? " (scale from the radius prior: no distance seen)" : "") << WeakIntersections(project, block_ids);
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
