// Solving: Levenberg-Marquardt in Ceres with a Schur linear solver (points eliminated first, eq.
// 36-37), chosen by the size of the reduced system; the staged release of thesis 6.1 when the
// direct solve fails; data snooping (thesis 6.4.2) by iterative rejection.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <glog/logging.h>

#include "adjustment.h"
#include "free_image_rotation.h"
#include "statistics.h"

namespace cib::adjust {

namespace {
double NormalQuantileTwoSided(double alpha) {
  // Inverse of erfc by bisection: P(|z| > k) = erfc(k / sqrt 2) = alpha. alpha = 0.001 -> 3.2905.
  double lo = 0.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (std::erfc(mid / std::sqrt(2.0)) > alpha) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}
}  // namespace

SolveReport Adjustment::RunCeres(int max_iterations) {
  const auto t0 = std::chrono::steady_clock::now();
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.max_num_iterations = max_iterations;
  o.function_tolerance = options_.function_tolerance;
  o.parameter_tolerance = options_.parameter_tolerance;
  o.gradient_tolerance = 1e-16;
  o.num_threads = options_.num_threads;
  o.minimizer_progress_to_stdout = options_.verbose;
  o.logging_type = options_.verbose ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  // Schur ordering: eliminated points first, everything else second.
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  bool any_elim = false;
  for (const ParamBlock& pb : params_) {
    ordering->AddElementToGroup(pb.data, pb.eliminated ? 0 : 1);
    any_elim |= pb.eliminated;
  }
  if (any_elim) {
    o.linear_solver_ordering = ordering;
    if (n_reduced_ <= 1500 ||
        !ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)) {
      o.linear_solver_type = ceres::DENSE_SCHUR;
    } else {
      o.linear_solver_type = ceres::SPARSE_SCHUR;
      o.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    }
  } else {
    o.linear_solver_type = ceres::DENSE_QR;
  }
  // Ceres reports failed evaluations (a point behind a camera during a bad step) through glog;
  // the trust region handles them, so they are not errors for us unless verbose.
  if (!options_.verbose) FLAGS_minloglevel = google::GLOG_FATAL;
  ceres::Solver::Summary summary;
  ceres::Solve(o, problem_.get(), &summary);
  SolveReport rep;
  rep.converged = summary.termination_type == ceres::CONVERGENCE && summary.IsSolutionUsable();
  rep.iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
  rep.initial_cost = summary.initial_cost;
  rep.final_cost = summary.final_cost;
  rep.message = summary.message;
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

SolveReport Adjustment::RunMinimizer(int max_iterations) {
  bool own = options_.minimizer == AdjustOptions::Minimizer::kSchurLm;
  if (options_.minimizer == AdjustOptions::Minimizer::kAuto)
    own = static_cast<int>(project_.observations.size()) >= options_.schur_lm_min_observations && n_eliminated_ > 0;
  return own ? RunSchurLm(max_iterations) : RunCeres(max_iterations);
}

// Levenberg-Marquardt on the Schur structure: each iteration assembles N11, N22_j, N21_j and the
// gradient once (StatisticsEngine::Assemble), then solves damped steps (eq. 36, 37) until one lowers
// the cost. Same whitened residuals and free coordinates as the Ceres problem.
SolveReport Adjustment::RunSchurLm(int max_iterations) {
  const auto t0 = std::chrono::steady_clock::now();
  SolveReport rep;
  std::vector<double> saved;
  auto snapshot = [&]() {
    saved.clear();
    for (const ParamBlock& pb : params_)
      for (int l = 0; l < pb.size; ++l) saved.push_back(pb.data[l]);
  };
  auto restore = [&]() {
    size_t k = 0;
    for (const ParamBlock& pb : params_)
      for (int l = 0; l < pb.size; ++l) pb.data[l] = saved[k++];
  };
  auto cost_now = [&](double* cost) {
    double c = 0.0, e[3];
    std::vector<const double*> pars;
    for (const Term& t : terms_) {
      if (!t.active) continue;
      pars.assign(t.blocks.begin(), t.blocks.end());
      if (!t.cost->Evaluate(pars.data(), e, nullptr)) return false;
      for (int r = 0; r < t.rows; ++r) c += 0.5 * e[r] * e[r];
    }
    *cost = c;
    return std::isfinite(c);
  };
  StatisticsEngine& engine = Engine();
  engine.Assemble();
  double cost = engine.cost();
  rep.initial_cost = cost;
  double lambda = 1e-4;
  int it = 0;
  for (; it < max_iterations; ++it) {
    bool accepted = false;
    for (int tries = 0; tries < 30 && !accepted; ++tries) {
      Eigen::VectorXd dx1;
      std::vector<Eigen::Vector3d> dx2;
      if (!engine.SolveStep(lambda, &dx1, &dx2)) {
        lambda *= 10.0;
        continue;
      }
      snapshot();
      double step2 = 0.0, x2 = 0.0;
      for (const ParamBlock& pb : params_) {
        double delta[6] = {0, 0, 0, 0, 0, 0};
        for (int l = 0; l < pb.size; ++l) {
          if (pb.col[l] < 0) continue;
          const double d = pb.eliminated ? dx2[pb.elim_index](pb.col[l]) : dx1(pb.col[l]);
          step2 += d * d;
          x2 += pb.data[l] * pb.data[l];
          if (pb.local_rotation) delta[l] = d;
          else pb.data[l] += d;
        }
        if (pb.local_rotation) FreeImagePlus(pb.data, delta, pb.data);
      }
      double new_cost;
      if (cost_now(&new_cost) && new_cost <= cost) {
        accepted = true;
        const double rel = (cost - new_cost) / std::max(cost, 1e-300);
        cost = new_cost;
        lambda = std::max(lambda / 3.0, 1e-12);
        if (rel < options_.function_tolerance ||
            std::sqrt(step2) < options_.parameter_tolerance * (std::sqrt(x2) + options_.parameter_tolerance)) {
          rep.converged = true;
        }
      } else {
        restore();
        lambda *= 4.0;
      }
    }
    if (!accepted) {
      // No damped step lowers the cost: at the minimum to machine precision, or stuck.
      rep.converged = lambda > 1e6 && engine.cost() > 0.0 && std::isfinite(engine.cost());
      rep.message = "Schur LM: no step lowers the cost";
      break;
    }
    if (rep.converged) {
      rep.message = "Schur LM: converged";
      ++it;
      break;
    }
    engine.Assemble();
  }
  if (rep.message.empty()) rep.message = "Schur LM: iteration limit";
  rep.iterations = it;
  rep.final_cost = cost;
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

// Thesis 6.1: with poor initial values release the parameter groups one by one: alpha (with the
// points) first, then omega, phi, kappa, then the radii. The other groups are held at their values.
SolveReport Adjustment::SolveStaged() {
  SolveReport total;
  total.staged = true;
  const bool stages[5][4] = {{false, false, false, false},
                             {true, false, false, false},
                             {true, true, false, false},
                             {true, true, true, false},
                             {true, true, true, true}};
  for (int s = 0; s < 5; ++s) {
    Build(stages[s]);
    const SolveReport rep = RunMinimizer(options_.max_iterations);
    total.iterations += rep.iterations;
    total.seconds += rep.seconds;
    if (s == 0) total.initial_cost = rep.initial_cost;
    total.final_cost = rep.final_cost;
    total.converged = rep.converged;
    total.message = rep.message;
  }
  return total;
}

std::vector<double> Adjustment::Values() const {
  std::vector<double> v;
  for (const ParamBlock& pb : params_) v.insert(v.end(), pb.data, pb.data + pb.size);
  return v;
}

// The first active term whose residual cannot be formed or is not finite, named by its field.
std::string Adjustment::EvaluationFailure() const {
  double e[3];
  std::vector<const double*> pars;
  for (const Term& t : terms_) {
    if (!t.active) continue;
    pars.assign(t.blocks.begin(), t.blocks.end());
    const bool ok = t.cost->Evaluate(pars.data(), e, nullptr);
    bool finite = ok;
    for (int r = 0; r < t.rows && finite; ++r) finite = std::isfinite(e[r]);
    if (finite) continue;
    std::string field;
    switch (t.kind) {
      case TermKind::kImage: field = "observations[" + std::to_string(t.index) + "] (" + t.label + ")"; break;
      case TermKind::kDistance: field = "distances[" + std::to_string(t.index) + "] (" + t.label + ")"; break;
      default: field = t.label; break;
    }
    return field + (ok ? ": its residual is not finite" : ": its residual cannot be formed (point behind the camera?)");
  }
  return "";
}

// A finished solve that is no solution: values that are not finite (a step overflowed), a sigma0
// that exploded, or a poor fit whose parameters never left their initial values.
std::string Adjustment::SolutionFailure(const SolveReport& rep, const std::vector<double>& start) const {
  for (const ParamBlock& pb : params_)
    for (int l = 0; l < pb.size; ++l)
      if (!std::isfinite(pb.data[l]))
        return "a step overflowed: " + pb.name + "." + pb.coord_names[l] + " is not finite after " +
               std::to_string(rep.iterations) + " iterations";
  if (!std::isfinite(rep.final_cost)) return "a step overflowed: the cost is not finite";
  const std::string residual = EvaluationFailure();
  if (!residual.empty()) return "at the solution " + residual;
  const std::vector<double> now = Values();
  bool moved = now.size() != start.size();
  for (size_t k = 0; k < now.size() && !moved; ++k) moved = std::abs(now[k] - start[k]) > 1e-12 * (1.0 + std::abs(start[k]));
  char s0[32];
  std::snprintf(s0, sizeof s0, "%.3g", rep.sigma0);
  if (rep.sigma0 > kDivergedSigma0)
    return std::string("diverged: sigma0 = ") + s0 + " after " + std::to_string(rep.iterations) +
           " iterations (the solution does not fit the observations" +
           (moved ? "" : "; no parameter moved from its initial value") + "): check the camera and the initial values";
  if (rep.sigma0 > kPoorFitSigma0 && !moved)
    return std::string("no parameter moved from its initial value and sigma0 = ") + s0 +
           ": the solve made no progress (check the camera and the initial values)";
  return "";
}

SolveReport Adjustment::Solve() {
  // Values that cannot be evaluated at the start stop here, named (Ceres would only say "failed").
  const std::string at_start = EvaluationFailure();
  if (!at_start.empty()) {
    SolveReport rep;
    rep.failure = "at the initial values " + at_start;
    rep.message = rep.failure;
    return rep;
  }
  const std::vector<double> start = Values();
  // Keep the starting values in case the direct solve wanders off and the staged one must restart.
  const auto blocks0 = blocks_;
  const auto heights0 = heights_;
  const auto images0 = images_;
  const auto points0 = points_;
  const auto intr0 = intrinsics_;
  // A hard amplitude constraint (per-image waves) is approached from the weighted one: straight at
  // sigma 1e-6 m Levenberg-Marquardt crawls along the circle sqrt(a^2 + b^2) = A.
  SolveReport soft;
  if (amplitude_sigma_ < refraction::kSoftAmplitudeSigma) {
    const double hard = amplitude_sigma_;
    amplitude_sigma_ = refraction::kSoftAmplitudeSigma;
    soft = RunMinimizer(options_.max_iterations);
    amplitude_sigma_ = hard;
  }
  SolveReport rep = RunMinimizer(options_.max_iterations);
  rep.iterations += soft.iterations;
  rep.seconds += soft.seconds;
  // A direct solve "fails" if Ceres did not converge or if the fit is far worse than the given
  // sigmas allow (a wrong local minimum: sigma0 > 10).
  int rows = 0;
  for (const Term& t : terms_)
    if (t.active) rows += t.rows;
  const int unknowns = n_reduced_ + 3 * n_eliminated_;
  const double s0 = rows > unknowns ? std::sqrt(2.0 * rep.final_cost / (rows - unknowns)) : 0.0;
  bool any_circular = false;
  for (const BlockSpec& b : project_.blocks) any_circular |= b.circular;
  if ((!rep.converged || s0 > 10.0) && options_.staged_fallback && any_circular) {
    const auto blocks1 = blocks_;
    const auto heights1 = heights_;
    const auto images1 = images_;
    const auto points1 = points_;
    const auto intr1 = intrinsics_;
    blocks_ = blocks0;
    heights_ = heights0;
    images_ = images0;
    points_ = points0;
    intrinsics_ = intr0;
    SolveReport staged = SolveStaged();
    staged.seconds += rep.seconds;
    if (staged.final_cost <= rep.final_cost || !rep.converged) {
      rep = staged;
    } else {
      blocks_ = blocks1;
      heights_ = heights1;
      images_ = images1;
      points_ = points1;
      intrinsics_ = intr1;
      Build();
    }
  }
  // Rays that cannot be refracted at the solution (a point moved beyond a caustic: several
  // refraction points; the solve used the principal ray) are rejected with their reason and the
  // adjustment is repeated without them.
  for (int round = 0; round < 5 && rep.converged && project_.interface.type != refraction::InterfaceType::kNone &&
                      RejectRays(RayStatuses()) > 0;
       ++round) {
    Build();
    const SolveReport again = RunMinimizer(options_.max_iterations);
    rep.iterations += again.iterations;
    rep.seconds += again.seconds;
    rep.converged = again.converged;
    rep.final_cost = again.final_cost;
    rep.message = again.message;
  }
  {
    int n = 0;
    for (const Term& t : terms_)
      if (t.active) n += t.rows;
    const int redundancy = n - (n_reduced_ + 3 * n_eliminated_);
    rep.sigma0 = redundancy > 0 ? std::sqrt(2.0 * rep.final_cost / redundancy) : 0.0;
  }
  rep.failure = SolutionFailure(rep, start);
  if (!rep.failure.empty()) {
    rep.converged = false;
    rep.message = rep.failure;
  }
  if (options_.statistics && rep.converged) ComputeStatistics();
  return rep;
}

int Adjustment::Snoop() {
  const double k = NormalQuantileTwoSided(options_.snoop_alpha);
  int rejected = 0;
  for (int round = 0; round < options_.max_snoop_rounds; ++round) {
    if (!stats_.valid) ComputeStatistics();
    // Test every image observation row; reject the largest |w| beyond k, and in the same round any
    // other observation above k of a different point whose |w| is at least half the largest (so that
    // many gross errors do not need as many rounds; one per point keeps the test local).
    double wmax = 0.0;
    for (size_t t = 0; t < terms_.size(); ++t)
      if (terms_[t].active && terms_[t].kind == TermKind::kImage)
        wmax = std::max({wmax, std::abs(stats_.w[t][0]), std::abs(stats_.w[t][1])});
    if (wmax <= k) break;
    std::unordered_map<const double*, std::pair<double, int>> best_of_point;
    for (size_t t = 0; t < terms_.size(); ++t) {
      if (!terms_[t].active || terms_[t].kind != TermKind::kImage) continue;
      const double w = std::max(std::abs(stats_.w[t][0]), std::abs(stats_.w[t][1]));
      if (w <= k || w < 0.5 * wmax) continue;
      const double* pt = nullptr;  // the point block (interface and camera blocks may follow it)
      for (const double* b : terms_[t].blocks)
        if (params_[ParamIndex(b)].point >= 0) pt = b;
      auto it = best_of_point.find(pt);
      if (it == best_of_point.end() || it->second.first < w) best_of_point[pt] = {w, static_cast<int>(t)};
    }
    for (const auto& kv : best_of_point) {
      Term& t = terms_[kv.second.second];
      t.active = false;
      problem_->RemoveResidualBlock(t.id);
      engine_.reset();
      ++rejected;
    }
    const SolveReport rep = RunMinimizer(options_.max_iterations);
    stats_.valid = false;
    if (!rep.converged) break;
    ComputeStatistics();
  }
  if (!stats_.valid) ComputeStatistics();
  return rejected;
}

}  // namespace cib::adjust
