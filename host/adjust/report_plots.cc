#include "report_plots.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>

namespace cib::adjust {

namespace {

std::string Fmt(const char* format, double a, double b = 0, double c = 0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

// Second-order least-squares fit y = c0 + c1 x + c2 x^2 (zero with fewer than 3 points).
Eigen::Vector3d Fit2(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() < 3) return Eigen::Vector3d::Zero();
  Eigen::MatrixXd a(x.size(), 3);
  Eigen::VectorXd b(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    a(i, 0) = 1.0;
    a(i, 1) = x[i];
    a(i, 2) = x[i] * x[i];
    b(i) = y[i];
  }
  return a.colPivHouseholderQr().solve(b);
}

// "σ = 0.321 − 0.0875 d + 0.0138 d²": the fit with its signs.
std::string Polynomial(const Eigen::Vector3d& c) {
  std::string s = Fmt("σ = %.3g", c(0));
  const char* terms[2] = {" d", " d²"};
  for (int k = 1; k <= 2; ++k) s += (c(k) < 0 ? " − " : " + ") + Fmt("%.3g", std::fabs(c(k))) + terms[k - 1];
  return s;
}

// Residual (px) of an active image term, in the image's (u right, v down) directions.
struct PixelResidual {
  double du, dv;
};
PixelResidual ImageResidual(const Adjustment& adj, size_t t) {
  const Term& term = adj.terms()[t];
  const double s = adj.project().observations[term.index].sigma_px;
  // The statistics are in the camera's y-up frame; v grows downwards.
  return {adj.statistics().e[t][0] * s, -adj.statistics().e[t][1] * s};
}

}  // namespace

plot::Figure ResidualFigure(const Adjustment& adj) {
  const Project& p = adj.project();
  std::vector<std::string> images;
  for (const BlockSpec& b : p.blocks)
    for (const ImageSpec& im : b.images) images.push_back(im.id);
  const int n = std::max<int>(1, static_cast<int>(images.size()));
  const int cols = std::max(1, static_cast<int>(std::ceil(std::sqrt(n * 1.25))));
  const int rows = (n + cols - 1) / cols;
  const double aspect = p.camera.width > 0 ? static_cast<double>(p.camera.height) / p.camera.width : 0.75;
  const int width = 1400, height = std::clamp(static_cast<int>(80 + rows * (width / cols) * aspect * 1.25), 400, 9000);
  double vmax = 1e-9;
  for (size_t t = 0; t < adj.terms().size(); ++t)
    if (adj.terms()[t].kind == TermKind::kImage && adj.terms()[t].active) {
      const PixelResidual r = ImageResidual(adj, t);
      vmax = std::max(vmax, std::hypot(r.du, r.dv));
    }
  const double gain = 0.12 * p.camera.width / vmax;  // the largest residual spans 12 % of the frame
  plot::Figure f(Fmt("image residuals, magnified: the largest (%.3f px) is drawn as 12 %% of the frame width; "
                     "red dots: rejected",
                     vmax),
                 width, height);
  f.columns = cols;
  std::unordered_map<std::string, size_t> index;
  for (size_t i = 0; i < images.size(); ++i) {
    plot::Axes& a = f.Add(images[i], "", "");
    a.tick_labels = a.grid = false;
    a.y_down = a.equal_aspect = true;
    a.x_range = plot::Range{0, static_cast<double>(std::max(1, p.camera.width))};
    a.y_range = plot::Range{0, static_cast<double>(std::max(1, p.camera.height))};
    a.Vectors("", {}, {}, {}, {}).colour = plot::PaletteColour(0);
    a.Points("", {}, {}).colour = plot::Rgb{214, 39, 40};
    index[images[i]] = i;
  }
  for (size_t t = 0; t < adj.terms().size(); ++t) {
    const Term& term = adj.terms()[t];
    if (term.kind != TermKind::kImage) continue;
    const ObservationSpec& ob = p.observations[term.index];
    const auto it = index.find(ob.image);
    if (it == index.end()) continue;
    plot::Axes& a = f.panels[it->second];
    if (!term.active) {
      a.series[1].x.push_back(ob.u_px);
      a.series[1].y.push_back(ob.v_px);
      continue;
    }
    const PixelResidual r = ImageResidual(adj, t);
    plot::Series& v = a.series[0];
    v.x.push_back(ob.u_px);
    v.y.push_back(ob.v_px);
    v.dx.push_back(r.du * gain);
    v.dy.push_back(r.dv * gain);
  }
  return f;
}

plot::Figure PointSigmaFigure(const Adjustment& adj) {
  const Project& p = adj.project();
  std::vector<double> d, s;
  for (size_t k = 0; k < p.points.size(); ++k) {
    const double* x = adj.point_params(static_cast<int>(k));
    const Eigen::Matrix3d c = adj.PointCovariance(static_cast<int>(k));
    d.push_back(std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]));
    s.push_back((std::sqrt(c(0, 0)) + std::sqrt(c(1, 1)) + std::sqrt(c(2, 2))) / 3.0 * 1000.0);
  }
  plot::Figure f("point σ (mean of X, Y, Z) against the distance from the centre (thesis Fig. 7/22)");
  plot::Axes& a = f.Add("", "distance from the centre (m)", "σ (mm)");
  const Eigen::Vector3d c = Fit2(d, s);
  double sum2 = 0;
  for (size_t k = 0; k < d.size(); ++k) sum2 += std::pow(s[k] - (c(0) + c(1) * d[k] + c(2) * d[k] * d[k]), 2);
  const double spread = d.size() > 3 ? std::sqrt(sum2 / static_cast<double>(d.size() - 3)) : 0.0;
  const double dmax = d.empty() ? 1.0 : *std::max_element(d.begin(), d.end());
  std::vector<double> fx, fy, lo, hi;
  for (int k = 0; k <= 100; ++k) {
    const double x = dmax * k / 100.0, y = c(0) + c(1) * x + c(2) * x * x;
    fx.push_back(x), fy.push_back(y), lo.push_back(y - spread), hi.push_back(y + spread);
  }
  if (d.size() >= 3) a.Band("fit ± 1 s.d. of the points about it", fx, lo, hi);
  a.Points("points", d, s).mark_scale = 0.8;
  if (d.size() >= 3) {
    a.Line("2nd-order fit", fx, fy).width = 2.5;
    a.notes.push_back(Polynomial(c) + Fmt(" (mm); s.d. about it %.3g mm", spread));
  }
  return f;
}

plot::Figure ThetaNuFigure(const Adjustment& adj) {
  const Project& p = adj.project();
  Adjustment& a = const_cast<Adjustment&>(adj);  // image_params() hands out the solver's blocks
  std::vector<double> k_th, k_nu, th, nu, sth, snu;
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    if (!p.blocks[b].circular) continue;
    for (size_t i = 0; i < p.blocks[b].images.size(); ++i) {
      double* im = a.image_params(static_cast<int>(b), static_cast<int>(i));
      const double k = static_cast<double>(th.size());
      k_th.push_back(k - 0.15), k_nu.push_back(k + 0.15);
      th.push_back(RadToDeg(im[1])), nu.push_back(RadToDeg(im[2]));
      sth.push_back(RadToDeg(adj.Sigma(im, 1))), snu.push_back(RadToDeg(adj.Sigma(im, 2)));
    }
  }
  plot::Figure f("θ and ν of every image with ±1σ (thesis Fig. 20)");
  plot::Axes& ax = f.Add("", "image (the blocks one after the other)", "angle (°)");
  ax.ErrorBars("θ ± 1σ", k_th, th, sth);
  ax.ErrorBars("ν ± 1σ", k_nu, nu, snu);
  return f;
}

plot::Figure PlanFigure(const Adjustment& adj) {
  const Project& p = adj.project();
  plot::Figure f("plan view (X right, Z up): points coloured by σ, images' centres and viewing directions", 900, 860);
  plot::Axes& a = f.Add("", "X (m)", "Z (m)");
  a.equal_aspect = true;
  std::vector<double> x, z, sig;
  double ext = 0;
  for (size_t k = 0; k < p.points.size(); ++k) {
    const double* pt = adj.point_params(static_cast<int>(k));
    const Eigen::Matrix3d c = adj.PointCovariance(static_cast<int>(k));
    x.push_back(pt[0]), z.push_back(pt[2]), sig.push_back(std::sqrt(c.trace() / 3.0) * 1000.0);
    ext = std::max({ext, std::fabs(pt[0]), std::fabs(pt[2])});
  }
  a.Coloured("points", x, z, sig, "σ (mm, rms of X, Y, Z)").mark_scale = 0.9;
  const double arrow = 0.08 * std::max(ext, 1.0);
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    std::vector<double> cx, cz, dx, dz;
    for (size_t i = 0; i < p.blocks[b].images.size(); ++i) {
      const Pose<double> pose = adj.ImagePose(static_cast<int>(b), static_cast<int>(i));
      cx.push_back(pose.center[0]), cz.push_back(pose.center[2]);
      // Viewing direction: -(row 3 of R).
      dx.push_back(-pose.cam_from_object.m[2][0] * arrow), dz.push_back(-pose.cam_from_object.m[2][2] * arrow);
    }
    a.Vectors("block " + p.blocks[b].id + " views", cx, cz, dx, dz).colour = plot::PaletteColour(2 + static_cast<int>(b));
  }
  return f;
}

std::vector<std::string> WriteReportPlots(const Adjustment& adj, const std::string& dir, unsigned formats) {
  std::vector<std::string> files;
  auto add = [&](const plot::Figure& f, const char* name) {
    for (const std::string& w : plot::Write(f, dir + "/" + name, formats)) files.push_back(w);
  };
  add(ResidualFigure(adj), "residuals");
  add(PointSigmaFigure(adj), "point_sigma");
  if (adj.project().model != BlockModel::kBasic) add(ThetaNuFigure(adj), "theta_nu");
  add(PlanFigure(adj), "plan");
  return files;
}

std::vector<std::string> PlotLogLog(const std::vector<PlotSeries>& series, const std::string& title,
                                    const std::string& x_label, const std::string& y_label, const std::string& path) {
  plot::Figure f(title);
  plot::Axes& a = f.Add("", x_label, y_label);
  a.log_x = a.log_y = true;
  for (const PlotSeries& s : series) a.Line(s.name, s.x, s.y).marks = true;
  const bool png = path.size() > 4 && path.compare(path.size() - 4, 4, ".png") == 0;
  return plot::Write(f, png ? path.substr(0, path.size() - 4) : path);
}

}  // namespace cib::adjust
