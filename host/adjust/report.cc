#include "report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "report_plots.h"

namespace cib::adjust {

namespace {

struct RowStats {
  double min = 1e300, max = -1e300, sum = 0.0;
  int n = 0;
  void Add(double v) {
    min = std::min(min, v);
    max = std::max(max, v);
    sum += v;
    ++n;
  }
  double Mean() const { return n ? sum / n : 0.0; }
};

}  // namespace

std::string ReportText(const Adjustment& adj, const SolveReport& rep) {
  const Project& p = adj.project();
  const Statistics& st = adj.statistics();
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "%s in %d iterations%s, %.3f s\n", rep.converged ? "converged" : "NOT converged",
                rep.iterations, rep.staged ? " (staged)" : "", rep.seconds);
  o << line;
  std::snprintf(line, sizeof line, "model %s; observations (rows) %d, unknowns %d, redundancy %d, sigma0 %.4f\n",
                ModelName(p.model), st.rows, st.unknowns, st.redundancy, st.sigma0);
  o << line;
  o << SetupsText(adj);
  Adjustment& a = const_cast<Adjustment&>(adj);
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    const BlockSpec& bs = p.blocks[b];
    if (!bs.circular) {
      std::snprintf(line, sizeof line, "block %s: free, %zu images\n", bs.id.c_str(), bs.images.size());
      o << line;
      // Images at the gimbal lock of omega, phi, kappa: their omega and kappa sigma are not separable.
      for (size_t i = 0; i < bs.images.size(); ++i) {
        Eigen::Matrix3d opk;
        if (st.valid && !adj.FreeImageOpkCovariance(static_cast<int>(b), static_cast<int>(i), &opk)) {
          std::snprintf(line, sizeof line,
                        "  image %s: phi %.4f deg, gimbal lock: sigma of omega and kappa not separable (sigma phi %.5f deg)\n",
                        bs.images[i].id.c_str(), RadToDeg(a.image_params(static_cast<int>(b), static_cast<int>(i))[1]),
                        RadToDeg(std::sqrt(opk(1, 1))));
          o << line;
        }
      }
      continue;
    }
    double* v = a.block_params(static_cast<int>(b));
    std::snprintf(line, sizeof line,
                  "block %s: omega %.5f +- %.5f deg, phi %.5f +- %.5f deg, kappa %.5f +- %.5f deg, r %.5f +- %.5f m\n",
                  bs.id.c_str(), RadToDeg(v[0]), RadToDeg(adj.Sigma(v, 0)), RadToDeg(v[1]), RadToDeg(adj.Sigma(v, 1)),
                  RadToDeg(v[2]), RadToDeg(adj.Sigma(v, 2)), v[3], adj.Sigma(v, 3));
    o << line;
    const Eigen::MatrixXd cov = adj.ReducedCovariance({{v, 0}, {v, 1}, {v, 2}, {v, 3}});
    o << "  correlation (omega, phi, kappa, r):\n";
    for (int i = 0; i < 4; ++i) {
      o << "   ";
      for (int j = 0; j < 4; ++j) {
        const double d = std::sqrt(cov(i, i) * cov(j, j));
        std::snprintf(line, sizeof line, " %7.3f", d > 0 ? cov(i, j) / d : 0.0);
        o << line;
      }
      o << "\n";
    }
    const Eigen::Matrix<double, 4, 6> mc = adj.MeanCorrelations(static_cast<int>(b));
    o << "  mean |correlation| with (alpha_i, theta_i, nu_i, X, Y, Z) (thesis Tables 9-12):\n";
    static const char* kRows[4] = {"omega", "phi", "kappa", "r"};
    for (int i = 0; i < 4; ++i) {
      std::snprintf(line, sizeof line, "    %-5s %8.5f %8.5f %8.5f %8.5f %8.5f %8.5f\n", kRows[i], mc(i, 0), mc(i, 1), mc(i, 2),
                    mc(i, 3), mc(i, 4), mc(i, 5));
      o << line;
    }
    RowStats sa;
    for (size_t i = 0; i < bs.images.size(); ++i) {
      const double s = adj.Sigma(a.image_params(static_cast<int>(b), static_cast<int>(i)), 0);
      if (s > 0) sa.Add(RadToDeg(s));
    }
    std::snprintf(line, sizeof line, "  sigma alpha: mean %.5f deg, min %.5f, max %.5f\n", sa.Mean(), sa.min, sa.max);
    o << line;
  }
  // Self-calibration: the estimated camera parameters, their sigma and the highly correlated pairs.
  const CameraEstimate cam = adj.CameraSolution();
  if (!cam.names.empty()) {
    o << "camera (self-calibration):";
    for (size_t i = 0; i < cam.names.size(); ++i) {
      std::snprintf(line, sizeof line, " %s %.6g +- %.3g;", cam.names[i].c_str(), cam.values(i),
                    cam.sigma.size() > static_cast<int>(i) ? cam.sigma(i) : 0.0);
      o << line;
    }
    o << "\n";
    for (const std::string& w : cam.warnings) o << "  warning: " << w << "\n";
  }
  // Residuals and reliability of the image observations (thesis Tables 15-18): only with statistics
  // (a solve without them, e.g. a block seen in too few images, has no residual rows to read).
  if (!st.valid || st.e.size() < adj.terms().size()) {
    o << "residuals and reliability: no statistics for this solve\n";
    return o.str();
  }
  RowStats vx, vy, wx, wy, ctrl, sens, red;
  int rejected = 0;
  for (size_t t = 0; t < adj.terms().size(); ++t) {
    const Term& term = adj.terms()[t];
    if (term.kind != TermKind::kImage) continue;
    if (!term.active) {
      ++rejected;
      continue;
    }
    const double sig = p.observations[term.index].sigma_px;
    vx.Add(std::abs(st.e[t][0] * sig));
    vy.Add(std::abs(st.e[t][1] * sig));
    wx.Add(std::abs(st.w[t][0]));
    wy.Add(std::abs(st.w[t][1]));
    for (int r = 0; r < 2; ++r) {
      const Reliability rel = adj.RowReliability(static_cast<int>(t), r);
      ctrl.Add(rel.controllability);
      sens.Add(rel.sensitivity);
      red.Add(st.r[t][r]);
    }
  }
  std::snprintf(line, sizeof line, "residuals |vx| mean %.4f max %.4f px, |vy| mean %.4f max %.4f px\n", vx.Mean(), vx.max,
                vy.Mean(), vy.max);
  o << line;
  std::snprintf(line, sizeof line, "standardized |wx| mean %.3f max %.3f, |wy| mean %.3f max %.3f; rejected %d\n",
                wx.Mean(), wx.max, wy.Mean(), wy.max, rejected);
  o << line;
  std::snprintf(line, sizeof line,
                "controllability delta'0 min %.3f max %.3f mean %.3f; sensitivity lambda min %.3f max %.3f mean %.3f; "
                "redundancy r min %.3f max %.3f mean %.3f\n",
                ctrl.min, ctrl.max, ctrl.Mean(), sens.min, sens.max, sens.Mean(), red.min, red.max, red.Mean());
  o << line;
  return o.str();
}

std::vector<std::string> WriteReport(const Adjustment& adj, const SolveReport& rep, const std::string& dir,
                                     unsigned plot_formats) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> files;
  std::ofstream(dir + "/summary.txt") << ReportText(adj, rep);
  files.push_back(dir + "/summary.txt");
  // The plots draw residuals and sigma: a solve without statistics has none to draw.
  const Statistics& st = adj.statistics();
  if (!st.valid || st.e.size() < adj.terms().size()) return files;
  for (const std::string& f : WriteReportPlots(adj, dir, plot_formats)) files.push_back(f);
  return files;
}

}  // namespace cib::adjust
