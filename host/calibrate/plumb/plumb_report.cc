// Report of a plumb-line calibration: see plumb_report.h.
#include "calibrate/plumb/plumb_report.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace cib::calibrate::plumb {
namespace {

std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// d(radial distortion)/d(k_i) at r: r^3, r^5, r^7; 0 for the decentring terms.
double RadialPartial(const std::string& name, double r) {
  if (name == "k1") return std::pow(r, 3);
  if (name == "k2") return std::pow(r, 5);
  if (name == "k3") return std::pow(r, 7);
  return 0.0;
}

}  // namespace

double RadialDistortionSigmaPx(const PlumbSolution& s, double r) {
  double var = 0.0;
  for (size_t a = 0; a < s.estimated.size(); ++a)
    for (size_t b = 0; b < s.estimated.size(); ++b)
      var += RadialPartial(s.estimated[a], r) * RadialPartial(s.estimated[b], r) * s.sigma.at(s.estimated[a]) *
             s.sigma.at(s.estimated[b]) * s.correlation(a, b);
  return std::sqrt(std::max(0.0, var));
}

std::string PlumbReportText(const PlumbSolution& s) {
  std::ostringstream o;
  const auto& c = s.camera;
  o << "Plumb-line calibration (thesis 5.4, eq. 42-44)\n\n";
  o << "sigma0 " << Fmt("%.3f", s.sigma0) << " (weights from the centroid sigma: ~1 when they are right)\n";
  o << "observations " << s.observations << ", unknowns " << s.unknowns << ", redundancy " << s.redundancy
    << ", iterations " << s.iterations << (s.converged ? ", converged" : ", NOT converged") << "\n";
  o << "frame covered to " << Fmt("%.0f", 100 * s.coverage) << "% of the half-diagonal (" << Fmt("%.0f", s.r0_px)
    << " px)\n\n";
  o << "held fixed (plumb lines cannot determine them): c " << c.c << ", cx " << c.cx << ", cy " << c.cy << ", a "
    << c.a << ", b " << c.b << "\n\n";
  o << "parameter        value          sigma\n";
  const std::map<std::string, double> value = {{"k1", c.k1}, {"k2", c.k2}, {"k3", c.k3}, {"p1", c.p1}, {"p2", c.p2}};
  for (const auto& name : PlumbParameterNames()) {
    const auto it = s.sigma.find(name);
    o << "  " << name << "  " << Fmt("%16.6e", value.at(name)) << "  "
      << (it != s.sigma.end() ? Fmt("%12.3e", it->second) : std::string("       fixed")) << "\n";
  }
  o << "\ncorrelations\n      ";
  for (const auto& n : s.estimated) o << "     " << n << " ";
  o << "\n";
  for (size_t a = 0; a < s.estimated.size(); ++a) {
    o << "  " << s.estimated[a] << "  ";
    for (size_t b = 0; b < s.estimated.size(); ++b) o << Fmt("%7.3f", s.correlation(a, b)) << " ";
    o << "\n";
  }
  o << "\nradial distortion curve: r (px)  dr (px)  sigma (px)\n";
  for (int i = 1; i <= 10; ++i) {
    const double r = s.r0_px * i / 10.0;
    o << Fmt("  %7.0f", r) << Fmt("  %9.3f", RadialDistortionPx(c, r)) << Fmt("  %8.4f", RadialDistortionSigmaPx(s, r))
      << "\n";
  }
  o << "decentring distortion at the half-diagonal: " << Fmt("%.3f", std::hypot(c.p1, c.p2) * s.r0_px * s.r0_px)
    << " px\n";
  o << "\nlines: points  RMS (px)  bow (px)  bow/sigma\n";
  for (const auto& l : s.lines)
    o << "  " << l.name << ": " << l.residual_px.size() << Fmt("  %.3f", l.rms_px) << Fmt("  %+.3f", l.bow_px)
      << Fmt("  %.1f", l.bow_t) << (l.left_out ? "  LEFT OUT" : "") << "\n";
  if (!s.warnings.empty()) {
    o << "\nwarnings\n";
    for (const auto& w : s.warnings) o << "  " << w << "\n";
  }
  return o.str();
}

namespace {

void PlotDistortion(const PlumbSolution& s, const std::string& path) {
  const int w = 720, h = 480, left = 80, right = 20, top = 40, bottom = 50;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const int n = 100;
  std::vector<double> r(n + 1), dr(n + 1), sd(n + 1), dec(n + 1);
  double lo = 0, hi = 0;
  for (int i = 0; i <= n; ++i) {
    r[i] = s.r0_px * i / n;
    dr[i] = RadialDistortionPx(s.camera, r[i]);
    sd[i] = RadialDistortionSigmaPx(s, r[i]);
    dec[i] = std::hypot(s.camera.p1, s.camera.p2) * r[i] * r[i];
    lo = std::min({lo, dr[i] - 3 * sd[i], -dec[i]});
    hi = std::max({hi, dr[i] + 3 * sd[i], dec[i]});
  }
  if (hi - lo < 1e-6) hi = lo + 1;
  auto px = [&](double x, double y) {
    return cv::Point(left + static_cast<int>((w - left - right) * x / s.r0_px),
                     top + static_cast<int>((h - top - bottom) * (hi - y) / (hi - lo)));
  };
  cv::rectangle(img, {left, top}, {w - right, h - bottom}, cv::Scalar(0, 0, 0), 1);
  cv::line(img, px(0, 0), px(s.r0_px, 0), cv::Scalar(160, 160, 160), 1);
  for (int i = 0; i < n; ++i) {
    // +-3 sigma band, the curve, the decentring size
    cv::line(img, px(r[i], dr[i] + 3 * sd[i]), px(r[i + 1], dr[i + 1] + 3 * sd[i + 1]), cv::Scalar(220, 170, 120), 1);
    cv::line(img, px(r[i], dr[i] - 3 * sd[i]), px(r[i + 1], dr[i + 1] - 3 * sd[i + 1]), cv::Scalar(220, 170, 120), 1);
    cv::line(img, px(r[i], dr[i]), px(r[i + 1], dr[i + 1]), cv::Scalar(200, 60, 0), 2, cv::LINE_AA);
    cv::line(img, px(r[i], dec[i]), px(r[i + 1], dec[i + 1]), cv::Scalar(0, 0, 220), 1, cv::LINE_AA);
  }
  for (int k = 0; k <= 4; ++k) {
    const double y = lo + (hi - lo) * k / 4;
    cv::putText(img, Fmt("%.2f", y), px(0, y) + cv::Point(-70, 5), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0));
    const double x = s.r0_px * k / 4;
    cv::putText(img, Fmt("%.0f", x), px(x, lo) + cv::Point(-12, 18), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0));
  }
  cv::putText(img, "radial distortion (px, blue, +-3 sigma) and decentring size (red) against radius (px)",
              {10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::imwrite(path, img);
}

void PlotResiduals(const PlumbSolution& s, const std::vector<MeasuredLine>& lines, const std::string& path) {
  int images = 0;
  for (const auto& l : lines) images = std::max(images, l.image_index + 1);
  const int cols = std::min(3, std::max(1, images)), rows = (images + cols - 1) / cols;
  const double sc = 360.0 / std::max(s.camera.width, s.camera.height);
  const int pw = static_cast<int>(s.camera.width * sc) + 20, ph = static_cast<int>(s.camera.height * sc) + 30;
  cv::Mat img(rows * ph + 40, cols * pw, CV_8UC3, cv::Scalar(255, 255, 255));
  double max_res = 1e-9;
  for (const auto& l : s.lines)
    for (double v : l.residual_px) max_res = std::max(max_res, std::abs(v));
  const double gain = 20.0 / (max_res * sc);  // the largest residual drawn 20 plot pixels long
  std::vector<bool> titled(images, false);
  for (size_t k = 0; k < lines.size(); ++k) {
    const MeasuredLine& ml = lines[k];
    const LineResult& lr = s.lines[k];
    const int ox = (ml.image_index % cols) * pw + 10, oy = (ml.image_index / cols) * ph + 50;
    if (!titled[ml.image_index]) {
      cv::rectangle(img, {ox, oy}, {ox + pw - 20, oy + ph - 30}, cv::Scalar(160, 160, 160), 1);
      cv::putText(img, ml.image, {ox + 3, oy - 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0));
      titled[ml.image_index] = true;
    }
    const double ca = std::cos(lr.alpha_rad), sa = std::sin(lr.alpha_rad);
    for (size_t i = 0; i < ml.points.size(); ++i) {
      const cv::Point a(ox + static_cast<int>(ml.points[i].u_px * sc), oy + static_cast<int>(ml.points[i].v_px * sc));
      // The residual is along the line normal (x right, y up: v down).
      const double e = lr.residual_px[i] * gain * sc;
      const cv::Point b = a + cv::Point(static_cast<int>(e * ca), static_cast<int>(-e * sa));
      cv::line(img, a, b, lr.left_out ? cv::Scalar(0, 0, 220) : cv::Scalar(200, 60, 0), 1);
      cv::circle(img, a, 0, cv::Scalar(0, 0, 0), -1);
    }
  }
  cv::putText(img, "plumb-line residuals across the lines (largest " + Fmt("%.2f", max_res) + " px; red: left out)",
              {5, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::imwrite(path, img);
}

}  // namespace

std::vector<std::string> WritePlumbReport(const PlumbSolution& s, const std::vector<MeasuredLine>& lines,
                                          const std::string& dir) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  std::vector<std::string> files;
  const std::string text = (fs::path(dir) / "report.txt").string();
  std::ofstream(text) << PlumbReportText(s);
  files.push_back(text);
  const std::string curve = (fs::path(dir) / "distortion.png").string();
  PlotDistortion(s, curve);
  files.push_back(curve);
  if (lines.size() == s.lines.size()) {
    const std::string res = (fs::path(dir) / "residuals.png").string();
    PlotResiduals(s, lines, res);
    files.push_back(res);
  }
  return files;
}

}  // namespace cib::calibrate::plumb
