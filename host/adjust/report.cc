#include "report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#ifdef CIB_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#endif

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

// Second-order least-squares fit y = c0 + c1 x + c2 x^2.
Eigen::Vector3d Fit2(const std::vector<double>& x, const std::vector<double>& y) {
  Eigen::MatrixXd a(x.size(), 3);
  Eigen::VectorXd b(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    a(i, 0) = 1.0;
    a(i, 1) = x[i];
    a(i, 2) = x[i] * x[i];
    b(i) = y[i];
  }
  if (x.size() < 3) return Eigen::Vector3d::Zero();
  return a.colPivHouseholderQr().solve(b);
}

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
  // Residuals and reliability of the image observations (thesis Tables 15-18).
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

bool ReportHasPlots() {
#ifdef CIB_HAVE_OPENCV
  return true;
#else
  return false;
#endif
}

#ifdef CIB_HAVE_OPENCV
namespace {

// A plot frame with linear axes: data (x, y) -> pixel.
struct Axes {
  cv::Mat img;
  double x0, x1, y0, y1;
  int left = 80, right = 20, top = 40, bottom = 60;
  Axes(int w, int h, double x0, double x1, double y0, double y1, const std::string& title, const std::string& xl,
       const std::string& yl)
      : img(h, w, CV_8UC3, cv::Scalar(255, 255, 255)), x0(x0), x1(x1 > x0 ? x1 : x0 + 1), y0(y0), y1(y1 > y0 ? y1 : y0 + 1) {
    cv::rectangle(img, {left, top}, {w - right, h - bottom}, cv::Scalar(0, 0, 0), 1);
    cv::putText(img, title, {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(img, xl, {w / 2 - 60, h - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(img, yl, {5, top - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    for (int k = 0; k <= 4; ++k) {
      char buf[32];
      const double xv = this->x0 + (this->x1 - this->x0) * k / 4.0, yv = this->y0 + (this->y1 - this->y0) * k / 4.0;
      std::snprintf(buf, sizeof buf, "%.3g", xv);
      cv::putText(img, buf, Px(xv, this->y0) + cv::Point(-15, 20), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                  cv::LINE_AA);
      std::snprintf(buf, sizeof buf, "%.3g", yv);
      cv::putText(img, buf, Px(this->x0, yv) + cv::Point(-75, 5), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                  cv::LINE_AA);
    }
  }
  cv::Point Px(double x, double y) const {
    const double fx = (x - x0) / (x1 - x0), fy = (y - y0) / (y1 - y0);
    return {static_cast<int>(std::lround(left + fx * (img.cols - left - right))),
            static_cast<int>(std::lround(img.rows - bottom - fy * (img.rows - top - bottom)))};
  }
};

cv::Scalar ColourMap(double t) {  // blue (0) -> red (1)
  t = std::max(0.0, std::min(1.0, t));
  return cv::Scalar(255 * (1 - t), 80, 255 * t);
}

void PlotResiduals(const Adjustment& adj, const std::string& path) {
  const Project& p = adj.project();
  std::vector<std::string> images;
  for (const BlockSpec& b : p.blocks)
    for (const ImageSpec& im : b.images) images.push_back(im.id);
  const int n = static_cast<int>(images.size());
  const int cols = std::max(1, static_cast<int>(std::ceil(std::sqrt(n * 1.25))));
  const int rows = (n + cols - 1) / cols;
  const int pw = 200, ph = 160;
  cv::Mat img(rows * ph + 40, cols * pw, CV_8UC3, cv::Scalar(255, 255, 255));
  std::unordered_map<std::string, int> index;
  for (int i = 0; i < n; ++i) index[images[i]] = i;
  double vmax = 1e-9;
  for (size_t t = 0; t < adj.terms().size(); ++t) {
    const Term& term = adj.terms()[t];
    if (term.kind == TermKind::kImage && term.active)
      vmax = std::max(vmax, std::hypot(adj.statistics().e[t][0], adj.statistics().e[t][1]) *
                                p.observations[term.index].sigma_px);
  }
  const double gain = 0.12 * p.camera.width / vmax;  // the largest residual spans 12 % of the frame
  for (int i = 0; i < n; ++i) {
    const int ox = (i % cols) * pw + 5, oy = (i / cols) * ph + 35;
    cv::rectangle(img, {ox, oy}, {ox + pw - 10, oy + ph - 20}, cv::Scalar(160, 160, 160), 1);
    cv::putText(img, images[i], {ox + 3, oy + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  const double sx = (pw - 10.0) / p.camera.width, sy = (ph - 20.0) / p.camera.height;
  for (size_t t = 0; t < adj.terms().size(); ++t) {
    const Term& term = adj.terms()[t];
    if (term.kind != TermKind::kImage) continue;
    const ObservationSpec& ob = p.observations[term.index];
    const int i = index.at(ob.image);
    const int ox = (i % cols) * pw + 5, oy = (i / cols) * ph + 35;
    const cv::Point a(ox + static_cast<int>(ob.u_px * sx), oy + static_cast<int>(ob.v_px * sy));
    if (!term.active) {
      cv::drawMarker(img, a, cv::Scalar(0, 0, 255), cv::MARKER_TILTED_CROSS, 6);
      continue;
    }
    const double vx = adj.statistics().e[t][0] * ob.sigma_px, vy = adj.statistics().e[t][1] * ob.sigma_px;
    const cv::Point b = a + cv::Point(static_cast<int>(vx * gain * sx), static_cast<int>(-vy * gain * sy));
    cv::circle(img, a, 1, cv::Scalar(0, 0, 0), -1);
    cv::line(img, a, b, cv::Scalar(200, 60, 0), 1, cv::LINE_AA);
  }
  char title[160];
  std::snprintf(title, sizeof title, "residual vectors per image (largest %.3f px drawn as 12%% of the width; x = rejected)", vmax);
  cv::putText(img, title, {5, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::imwrite(path, img);
}

void PlotPointSigma(const Adjustment& adj, const std::string& path) {
  const Project& p = adj.project();
  std::vector<double> d, s;
  for (size_t k = 0; k < p.points.size(); ++k) {
    const double* x = adj.point_params(static_cast<int>(k));
    const Eigen::Matrix3d c = adj.PointCovariance(static_cast<int>(k));
    d.push_back(std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]));
    s.push_back((std::sqrt(c(0, 0)) + std::sqrt(c(1, 1)) + std::sqrt(c(2, 2))) / 3.0 * 1000.0);
  }
  if (d.empty()) return;
  const double dmax = *std::max_element(d.begin(), d.end()), smax = *std::max_element(s.begin(), s.end());
  Axes ax(800, 500, 0.0, dmax * 1.05, 0.0, smax * 1.1, "point sigma (mean of X, Y, Z) against distance, 2nd-order fit",
          "distance from the centre (m)", "sigma (mm)");
  for (size_t k = 0; k < d.size(); ++k) cv::circle(ax.img, ax.Px(d[k], s[k]), 2, cv::Scalar(180, 90, 0), -1);
  const Eigen::Vector3d c = Fit2(d, s);
  cv::Point prev;
  for (int k = 0; k <= 100; ++k) {
    const double x = dmax * 1.05 * k / 100.0;
    const cv::Point q = ax.Px(x, c(0) + c(1) * x + c(2) * x * x);
    if (k) cv::line(ax.img, prev, q, cv::Scalar(0, 0, 220), 2, cv::LINE_AA);
    prev = q;
  }
  char buf[128];
  std::snprintf(buf, sizeof buf, "sigma = %.3g + %.3g d + %.3g d^2 (mm)", c(0), c(1), c(2));
  cv::putText(ax.img, buf, {100, 70}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 220), 1, cv::LINE_AA);
  cv::imwrite(path, ax.img);
}

void PlotThetaNu(const Adjustment& adj, const std::string& path) {
  const Project& p = adj.project();
  Adjustment& a = const_cast<Adjustment&>(adj);
  std::vector<double> th, nu, sth, snu;
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    if (!p.blocks[b].circular) continue;
    for (size_t i = 0; i < p.blocks[b].images.size(); ++i) {
      double* im = a.image_params(static_cast<int>(b), static_cast<int>(i));
      th.push_back(RadToDeg(im[1]));
      nu.push_back(RadToDeg(im[2]));
      sth.push_back(RadToDeg(adj.Sigma(im, 1)));
      snu.push_back(RadToDeg(adj.Sigma(im, 2)));
    }
  }
  if (th.empty()) return;
  double lo = 0, hi = 0;
  for (size_t k = 0; k < th.size(); ++k) {
    lo = std::min({lo, th[k] - sth[k], nu[k] - snu[k]});
    hi = std::max({hi, th[k] + sth[k], nu[k] + snu[k]});
  }
  if (hi - lo < 1e-6) hi = lo + 1e-3;
  Axes ax(900, 450, 0.0, static_cast<double>(th.size()), lo, hi, "theta (blue) and nu (red) per image, +- 1 sigma",
          "image index (blocks one after the other)", "angle (deg)");
  for (size_t k = 0; k < th.size(); ++k) {
    const double x = k + 0.35, x2 = k + 0.65;
    cv::line(ax.img, ax.Px(x, th[k] - sth[k]), ax.Px(x, th[k] + sth[k]), cv::Scalar(200, 80, 0), 1);
    cv::circle(ax.img, ax.Px(x, th[k]), 3, cv::Scalar(200, 80, 0), -1);
    cv::line(ax.img, ax.Px(x2, nu[k] - snu[k]), ax.Px(x2, nu[k] + snu[k]), cv::Scalar(0, 0, 220), 1);
    cv::circle(ax.img, ax.Px(x2, nu[k]), 3, cv::Scalar(0, 0, 220), -1);
  }
  cv::line(ax.img, ax.Px(0, 0), ax.Px(th.size(), 0), cv::Scalar(150, 150, 150), 1);
  cv::imwrite(path, ax.img);
}

void PlotPlan(const Adjustment& adj, const std::string& path) {
  const Project& p = adj.project();
  double ext = 1.0;
  std::vector<double> sig;
  for (size_t k = 0; k < p.points.size(); ++k) {
    const double* x = adj.point_params(static_cast<int>(k));
    ext = std::max({ext, std::abs(x[0]), std::abs(x[2])});
    const Eigen::Matrix3d c = adj.PointCovariance(static_cast<int>(k));
    sig.push_back(std::sqrt(c.trace() / 3.0));
  }
  ext *= 1.05;
  Axes ax(760, 760, -ext, ext, -ext, ext, "plan view: X right, Z up; points coloured by sigma (blue low, red high)",
          "X (m)", "Z (m)");
  std::vector<double> sorted = sig;
  std::sort(sorted.begin(), sorted.end());
  const double s_lo = sorted.empty() ? 0 : sorted[sorted.size() / 20], s_hi = sorted.empty() ? 1 : sorted[sorted.size() * 19 / 20];
  for (size_t k = 0; k < p.points.size(); ++k) {
    const double* x = adj.point_params(static_cast<int>(k));
    const double t = s_hi > s_lo ? (sig[k] - s_lo) / (s_hi - s_lo) : 0.5;
    cv::circle(ax.img, ax.Px(x[0], x[2]), 3, ColourMap(t), -1, cv::LINE_AA);
  }
  for (size_t b = 0; b < p.blocks.size(); ++b)
    for (size_t i = 0; i < p.blocks[b].images.size(); ++i) {
      const Pose<double> pose = adj.ImagePose(static_cast<int>(b), static_cast<int>(i));
      const cv::Point c = ax.Px(pose.center[0], pose.center[2]);
      // Viewing direction: -(row 3 of R).
      const double dx = -pose.cam_from_object.m[2][0], dz = -pose.cam_from_object.m[2][2];
      cv::line(ax.img, c, ax.Px(pose.center[0] + 0.08 * ext * dx, pose.center[2] + 0.08 * ext * dz),
               b == 0 ? cv::Scalar(0, 140, 0) : cv::Scalar(140, 0, 140), 1, cv::LINE_AA);
      cv::circle(ax.img, c, 2, cv::Scalar(0, 0, 0), -1);
    }
  char buf[128];
  std::snprintf(buf, sizeof buf, "sigma colour scale: %.2f mm (blue) .. %.2f mm (red)", s_lo * 1000, s_hi * 1000);
  cv::putText(ax.img, buf, {90, 60}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::imwrite(path, ax.img);
}

}  // namespace
#endif

bool PlotLogLog(const std::vector<PlotSeries>& series, const std::string& title, const std::string& x_label,
                const std::string& y_label, const std::string& path) {
#ifdef CIB_HAVE_OPENCV
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const PlotSeries& s : series)
    for (size_t k = 0; k < s.x.size(); ++k) {
      if (!(s.x[k] > 0 && s.y[k] > 0)) continue;
      x0 = std::min(x0, std::log10(s.x[k]));
      x1 = std::max(x1, std::log10(s.x[k]));
      y0 = std::min(y0, std::log10(s.y[k]));
      y1 = std::max(y1, std::log10(s.y[k]));
    }
  if (x0 > x1) return false;
  x0 = std::floor(x0);
  x1 = std::ceil(x1);
  y0 = std::floor(y0);
  y1 = std::ceil(y1);
  Axes ax(800, 520, x0, x1, y0, y1, title, x_label + " (log10)", y_label + " (log10)");
  const cv::Scalar colours[4] = {cv::Scalar(200, 80, 0), cv::Scalar(0, 0, 220), cv::Scalar(0, 150, 0), cv::Scalar(120, 0, 120)};
  for (size_t i = 0; i < series.size(); ++i) {
    const PlotSeries& s = series[i];
    cv::Point prev;
    bool have = false;
    for (size_t k = 0; k < s.x.size(); ++k) {
      if (!(s.x[k] > 0 && s.y[k] > 0)) continue;
      const cv::Point q = ax.Px(std::log10(s.x[k]), std::log10(s.y[k]));
      cv::circle(ax.img, q, 4, colours[i % 4], -1, cv::LINE_AA);
      if (have) cv::line(ax.img, prev, q, colours[i % 4], 2, cv::LINE_AA);
      prev = q;
      have = true;
    }
    cv::putText(ax.img, s.name, {100, 70 + 20 * static_cast<int>(i)}, cv::FONT_HERSHEY_SIMPLEX, 0.5, colours[i % 4], 1,
                cv::LINE_AA);
  }
  return cv::imwrite(path, ax.img);
#else
  (void)series, (void)title, (void)x_label, (void)y_label, (void)path;
  return false;
#endif
}

std::vector<std::string> WriteReport(const Adjustment& adj, const SolveReport& rep, const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> files;
  std::ofstream(dir + "/summary.txt") << ReportText(adj, rep);
  files.push_back(dir + "/summary.txt");
#ifdef CIB_HAVE_OPENCV
  PlotResiduals(adj, dir + "/residuals.png");
  files.push_back(dir + "/residuals.png");
  PlotPointSigma(adj, dir + "/point_sigma.png");
  files.push_back(dir + "/point_sigma.png");
  if (adj.project().model != BlockModel::kBasic) {
    PlotThetaNu(adj, dir + "/theta_nu.png");
    files.push_back(dir + "/theta_nu.png");
  }
  PlotPlan(adj, dir + "/plan.png");
  files.push_back(dir + "/plan.png");
#endif
  return files;
}

}  // namespace cib::adjust
