// Report of a plumb-line calibration: see plumb_report.h.
#include "calibrate/plumb/plumb_report.h"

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

// d(radial distortion)/d(k_i) at r: r^3, r^5, r^7; 0 for the other parameters.
double RadialPartial(const std::string& name, double r) {
  if (name == "k1") return std::pow(r, 3);
  if (name == "k2") return std::pow(r, 5);
  if (name == "k3") return std::pow(r, 7);
  return 0.0;
}

// d(|p| r^2)/d(p_i) at r: p_i / |p| r^2; 0 for the other parameters (and at p = 0).
double DecentringPartial(const std::string& name, double p1, double p2, double r) {
  const double p = std::hypot(p1, p2);
  if (p == 0) return 0.0;
  if (name == "p1") return p1 / p * r * r;
  if (name == "p2") return p2 / p * r * r;
  return 0.0;
}

// Sigma of a function of the estimated parameters from its partials (first-order propagation).
template <typename Partial>
double Propagated(const std::vector<std::string>& names, const Eigen::VectorXd& sigma, const Eigen::MatrixXd& rho,
                  Partial partial) {
  double var = 0.0;
  for (size_t a = 0; a < names.size(); ++a)
    for (size_t b = 0; b < names.size(); ++b)
      var += partial(names[a]) * partial(names[b]) * sigma(a) * sigma(b) * rho(a, b);
  return std::sqrt(std::max(0.0, var));
}

Eigen::VectorXd SigmaVector(const PlumbSolution& s) {
  Eigen::VectorXd v(s.estimated.size());
  for (size_t a = 0; a < s.estimated.size(); ++a) v(a) = s.sigma.at(s.estimated[a]);
  return v;
}

}  // namespace

double RadialDistortionSigmaPx(const PlumbSolution& s, double r) {
  return Propagated(s.estimated, SigmaVector(s), s.correlation, [r](const std::string& n) { return RadialPartial(n, r); });
}

DistortionCurve MakeDistortionCurve(const adjust::CameraIntrinsics& c, double r_max_px,
                                    const std::vector<std::string>& estimated, const Eigen::VectorXd& sigma,
                                    const Eigen::MatrixXd& correlation) {
  DistortionCurve d;
  constexpr int kSteps = 100;
  for (int i = 0; i <= kSteps; ++i) {
    const double r = r_max_px * i / kSteps;
    d.r_px.push_back(r);
    d.radial_px.push_back(RadialDistortionPx(c, r));
    d.radial_sigma_px.push_back(
        Propagated(estimated, sigma, correlation, [r](const std::string& n) { return RadialPartial(n, r); }));
    d.decentring_px.push_back(std::hypot(c.p1, c.p2) * r * r);
    d.decentring_sigma_px.push_back(Propagated(estimated, sigma, correlation, [&](const std::string& n) {
      return DecentringPartial(n, c.p1, c.p2, r);
    }));
  }
  return d;
}

plot::Figure DistortionFigure(const std::string& title, const DistortionCurve& d) {
  plot::Figure f(title);
  plot::Axes& a = f.Add("", "radius r from the principal point (px)", "correction of the image point (px)");
  auto band = [&](const std::vector<double>& y, const std::vector<double>& s) {
    std::vector<double> lo, hi;
    for (size_t i = 0; i < y.size(); ++i) lo.push_back(y[i] - 3 * s[i]), hi.push_back(y[i] + 3 * s[i]);
    return std::make_pair(lo, hi);
  };
  const auto [rlo, rhi] = band(d.radial_px, d.radial_sigma_px);
  const auto [dlo, dhi] = band(d.decentring_px, d.decentring_sigma_px);
  a.Band("radial ± 3σ", d.r_px, rlo, rhi).colour = plot::PaletteColour(0);
  a.Band("decentring ± 3σ", d.r_px, dlo, dhi).colour = plot::PaletteColour(1);
  a.Line("radial r (k1 r² + k2 r⁴ + k3 r⁶)", d.r_px, d.radial_px).colour = plot::PaletteColour(0);
  a.series.back().width = 2.5;
  a.Line("decentring |p| r²", d.r_px, d.decentring_px).colour = plot::PaletteColour(1);
  a.series.back().width = 2.5;
  return f;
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

// The residuals of every line across its normal, one panel per image (largest drawn 4 % of the width).
plot::Figure ResidualFigure(const PlumbSolution& s, const std::vector<MeasuredLine>& lines) {
  int images = 0;
  for (const auto& l : lines) images = std::max(images, l.image_index + 1);
  double max_res = 1e-9;
  for (const auto& l : s.lines)
    for (double v : l.residual_px) max_res = std::max(max_res, std::abs(v));
  const double gain = 0.04 * s.camera.width / max_res;
  const int cols = std::min(3, std::max(1, images)), rows = (images + cols - 1) / cols;
  const double aspect = static_cast<double>(s.camera.height) / std::max(1, s.camera.width);
  plot::Figure f("plumb-line residuals across the lines (largest " + Fmt("%.2f", max_res) +
                     " px, drawn as 4 % of the width; red: left out)",
                 1200, std::clamp(static_cast<int>(80 + rows * (1200 / cols) * aspect * 1.2), 300, 9000));
  f.columns = cols;
  for (int i = 0; i < images; ++i) {
    plot::Axes& a = f.Add("", "", "");
    a.tick_labels = a.grid = false;
    a.y_down = a.equal_aspect = true;
    a.x_range = plot::Range{0, static_cast<double>(std::max(1, s.camera.width))};
    a.y_range = plot::Range{0, static_cast<double>(std::max(1, s.camera.height))};
    a.Vectors("", {}, {}, {}, {}).colour = plot::PaletteColour(0);
    a.Vectors("", {}, {}, {}, {}).colour = plot::PaletteColour(1);
  }
  for (size_t k = 0; k < lines.size(); ++k) {
    const MeasuredLine& ml = lines[k];
    const LineResult& lr = s.lines[k];
    plot::Axes& a = f.panels[ml.image_index];
    a.title = ml.image;
    plot::Series& v = a.series[lr.left_out ? 1 : 0];
    const double ca = std::cos(lr.alpha_rad), sa = std::sin(lr.alpha_rad);
    for (size_t i = 0; i < ml.points.size(); ++i) {
      // The residual is along the line normal (x right, y up: v down).
      const double e = lr.residual_px[i] * gain;
      v.x.push_back(ml.points[i].u_px), v.y.push_back(ml.points[i].v_px);
      v.dx.push_back(e * ca), v.dy.push_back(-e * sa);
    }
  }
  return f;
}

}  // namespace

std::vector<std::string> WritePlumbReport(const PlumbSolution& s, const std::vector<MeasuredLine>& lines,
                                          const std::string& dir, unsigned plot_formats) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  std::vector<std::string> files;
  const std::string text = (fs::path(dir) / "report.txt").string();
  std::ofstream(text) << PlumbReportText(s);
  files.push_back(text);
  const DistortionCurve curve = MakeDistortionCurve(s.camera, s.r0_px, s.estimated, SigmaVector(s), s.correlation);
  for (const std::string& w : plot::Write(DistortionFigure("plumb-line calibration: the distortion against the radius "
                                                           "(to the half-diagonal)", curve),
                                          (fs::path(dir) / "distortion").string(), plot_formats))
    files.push_back(w);
  if (lines.size() == s.lines.size() && !lines.empty())
    for (const std::string& w : plot::Write(ResidualFigure(s, lines), (fs::path(dir) / "residuals").string(), plot_formats))
      files.push_back(w);
  return files;
}

}  // namespace cib::calibrate::plumb
