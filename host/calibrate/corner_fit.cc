#include "calibrate/corner_fit.h"

#include <Eigen/Dense>

#include <cmath>
#include <vector>

namespace cib::calibrate {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInvSqrt2Pi = 0.39894228040143267794;

double Phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
double phi(double x) { return kInvSqrt2Pi * std::exp(-0.5 * x * x); }

// The blurred X-junction and its derivatives by s1, s2 and rho.
struct Junction {
  double x, d_s1, d_s2, d_rho;
};
Junction EvalJunction(double s1, double s2, double rho) {
  const double q2 = 1.0 - rho * rho, q = std::sqrt(q2);
  Junction j;
  j.x = 1.0 - 2.0 * Phi(s1) - 2.0 * Phi(s2) + 4.0 * BivariateNormalCdf(s1, s2, rho);
  j.d_s1 = phi(s1) * (4.0 * Phi((s2 - rho * s1) / q) - 2.0);
  j.d_s2 = phi(s2) * (4.0 * Phi((s1 - rho * s2) / q) - 2.0);
  j.d_rho = 4.0 * std::exp(-(s1 * s1 - 2.0 * rho * s1 * s2 + s2 * s2) / (2.0 * q2)) / (2.0 * kPi * q);
  return j;
}

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;
enum { kCu, kCv, kTh1, kTh2, kBlur, kMu, kA, kGu, kGv };

struct Window {
  cv::Point2d start;
  std::vector<double> du, dv, g;  // pixel offsets from start, grey values
};

// Residuals (grey - model) and, if asked, the Jacobian of the model; returns v'v.
double Evaluate(const Window& w, const Vec9& q, Eigen::MatrixXd* jac, Eigen::VectorXd* res) {
  const size_t n = w.g.size();
  const double c1 = std::cos(q[kTh1]), s1n = std::sin(q[kTh1]), c2 = std::cos(q[kTh2]), s2n = std::sin(q[kTh2]);
  const double rho = c1 * c2 + s1n * s2n, sb = q[kBlur];
  const double drho_dth1 = -std::sin(q[kTh1] - q[kTh2]);
  if (jac) jac->resize(static_cast<Eigen::Index>(n), 9);
  if (res) res->resize(static_cast<Eigen::Index>(n));
  double ss = 0;
  for (size_t i = 0; i < n; ++i) {
    const double pu = w.du[i] - q[kCu], pv = w.dv[i] - q[kCv];  // p - c
    const double a = (c1 * pu + s1n * pv) / sb, b = (c2 * pu + s2n * pv) / sb;
    const Junction j = EvalJunction(a, b, rho);
    const double model = q[kMu] + q[kGu] * w.du[i] + q[kGv] * w.dv[i] + q[kA] * j.x;
    const double r = w.g[i] - model;
    ss += r * r;
    if (res) (*res)[static_cast<Eigen::Index>(i)] = r;
    if (!jac) continue;
    const double A = q[kA];
    auto row = jac->row(static_cast<Eigen::Index>(i));
    row[kCu] = A * (j.d_s1 * (-c1 / sb) + j.d_s2 * (-c2 / sb));
    row[kCv] = A * (j.d_s1 * (-s1n / sb) + j.d_s2 * (-s2n / sb));
    row[kTh1] = A * (j.d_s1 * (-s1n * pu + c1 * pv) / sb + j.d_rho * drho_dth1);
    row[kTh2] = A * (j.d_s2 * (-s2n * pu + c2 * pv) / sb - j.d_rho * drho_dth1);
    row[kBlur] = A * (j.d_s1 * (-a / sb) + j.d_s2 * (-b / sb));
    row[kMu] = 1.0;
    row[kA] = j.x;
    row[kGu] = w.du[i];
    row[kGv] = w.dv[i];
  }
  return ss;
}

// The linear parameters (mu, A, gu, gv) for the geometry in q.
void SolveLinear(const Window& w, Vec9* q) {
  Eigen::MatrixXd jac;
  Eigen::VectorXd res;
  Evaluate(w, *q, &jac, &res);
  Eigen::MatrixXd lin(jac.rows(), 4);
  lin << jac.col(kMu), jac.col(kA), jac.col(kGu), jac.col(kGv);
  Eigen::VectorXd g(jac.rows());
  for (Eigen::Index i = 0; i < g.size(); ++i) g[i] = w.g[static_cast<size_t>(i)];
  const Eigen::Vector4d x = lin.colPivHouseholderQr().solve(g);
  (*q)[kMu] = x[0], (*q)[kA] = x[1], (*q)[kGu] = x[2], (*q)[kGv] = x[3];
}

double Angle(cv::Vec2d dir) { return std::atan2(dir[0], -dir[1]); }  // of the normal (-dy, dx)

}  // namespace

double BivariateNormalCdf(double a, double b, double rho) {
  // Phi2 = Phi(a) Phi(b) + 1 / (2 pi) int_0^asin(rho) exp(-(a^2 + b^2 - 2 a b sin t) / (2 cos^2 t)) dt
  // (Sheppard), the integral by 16-point Gauss-Legendre: smooth for |rho| below ~0.95.
  static const double x[8] = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274, 0.6178762444026438,
                              0.7554044083550030, 0.8656312023878318, 0.9445750230732326, 0.9894009349916499};
  static const double wt[8] = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025, 0.1495959888165767,
                               0.1246289712555339, 0.0951585116824928, 0.0622535239386479, 0.0271524594117541};
  const double top = std::asin(rho), half = 0.5 * top;
  double sum = 0;
  for (int k = 0; k < 8; ++k) {
    for (const double sign : {-1.0, 1.0}) {
      const double t = half + sign * half * x[k], st = std::sin(t), ct = std::cos(t);
      sum += wt[k] * std::exp(-(a * a + b * b - 2.0 * a * b * st) / (2.0 * ct * ct));
    }
  }
  return Phi(a) * Phi(b) + half * sum / (2.0 * kPi);
}

CornerFit FitCorner(const cv::Mat& grey, cv::Point2d start, cv::Vec2d dir1, cv::Vec2d dir2, const CornerFitOptions& o) {
  CornerFit out;
  CV_Assert(grey.type() == CV_8UC1);
  Window w;
  w.start = start;
  const double r2 = o.radius_px * o.radius_px;
  const int u0 = static_cast<int>(std::floor(start.x - o.radius_px)), u1 = static_cast<int>(std::ceil(start.x + o.radius_px));
  const int v0 = static_cast<int>(std::floor(start.y - o.radius_px)), v1 = static_cast<int>(std::ceil(start.y + o.radius_px));
  if (u0 < 0 || v0 < 0 || u1 >= grey.cols || v1 >= grey.rows) {
    out.why = "too close to the frame's edge";
    return out;
  }
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const double du = u - start.x, dv = v - start.y;
      if (du * du + dv * dv > r2) continue;
      w.du.push_back(du), w.dv.push_back(dv), w.g.push_back(grey.at<unsigned char>(v, u));
    }
  out.pixels = static_cast<int>(w.g.size());
  Vec9 q = Vec9::Zero();
  q[kTh1] = Angle(dir1), q[kTh2] = Angle(dir2), q[kBlur] = 1.0;
  if (std::abs(std::cos(q[kTh1] - q[kTh2])) > o.max_abs_rho) {
    out.why = "the edges are nearly parallel";
    return out;
  }
  SolveLinear(w, &q);

  Eigen::MatrixXd jac;
  Eigen::VectorXd res;
  double cost = Evaluate(w, q, &jac, &res), lambda = 1e-3;
  bool converged = false;
  for (out.iterations = 0; out.iterations < o.max_iterations && !converged; ++out.iterations) {
    const Mat9 n = jac.transpose() * jac;
    const Vec9 g = jac.transpose() * res;
    bool accepted = false;
    while (!accepted && lambda < 1e8) {
      Mat9 damped = n;
      damped.diagonal() *= 1.0 + lambda;
      const Vec9 step = damped.ldlt().solve(g);
      Vec9 trial = q + step;
      const bool sane = trial[kBlur] > 0.05 && std::abs(std::cos(trial[kTh1] - trial[kTh2])) < 0.995;
      const double trial_cost = sane ? Evaluate(w, trial, nullptr, nullptr) : HUGE_VAL;
      if (trial_cost < cost) {
        converged = std::hypot(step[kCu], step[kCv]) < 1e-5 || cost - trial_cost < 1e-12 * cost;
        q = trial;
        cost = Evaluate(w, q, &jac, &res);
        lambda = std::max(1e-9, lambda * 0.1);
        accepted = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!accepted) converged = true;  // no step lowers the cost: at the minimum to rounding
  }
  out.uv = start + cv::Point2d(q[kCu], q[kCv]);
  out.blur_px = q[kBlur];
  out.contrast = q[kA];
  const int dof = out.pixels - 9;
  out.sigma0_grey = dof > 0 ? std::sqrt(cost / dof) : 0.0;
  if (std::abs(q[kA]) < o.min_contrast) {
    out.why = "too little contrast";
    return out;
  }
  if (std::hypot(q[kCu], q[kCv]) > o.max_shift_px) {
    out.why = "the fit left the start by more than " + std::to_string(o.max_shift_px) + " px";
    return out;
  }
  if (q[kBlur] > 0.5 * o.radius_px) {
    out.why = "blurred beyond the window";
    return out;
  }
  if (std::abs(std::cos(q[kTh1] - q[kTh2])) > o.max_abs_rho) {
    out.why = "the edges are nearly parallel";
    return out;
  }
  const Mat9 n = jac.transpose() * jac;
  const Eigen::Matrix2d cov = out.sigma0_grey * out.sigma0_grey * n.inverse().topLeftCorner<2, 2>();
  out.sigma_u = std::sqrt(cov(0, 0));
  out.sigma_v = std::sqrt(cov(1, 1));
  out.ok = std::isfinite(out.sigma_u) && std::isfinite(out.sigma_v);
  if (!out.ok) out.why = "singular fit";
  return out;
}

}  // namespace cib::calibrate
