#include "measure/lsq_match.h"

#include <Eigen/Dense>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "measure/circle_fit.h"

namespace cib::measure {

cv::Mat CutTemplate(const cv::Mat& grey, cv::Point2d centre, int half) {
  cv::Mat t(2 * half + 1, 2 * half + 1, CV_32F, cv::Scalar(0));
  for (int r = -half; r <= half; ++r)
    for (int c = -half; c <= half; ++c) {
      double v = 0;
      SampleBilinear(grey, centre.x + c, centre.y + r, &v);
      t.at<float>(r + half, c + half) = static_cast<float>(v);
    }
  return t;
}

NccResult NccSearch(const cv::Mat& grey, const cv::Mat& templ, cv::Point2d predicted, int search_px, double threshold) {
  NccResult out;
  const int half = templ.cols / 2;
  const int x0 = static_cast<int>(std::lround(predicted.x)) - search_px - half;
  const int y0 = static_cast<int>(std::lround(predicted.y)) - search_px - half;
  cv::Rect roi(x0, y0, 2 * (search_px + half) + 1, 2 * (search_px + half) + 1);
  roi &= cv::Rect(0, 0, grey.cols, grey.rows);
  if (roi.width < templ.cols + 2 || roi.height < templ.rows + 2) return out;
  cv::Mat win;
  grey(roi).convertTo(win, CV_32F);
  cv::Mat rho;
  cv::matchTemplate(win, templ, rho, cv::TM_CCOEFF_NORMED);  // eq. (38) at every shift
  double best;
  cv::Point at;
  cv::minMaxLoc(rho, nullptr, &best, nullptr, &at);
  out.rho = best;
  // Parabola through the peak and its neighbours, per axis.
  double dx = 0, dy = 0;
  if (at.x > 0 && at.x + 1 < rho.cols) {
    const double a = rho.at<float>(at.y, at.x - 1), b = rho.at<float>(at.y, at.x), c = rho.at<float>(at.y, at.x + 1);
    if (a - 2 * b + c < 0) dx = 0.5 * (a - c) / (a - 2 * b + c);
  }
  if (at.y > 0 && at.y + 1 < rho.rows) {
    const double a = rho.at<float>(at.y - 1, at.x), b = rho.at<float>(at.y, at.x), c = rho.at<float>(at.y + 1, at.x);
    if (a - 2 * b + c < 0) dy = 0.5 * (a - c) / (a - 2 * b + c);
  }
  out.position = {roi.x + at.x + half + dx, roi.y + at.y + half + dy};
  out.found = best >= threshold;
  return out;
}

namespace {

// One model: parameters p = [a0, b0, (a1, a2, b1, b2), r_s, r_t]; T(x, y) = (a0 + x + a1 x + a2 y,
// b0 + y + b1 x + b2 y) with (x, y) template coordinates about its centre (eq. 40 written as an
// increment of the identity).
LsqResult Solve(const cv::Mat& grey, const cv::Mat& f, cv::Point2d start, bool affine, int max_it) {
  LsqResult out;
  out.affine = affine;
  const int half = f.cols / 2;
  const int nu = affine ? 8 : 4;
  Eigen::VectorXd p = Eigen::VectorXd::Zero(nu);
  p(0) = start.x, p(1) = start.y;
  cv::Mat gx, gy, g32;
  // Gradients of the target image in a window (central differences).
  const int pad = half + 8;
  cv::Rect roi(static_cast<int>(start.x) - pad, static_cast<int>(start.y) - pad, 2 * pad + 1, 2 * pad + 1);
  if ((roi & cv::Rect(0, 0, grey.cols, grey.rows)) != roi) return out;
  grey(roi).convertTo(g32, CV_32F);
  cv::Sobel(g32, gx, CV_32F, 1, 0, 1, 0.5);
  cv::Sobel(g32, gy, CV_32F, 0, 1, 1, 0.5);
  auto sample = [&](const cv::Mat& m, double u, double v, double* val) {
    const double x = u - roi.x, y = v - roi.y;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    if (x0 < 1 || y0 < 1 || x0 + 2 >= m.cols || y0 + 2 >= m.rows) return false;
    const double fx = x - x0, fy = y - y0;
    *val = (1 - fy) * ((1 - fx) * m.at<float>(y0, x0) + fx * m.at<float>(y0, x0 + 1)) +
           fy * ((1 - fx) * m.at<float>(y0 + 1, x0) + fx * m.at<float>(y0 + 1, x0 + 1));
    return true;
  };
  const int n = f.rows * f.cols;
  Eigen::MatrixXd ata(nu, nu);
  double vtv = 0;
  for (int it = 0; it < max_it; ++it) {
    ata.setZero();
    Eigen::VectorXd atl = Eigen::VectorXd::Zero(nu);
    vtv = 0;
    const double rs = p(nu - 2), rt = p(nu - 1);
    for (int r = -half; r <= half; ++r)
      for (int c = -half; c <= half; ++c) {
        double u = p(0) + c, v = p(1) + r;
        if (affine) u += p(2) * c + p(3) * r, v += p(4) * c + p(5) * r;
        double g, dgx, dgy;
        if (!sample(g32, u, v, &g) || !sample(gx, u, v, &dgx) || !sample(gy, u, v, &dgy)) return out;
        const double model = g + rs + g * rt;
        const double l = f.at<float>(r + half, c + half) - model;  // observed minus modelled
        Eigen::VectorXd a(nu);
        const double sx = (1 + rt) * dgx, sy = (1 + rt) * dgy;
        a(0) = sx, a(1) = sy;
        if (affine) a(2) = sx * c, a(3) = sx * r, a(4) = sy * c, a(5) = sy * r;
        a(nu - 2) = 1.0, a(nu - 1) = g;
        ata += a * a.transpose();
        atl += a * l;
        vtv += l * l;
      }
    const Eigen::VectorXd dp = ata.ldlt().solve(atl);
    if (!dp.allFinite()) return out;
    p += dp;
    out.iterations = it + 1;
    if (std::abs(p(0) - start.x) > half || std::abs(p(1) - start.y) > half) return out;  // ran away
    if (std::abs(dp(0)) < 1e-4 && std::abs(dp(1)) < 1e-4) break;
  }
  out.sigma0_grey = std::sqrt(vtv / std::max(1, n - nu));
  const Eigen::MatrixXd cov = out.sigma0_grey * out.sigma0_grey * ata.inverse();
  out.position = {p(0), p(1)};
  out.sigma_u = std::sqrt(cov(0, 0));
  out.sigma_v = std::sqrt(cov(1, 1));
  out.r_s = p(nu - 2), out.r_t = p(nu - 1);
  out.ok = std::isfinite(out.sigma_u) && std::isfinite(out.sigma_v);
  return out;
}

}  // namespace

LsqResult LsqMatch(const cv::Mat& grey, const cv::Mat& templ, cv::Point2d start, const LsqOptions& opt) {
  LsqResult shift = Solve(grey, templ, start, false, opt.max_iterations);
  if (!opt.try_affine || !shift.ok) {
    shift.sigma0_shift = shift.sigma0_grey;
    return shift;
  }
  LsqResult aff = Solve(grey, templ, shift.position, true, opt.max_iterations);
  const bool take_affine = aff.ok && aff.sigma0_grey < (1.0 - opt.affine_gain) * shift.sigma0_grey;
  LsqResult& out = take_affine ? aff : shift;
  out.sigma0_shift = shift.sigma0_grey;
  out.sigma0_affine = aff.ok ? aff.sigma0_grey : 0;
  return out;
}

}  // namespace cib::measure
