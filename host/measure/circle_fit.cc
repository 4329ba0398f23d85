#include "measure/circle_fit.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace cib::measure {
namespace {

cv::Point2d Apply(const cv::Matx33d& h, double x, double y) {
  const double w = h(2, 0) * x + h(2, 1) * y + h(2, 2);
  return {(h(0, 0) * x + h(0, 1) * y + h(0, 2)) / w, (h(1, 0) * x + h(1, 1) * y + h(1, 2)) / w};
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

// Distance of a point from the conic, to first order: |Q(p)| / |grad Q(p)|.
double ConicDistance(const double c[6], double x, double y) {
  const double q = c[0] * x * x + c[1] * x * y + c[2] * y * y + c[3] * x + c[4] * y + c[5];
  const double gx = 2 * c[0] * x + c[1] * y + c[3], gy = c[1] * x + 2 * c[2] * y + c[4];
  const double g = std::hypot(gx, gy);
  return g > 0 ? std::abs(q) / g : 1e9;
}

}  // namespace

bool SampleBilinear(const cv::Mat& grey, double u, double v, double* value) {
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  if (u0 < 0 || v0 < 0 || u0 + 1 >= grey.cols || v0 + 1 >= grey.rows) return false;
  const double fu = u - u0, fv = v - v0;
  const uchar* r0 = grey.ptr<uchar>(v0);
  const uchar* r1 = grey.ptr<uchar>(v0 + 1);
  *value = (1 - fv) * ((1 - fu) * r0[u0] + fu * r0[u0 + 1]) + fv * ((1 - fu) * r1[u0] + fu * r1[u0 + 1]);
  return true;
}

bool FitEllipseConic(const std::vector<cv::Point2d>& pts, double conic[6]) {
  if (pts.size() < 6) return false;
  double mx = 0, my = 0;
  for (const auto& p : pts) mx += p.x, my += p.y;
  mx /= pts.size(), my /= pts.size();
  double s = 0;
  for (const auto& p : pts) s += (p.x - mx) * (p.x - mx) + (p.y - my) * (p.y - my);
  s = std::sqrt(s / pts.size());
  if (!(s > 0)) return false;
  Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Zero();
  for (const auto& p : pts) {
    const double x = (p.x - mx) / s, y = (p.y - my) / s;
    Eigen::Matrix<double, 6, 1> row;
    row << x * x, x * y, y * y, x, y, 1.0;
    m += row * row.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(m);
  const Eigen::Matrix<double, 6, 1> a = es.eigenvectors().col(0);  // smallest eigenvalue
  if (a(1) * a(1) - 4 * a(0) * a(2) >= 0) return false;            // not an ellipse
  // Undo the normalisation x' = (x - mx) / s.
  const double A = a(0) / (s * s), B = a(1) / (s * s), C = a(2) / (s * s), D = a(3) / s, E = a(4) / s, F = a(5);
  conic[0] = A;
  conic[1] = B;
  conic[2] = C;
  conic[3] = D - 2 * A * mx - B * my;
  conic[4] = E - 2 * C * my - B * mx;
  conic[5] = A * mx * mx + B * mx * my + C * my * my - D * mx - E * my + F;
  return true;
}

bool ConicCentre(const double c[6], double* u, double* v) {
  // Gradient zero: [2a b; b 2c] (u, v) = -(d, e).
  const double det = 4 * c[0] * c[2] - c[1] * c[1];
  if (std::abs(det) < 1e-300) return false;
  *u = (-2 * c[2] * c[3] + c[1] * c[4]) / det;
  *v = (-2 * c[0] * c[4] + c[1] * c[3]) / det;
  return true;
}

bool PerspectiveBias(const cv::Matx33d& h, double radius, double* bias_u, double* bias_v) {
  // The circle's conic mapped by the homography: C_img = H^-T diag(1, 1, -rho^2) H^-1.
  const cv::Matx33d hi = h.inv();
  const cv::Matx33d cp(1, 0, 0, 0, 1, 0, 0, 0, -radius * radius);
  const cv::Matx33d ci = hi.t() * cp * hi;
  const double mapped[6] = {ci(0, 0), 2 * ci(0, 1), ci(1, 1), 2 * ci(0, 2), 2 * ci(1, 2), ci(2, 2)};
  double mu, mv;
  if (!ConicCentre(mapped, &mu, &mv)) return false;
  const cv::Point2d c0 = Apply(h, 0, 0);
  *bias_u = mu - c0.x, *bias_v = mv - c0.y;
  return std::isfinite(*bias_u) && std::isfinite(*bias_v);
}

CircleFit FitCircle(const cv::Mat& grey, const CircleGuide& g) {
  CircleFit out;
  out.rays = g.rays;
  const cv::Matx33d& h = g.plane_to_image;
  // Plateau levels: inner from every ray's samples inside r_inner, outer per ray.
  struct Profile {
    std::vector<cv::Point2d> pts;
    std::vector<double> val;
    std::vector<double> r;
  };
  std::vector<Profile> profiles(g.rays);
  std::vector<double> inner;
  for (int k = 0; k < g.rays; ++k) {
    const double th = 2 * M_PI * (k + 0.5) / g.rays;
    const double cx = std::cos(th), sy = std::sin(th);
    const cv::Point2d a = Apply(h, 0.5 * g.r_inner * cx, 0.5 * g.r_inner * sy);
    const cv::Point2d b = Apply(h, g.r_outer * cx, g.r_outer * sy);
    const double len_px = std::hypot(b.x - a.x, b.y - a.y);
    const int n = std::max(8, static_cast<int>(std::ceil(len_px / 0.2)));
    Profile& p = profiles[k];
    for (int i = 0; i <= n; ++i) {
      const double r = 0.5 * g.r_inner + (g.r_outer - 0.5 * g.r_inner) * i / n;
      const cv::Point2d q = Apply(h, r * cx, r * sy);
      double val;
      if (!SampleBilinear(grey, q.x, q.y, &val)) {
        p.pts.clear();
        break;
      }
      p.pts.push_back(q), p.val.push_back(val), p.r.push_back(r);
      if (r <= g.r_inner) inner.push_back(val);
    }
  }
  if (inner.empty()) {
    out.why = "outside image";
    return out;
  }
  const double inner_level = Median(inner);
  std::vector<double> outer_all, outer_ray(profiles.size(), -1.0), blur;
  std::vector<cv::Point2d> edges;
  for (size_t k = 0; k < profiles.size(); ++k) {
    const Profile& p = profiles[k];
    double so = 0;
    int no = 0;
    for (size_t i = 0; i < p.val.size(); ++i)
      if (p.r[i] >= g.r_outer_level) so += p.val[i], ++no;
    if (no == 0) continue;
    outer_ray[k] = so / no;
    outer_all.push_back(outer_ray[k]);
  }
  // The outer plateau: near a coded target's circle some rays run towards black marker cells whose
  // blur darkens their outer samples; one robust level for all rays keeps the mid level the same
  // around the circle, so that darkening does not pull the edge points unevenly.
  const double outer_global = Median(outer_all);
  for (size_t k = 0; k < profiles.size(); ++k) {
    const Profile& p = profiles[k];
    if (p.pts.empty() || outer_ray[k] < 0) continue;
    const double outer_level = g.global_outer ? outer_global : outer_ray[k];
    const double contrast = outer_level - inner_level;
    if (std::abs(contrast) < 15.0) continue;
    const double mid = 0.5 * (inner_level + outer_level);
    // The crossing nearest the nominal radius.
    double best = 1e9;
    cv::Point2d edge;
    size_t at = 0;
    for (size_t i = 0; i + 1 < p.val.size(); ++i) {
      const double d0 = p.val[i] - mid, d1 = p.val[i + 1] - mid;
      if ((d0 < 0) == (d1 < 0) || d0 == d1) continue;
      const double t = d0 / (d0 - d1);
      const double r = p.r[i] + t * (p.r[i + 1] - p.r[i]);
      if (std::abs(r - g.radius) < best) {
        best = std::abs(r - g.radius);
        edge = p.pts[i] + t * (p.pts[i + 1] - p.pts[i]);
        at = i;
      }
    }
    if (best > 0.5 * g.radius) continue;
    if (g.gradient_peak) {
      // Refine to the steepest point of the profile (the inflection of a blurred step): unlike the
      // mid-level crossing it does not depend on plateau levels, which the blur of neighbouring
      // marker cells pulls down unevenly around the circle. Central differences smoothed over
      // +-2 samples, parabola through the peak.
      const int m = static_cast<int>(p.val.size());
      std::vector<double> d(m, 0.0);
      for (int i = 3; i + 3 < m; ++i) {
        double acc = 0;
        for (int k = -2; k <= 2; ++k) acc += (3 - std::abs(k)) * (p.val[i + k + 1] - p.val[i + k - 1]);
        d[i] = acc;
      }
      const double step = cv::norm(p.pts[1] - p.pts[0]);
      const int span = std::max(2, static_cast<int>(std::ceil(1.5 / std::max(step, 1e-6))));
      int peak = -1;
      double best_d = 0;
      for (int i = std::max(3, static_cast<int>(at) - span); i <= std::min(m - 4, static_cast<int>(at) + span); ++i)
        if (std::abs(d[i]) > best_d) best_d = std::abs(d[i]), peak = i;
      if (peak <= 3 || peak >= m - 4) continue;
      const double y0 = std::abs(d[peak - 1]), y1 = std::abs(d[peak]), y2 = std::abs(d[peak + 1]);
      const double den = y0 - 2 * y1 + y2;
      const double off = den < 0 ? std::clamp(0.5 * (y0 - y2) / den, -0.5, 0.5) : 0.0;
      // Profile index peak corresponds to the crossing between samples; pts are at integer indices.
      const double fi = peak + off;
      const int i0 = static_cast<int>(std::floor(fi));
      edge = p.pts[i0] + (fi - i0) * (p.pts[i0 + 1] - p.pts[i0]);
    }
    edges.push_back(edge);
    // Edge spread: steepest slope near the crossing; a Gaussian-blurred step of height D has
    // slope D / (sigma sqrt(2 pi)) at its middle.
    double slope = 0;
    for (size_t i = (at > 6 ? at - 6 : 0); i + 1 < p.val.size() && i <= at + 6; ++i) {
      const double step = cv::norm(p.pts[i + 1] - p.pts[i]);
      if (step > 0) slope = std::max(slope, std::abs(p.val[i + 1] - p.val[i]) / step);
    }
    if (slope > 0) blur.push_back(std::abs(contrast) / (slope * std::sqrt(2 * M_PI)));
  }
  out.inner_grey = inner_level;
  out.outer_grey = Median(outer_all);
  out.blur_sigma_px = Median(blur);
  if (edges.size() < 12 || edges.size() < static_cast<size_t>(0.6 * g.rays)) {
    out.why = "too few edge points";
    return out;
  }
  double conic[6];
  std::vector<cv::Point2d> used = edges;
  for (int pass = 0; pass < 3; ++pass) {
    if (!FitEllipseConic(used, conic)) {
      out.why = "no ellipse";
      return out;
    }
    std::vector<double> d;
    for (const auto& p : used) d.push_back(ConicDistance(conic, p.x, p.y));
    const double robust = 1.4826 * Median(d);
    const double limit = std::max(3.0 * robust, 0.05);
    std::vector<cv::Point2d> keep;
    for (size_t i = 0; i < used.size(); ++i)
      if (d[i] <= limit) keep.push_back(used[i]);
    if (keep.size() == used.size() || keep.size() < 12) break;
    used = keep;
  }
  if (!FitEllipseConic(used, conic)) {
    out.why = "no ellipse";
    return out;
  }
  double ss = 0;
  for (const auto& p : used) {
    const double d = ConicDistance(conic, p.x, p.y);
    ss += d * d;
  }
  const int n = static_cast<int>(used.size());
  out.edges_used = n;
  out.edge_rms_px = std::sqrt(ss / std::max(1, n - 5));
  double eu, ev;
  if (!ConicCentre(conic, &eu, &ev)) {
    out.why = "degenerate conic";
    return out;
  }
  // Semi-axes from the conic's quadratic form at the centre.
  {
    const double f0 = conic[0] * eu * eu + conic[1] * eu * ev + conic[2] * ev * ev + conic[3] * eu + conic[4] * ev + conic[5];
    Eigen::Matrix2d q;
    q << conic[0], 0.5 * conic[1], 0.5 * conic[1], conic[2];
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(q);
    const double l0 = es.eigenvalues()(0), l1 = es.eigenvalues()(1);
    if (-f0 / l0 > 0 && -f0 / l1 > 0) {
      out.semi_major_px = std::sqrt(std::max(-f0 / l0, -f0 / l1));
      out.semi_minor_px = std::sqrt(std::min(-f0 / l0, -f0 / l1));
    }
  }
  if (!PerspectiveBias(h, g.radius, &out.bias_u, &out.bias_v)) out.bias_u = out.bias_v = 0;
  out.u = eu - out.bias_u;
  out.v = ev - out.bias_v;
  // Independent edge samples: the bilinear profiles of neighbouring rays share pixels, so the
  // crossings decorrelate only over ~2 px of edge length (checked against rendered truth:
  // docs/benchmarks.md). N_eff = perimeter / 2 px, never more than the points used.
  double perimeter = 0;
  for (size_t i = 0; i < used.size(); ++i) perimeter += cv::norm(used[(i + 1) % used.size()] - used[i]);
  const double n_eff = std::clamp(0.5 * perimeter, 6.0, static_cast<double>(n));
  out.sigma_u = out.sigma_v = out.edge_rms_px * std::sqrt(2.0 / n_eff);
  out.edges = used;
  out.ok = true;
  return out;
}

}  // namespace cib::measure
