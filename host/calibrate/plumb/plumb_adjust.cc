// Plumb-line adjustment: see plumb_adjust.h.
#include "calibrate/plumb/plumb_adjust.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "calibrate/plumb/plumb_line_condition.h"

namespace cib::calibrate::plumb {

using adjust::CameraIntrinsics;

const std::vector<std::string>& PlumbParameterNames() {
  static const std::vector<std::string> kNames = {"k1", "k2", "k3", "p1", "p2"};
  return kNames;
}

std::string PlumbAdjustOptions::Check() const {
  if (estimate.empty()) return "estimate: at least one distortion parameter must be solved";
  for (const auto& e : estimate)
    if (std::find(PlumbParameterNames().begin(), PlumbParameterNames().end(), e) == PlumbParameterNames().end())
      return "estimate: \"" + e + "\" is not one of k1, k2, k3, p1, p2 (plumb lines cannot determine c, cx, cy, a, b)";
  if (!(correlation_warn > 0.0 && correlation_warn < 1.0)) return "correlation_warn: must be in (0, 1)";
  if (min_lines < 2) return "min_lines: must be >= 2";
  return "";
}

std::vector<MeasuredLine> AllLines(const std::vector<ImageLines>& images) {
  std::vector<MeasuredLine> all;
  for (const auto& im : images) all.insert(all.end(), im.lines.begin(), im.lines.end());
  return all;
}

double RadialDistortionPx(const CameraIntrinsics& cam, double r) {
  const double r2 = r * r;
  return r * (cam.k1 * r2 + cam.k2 * r2 * r2 + cam.k3 * r2 * r2 * r2);
}

namespace {

// Power of r0 that scales each parameter (plumb_line_condition.h): k1 r0^2, ..., p r0.
int ScalePower(int i) { return i < 3 ? 2 * (i + 1) : 1; }

double* CameraField(CameraIntrinsics& cam, int i) {
  double* f[5] = {&cam.k1, &cam.k2, &cam.k3, &cam.p1, &cam.p2};
  return f[i];
}

void CheckData(const CameraIntrinsics& camera, const std::vector<MeasuredLine>& lines, const PlumbAdjustOptions& o,
               double r0, double* coverage) {
  const int n = static_cast<int>(lines.size());
  for (const auto& l : lines) {
    if (l.points.size() < 3) throw std::invalid_argument(l.Describe() + ": fewer than 3 points");
    for (const auto& p : l.points)
      if (!(p.sigma_px > 0.0)) throw std::invalid_argument(l.Describe() + ": a point's sigma must be > 0");
  }
  if (n < o.min_lines)
    throw PlumbDataError("only " + std::to_string(n) + " straight line(s) were found (at least " +
                         std::to_string(o.min_lines) +
                         " are needed): photograph about 12 plumb lines or straight edges that run across the whole "
                         "frame, with good contrast against the background");
  int vertical = 0;
  for (const auto& l : lines) vertical += l.vertical ? 1 : 0;
  const int horizontal = n - vertical;
  if (std::min(vertical, horizontal) < 2) {
    throw PlumbDataError(std::string("all ") + std::to_string(n) + " lines run " +
                         (vertical > horizontal ? "vertically" : "horizontally") +
                         " in the images, so the distortion across them is undetermined: turn the camera 90 degrees "
                         "about its axis between exposures (the thesis takes three images with 90 degree rolls) so "
                         "that lines also run " + (vertical > horizontal ? "horizontally" : "vertically"));
  }
  std::vector<double> radii;
  for (const auto& l : lines)
    for (const auto& p : l.points) radii.push_back(std::hypot(p.u_px - camera.cx, p.v_px - camera.cy));
  const size_t k = std::min(radii.size() - 1, static_cast<size_t>(0.98 * radii.size()));
  std::nth_element(radii.begin(), radii.begin() + k, radii.end());
  *coverage = radii[k] / r0;
  if (*coverage < o.min_coverage) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "the lines cover only the centre of the frame (out to %.0f%% of the half-diagonal): the distortion "
                  "is undetermined towards the edges; photograph lines that run through the whole frame, close to "
                  "its edges and corners",
                  100.0 * *coverage);
    throw PlumbDataError(buf);
  }
}

// Initial line parameters: the principal axis of the corrected points.
std::array<double, 2> InitialLine(const CameraIntrinsics& cam, const MeasuredLine& line) {
  double dist[7];
  adjust::DistortionArray(cam, dist);
  double mx = 0, my = 0;
  std::vector<std::array<double, 2>> pts;
  for (const auto& p : line.points) {
    double xc, yc;
    adjust::CorrectObservation(dist, p.u_px - cam.cx, cam.cy - p.v_px, &xc, &yc);
    pts.push_back({xc, yc});
    mx += xc;
    my += yc;
  }
  mx /= pts.size();
  my /= pts.size();
  double sxx = 0, syy = 0, sxy = 0;
  for (const auto& q : pts) {
    sxx += (q[0] - mx) * (q[0] - mx);
    syy += (q[1] - my) * (q[1] - my);
    sxy += (q[0] - mx) * (q[1] - my);
  }
  // Direction of the largest spread; the normal is perpendicular to it.
  const double dir = 0.5 * std::atan2(2 * sxy, sxx - syy);
  const double alpha = dir + 0.5 * adjust::kPi;
  return {alpha, mx * std::cos(alpha) + my * std::sin(alpha)};
}

// One solve over the lines not left out.
void Solve(const CameraIntrinsics& camera, const std::vector<MeasuredLine>& lines, const std::vector<bool>& use,
           const PlumbAdjustOptions& o, double r0, PlumbSolution* sol) {
  std::array<double, 5> scaled;
  CameraIntrinsics cam = camera;
  for (int i = 0; i < 5; ++i) scaled[i] = *CameraField(cam, i) * std::pow(r0, ScalePower(i));
  std::vector<std::array<double, 2>> line_params(lines.size());
  ceres::Problem problem;
  std::vector<std::vector<ceres::ResidualBlockId>> ids(lines.size());
  int n_obs = 0;
  for (size_t l = 0; l < lines.size(); ++l) {
    if (!use[l]) continue;
    line_params[l] = InitialLine(cam, lines[l]);
    for (const auto& p : lines[l].points) {
      PlumbLineCondition c;
      c.x_px = p.u_px - cam.cx;
      c.y_px = cam.cy - p.v_px;
      c.sigma_u = lines[l].vertical ? p.sigma_px : 0.0;
      c.sigma_v = lines[l].vertical ? 0.0 : p.sigma_px;
      c.a = cam.a;
      c.b = cam.b;
      c.r0 = r0;
      ids[l].push_back(problem.AddResidualBlock(PlumbLineCondition::Create(c), nullptr, &scaled[0], &scaled[1],
                                                &scaled[2], &scaled[3], &scaled[4], line_params[l].data()));
      ++n_obs;
    }
  }
  std::vector<int> est_index;
  for (int i = 0; i < 5; ++i) {
    const bool est = std::find(o.estimate.begin(), o.estimate.end(), PlumbParameterNames()[i]) != o.estimate.end();
    if (est) est_index.push_back(i);
    else problem.SetParameterBlockConstant(&scaled[i]);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = 1e-14;
  so.parameter_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  sol->converged = summary.termination_type == ceres::CONVERGENCE;
  sol->iterations = static_cast<int>(summary.iterations.size());

  // Statistics: the full normal matrix of the estimated blocks (distortion first, then the lines).
  std::vector<double*> blocks;
  for (int i : est_index) blocks.push_back(&scaled[i]);
  for (size_t l = 0; l < lines.size(); ++l)
    if (use[l]) blocks.push_back(line_params[l].data());
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.num_threads = 1;
  double cost = 0;
  std::vector<double> residuals;
  ceres::CRSMatrix jac;
  problem.Evaluate(eo, &cost, &residuals, nullptr, &jac);
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(jac.num_rows, jac.num_cols);
  for (int r = 0; r < jac.num_rows; ++r)
    for (int k = jac.rows[r]; k < jac.rows[r + 1]; ++k) j(r, jac.cols[k]) = jac.values[k];
  const int u = jac.num_cols;
  sol->observations = n_obs;
  sol->unknowns = u;
  sol->redundancy = n_obs - u;
  if (sol->redundancy < 1) throw PlumbDataError("too few points on the lines for the unknowns: photograph longer lines");
  sol->sigma0 = std::sqrt(2.0 * cost / sol->redundancy);
  const Eigen::MatrixXd n = j.transpose() * j;
  Eigen::VectorXd scale = n.diagonal().cwiseSqrt();
  for (int i = 0; i < u; ++i)
    if (!(scale(i) > 0)) scale(i) = 1.0;
  const Eigen::MatrixXd ns = scale.cwiseInverse().asDiagonal() * n * scale.cwiseInverse().asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(ns);
  const int ne = static_cast<int>(est_index.size());
  if (eig.eigenvalues()(0) < 1e-12 * eig.eigenvalues()(u - 1)) {
    // Name the distortion parameters in the null space.
    std::string names;
    const Eigen::VectorXd null = eig.eigenvectors().col(0);
    for (int i = 0; i < ne; ++i)
      if (std::abs(null(i)) > 0.2) names += (names.empty() ? "" : ", ") + PlumbParameterNames()[est_index[i]];
    throw PlumbDataError("the lines cannot determine " + (names.empty() ? std::string("the line parameters") : names) +
                         ": photograph lines in both directions spread over the whole frame, or fix them (--fix)");
  }
  const Eigen::MatrixXd q = scale.cwiseInverse().asDiagonal() * ns.inverse() * scale.cwiseInverse().asDiagonal();
  sol->estimated.clear();
  sol->sigma.clear();
  sol->correlation = Eigen::MatrixXd::Identity(ne, ne);
  for (int a = 0; a < ne; ++a) {
    const std::string& name = PlumbParameterNames()[est_index[a]];
    sol->estimated.push_back(name);
    sol->sigma[name] = sol->sigma0 * std::sqrt(q(a, a)) / std::pow(r0, ScalePower(est_index[a]));
    for (int b = 0; b < ne; ++b) sol->correlation(a, b) = q(a, b) / std::sqrt(q(a, a) * q(b, b));
  }
  for (int i = 0; i < 5; ++i) *CameraField(cam, i) = scaled[i] / std::pow(r0, ScalePower(i));
  sol->camera = cam;

  // Per line: residuals in px (F of eq. 42) and the bow test.
  double dist[7];
  adjust::DistortionArray(cam, dist);
  sol->lines.assign(lines.size(), LineResult());
  for (size_t l = 0; l < lines.size(); ++l) {
    LineResult& lr = sol->lines[l];
    lr.name = lines[l].Describe();
    lr.image = lines[l].image;
    lr.left_out = !use[l];
    const auto& lp = use[l] ? line_params[l] : InitialLine(cam, lines[l]);
    lr.alpha_rad = lp[0];
    lr.d_px = lp[1];
    const double ca = std::cos(lp[0]), sa = std::sin(lp[0]);
    // Weighted fit of residual = c0 + c1 s + c2 s^2 (s normalised to [-1, 1]).
    std::vector<double> w;
    double ss = 0;
    for (const auto& p : lines[l].points) {
      double xc, yc;
      adjust::CorrectObservation(dist, p.u_px - cam.cx, cam.cy - p.v_px, &xc, &yc);
      lr.residual_px.push_back(xc * ca + yc * sa - lp[1]);
      lr.s_px.push_back(-xc * sa + yc * ca);
      w.push_back(1.0 / (p.sigma_px * p.sigma_px));
      ss += lr.residual_px.back() * lr.residual_px.back();
    }
    const int m = static_cast<int>(w.size());
    lr.rms_px = std::sqrt(ss / std::max(1, m));
    const double s0 = *std::min_element(lr.s_px.begin(), lr.s_px.end());
    const double s1 = *std::max_element(lr.s_px.begin(), lr.s_px.end());
    const double mid = 0.5 * (s0 + s1), half = std::max(1.0, 0.5 * (s1 - s0));
    Eigen::MatrixXd a(m, 3);
    Eigen::VectorXd y(m);
    for (int i = 0; i < m; ++i) {
      const double x = (lr.s_px[i] - mid) / half, sw = std::sqrt(w[i]);
      a.row(i) << sw, sw * x, sw * x * x;
      y(i) = sw * lr.residual_px[i];
    }
    const Eigen::Matrix3d nn = a.transpose() * a;
    const Eigen::Vector3d c = nn.ldlt().solve(a.transpose() * y);
    const double qc2 = nn.inverse()(2, 2);
    // Sigma of the bow from the line's own scatter about the quadratic (at least the a-priori one).
    const double e2 = (a * c - y).squaredNorm() / std::max(1, m - 3);
    lr.bow_px = c(2);
    lr.bow_t = std::abs(c(2)) / std::sqrt(qc2 * std::max(1.0, e2));
  }
}

}  // namespace

PlumbSolution AdjustPlumbLines(const CameraIntrinsics& camera, const std::vector<MeasuredLine>& lines,
                               const PlumbAdjustOptions& options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw std::invalid_argument(problem);
  if (!(camera.width > 0 && camera.height > 0)) throw std::invalid_argument("camera: width and height are needed");
  const double r0 = 0.5 * std::hypot(camera.width, camera.height);
  PlumbSolution sol;
  sol.r0_px = r0;
  CheckData(camera, lines, options, r0, &sol.coverage);
  std::vector<bool> use(lines.size(), true);
  std::vector<std::string> bent;
  for (int round = 0; round < 6; ++round) {
    Solve(camera, lines, use, options, r0, &sol);
    // The worst line whose residuals bow significantly and stand out from the other lines.
    std::vector<double> rms;
    for (size_t l = 0; l < lines.size(); ++l)
      if (use[l]) rms.push_back(sol.lines[l].rms_px);
    std::nth_element(rms.begin(), rms.begin() + rms.size() / 2, rms.end());
    const double median_rms = rms[rms.size() / 2];
    int worst = -1;
    for (size_t l = 0; l < lines.size(); ++l) {
      const LineResult& lr = sol.lines[l];
      if (!use[l] || lr.bow_t < options.bow_t || lr.rms_px < options.bow_rms_ratio * median_rms) continue;
      if (worst < 0 || lr.bow_t > sol.lines[worst].bow_t) worst = static_cast<int>(l);
    }
    if (worst < 0) break;
    char buf[300];
    const LineResult& lr = sol.lines[worst];
    std::snprintf(buf, sizeof buf,
                  "%s is not straight: its residuals bow by %.2f px (%.0f sigma, RMS %.2f px against %.2f px of the "
                  "median line)%s; use a plumb line or a straight edge there",
                  lr.name.c_str(), std::abs(lr.bow_px), lr.bow_t, lr.rms_px, median_rms,
                  options.drop_bent_lines ? "; it was left out" : "");
    bent.push_back(buf);
    if (!options.drop_bent_lines) break;
    use[worst] = false;
    int left = 0;
    for (bool u : use) left += u ? 1 : 0;
    if (left < options.min_lines) {
      throw PlumbDataError(bent.back() + "; too few straight lines remain (" + std::to_string(left) + ")");
    }
  }
  sol.warnings = bent;
  for (size_t a = 0; a < sol.estimated.size(); ++a)
    for (size_t b = a + 1; b < sol.estimated.size(); ++b) {
      const double rho = sol.correlation(a, b);
      if (std::abs(rho) > options.correlation_warn) {
        char buf[240];
        std::snprintf(buf, sizeof buf,
                      "%s and %s are correlated (rho = %.3f): the lines cannot separate them well; consider fixing %s "
                      "(--fix %s)",
                      sol.estimated[a].c_str(), sol.estimated[b].c_str(), rho, sol.estimated[b].c_str(),
                      sol.estimated[b].c_str());
        sol.warnings.push_back(buf);
      }
    }
  if (!sol.converged) sol.warnings.push_back("the adjustment did not converge within the iteration limit");
  return sol;
}

}  // namespace cib::calibrate::plumb
