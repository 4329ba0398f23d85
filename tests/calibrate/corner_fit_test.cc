// The least-squares corner fit (host/calibrate/corner_fit.h) on synthetic X-junctions with a known
// corner: no bias at any sub-pixel position and edge angle, a sigma that matches the actual scatter
// under noise (Monte Carlo), and no corner where there is none.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>

#include "calibrate/corner_fit.h"

namespace cib::calibrate {
namespace {

// An X-junction of two straight edges through (cu, cv) at angles a1, a2 (deg, of the edge lines),
// dark/bright 40/220, as a camera sees it: blurred by the optics (a Gaussian of `blur` px), then
// integrated over each pixel (CV_32F). Rendered 24 x finer (each fine pixel from 4 x 4 samples),
// blurred there, averaged down.
cv::Mat Junction(double cu, double cv_, double a1, double a2, double blur) {
  const int size = 29, f = 24, n = size * f;
  cv::Mat fine(n, n, CV_32F);
  const double t1 = a1 * M_PI / 180, t2 = a2 * M_PI / 180;
  const double n1[2] = {-std::sin(t1), std::cos(t1)}, n2[2] = {-std::sin(t2), std::cos(t2)};
  for (int v = 0; v < n; ++v)
    for (int u = 0; u < n; ++u) {
      double sum = 0;
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
          // Pixel (0, 0) covers [-0.5, 0.5]^2 (OpenCV's pixel centres at integer coordinates).
          const double x = (u + (j + 0.5) / 4) / f - 0.5 - cu, y = (v + (i + 0.5) / 4) / f - 0.5 - cv_;
          const double s = (n1[0] * x + n1[1] * y) * (n2[0] * x + n2[1] * y);
          sum += s > 0 ? 220.0 : 40.0;
        }
      fine.at<float>(v, u) = static_cast<float>(sum / 16);
    }
  if (blur > 0) cv::GaussianBlur(fine, fine, cv::Size(0, 0), blur * f);
  cv::Mat img;
  cv::resize(fine, img, cv::Size(size, size), 0, 0, cv::INTER_AREA);
  return img;
}

// The camera's frame of it: noise, 8-bit quantisation.
cv::Mat Frame(const cv::Mat& junction, double noise, uint64_t seed) {
  cv::Mat img = junction.clone();
  if (noise > 0) {
    cv::Mat z(img.size(), CV_32F);
    cv::RNG rng(seed);
    rng.fill(z, cv::RNG::NORMAL, 0.0, noise);
    img += z;
  }
  cv::Mat out;
  img.convertTo(out, CV_8U);
  return out;
}

cv::Vec2d Dir(double deg) { return {std::cos(deg * M_PI / 180), std::sin(deg * M_PI / 180)}; }

TEST(CornerFit, BivariateNormalMatchesKnownValues) {
  EXPECT_NEAR(BivariateNormalCdf(0, 0, 0.5), 0.25 + std::asin(0.5) / (2 * M_PI), 1e-12);
  EXPECT_NEAR(BivariateNormalCdf(0.3, -0.7, 0.0), 0.5 * std::erfc(-0.3 / std::sqrt(2.0)) * 0.5 * std::erfc(0.7 / std::sqrt(2.0)), 1e-12);
  // int_-inf^a phi(x) Phi((b - rho x) / sqrt(1 - rho^2)) dx by a fine midpoint rule: 0.5400228303
  EXPECT_NEAR(BivariateNormalCdf(1.0, 0.5, -0.6), 0.5400228303, 1e-8);
}

TEST(CornerFit, UnbiasedAtAnySubPixelPositionAndAngle) {
  for (const auto& [a1, a2] : {std::pair{0.0, 90.0}, {20.0, 95.0}, {-30.0, 35.0}, {10.0, 140.0}}) {
    for (int k = 0; k < 3; ++k) {
      const double cu = 14.0 + 0.29 * k, cv_ = 14.0 - 0.37 * k;
      const cv::Mat img = Frame(Junction(cu, cv_, a1, a2, 0.8), 0.0, 1);
      CornerFitOptions o;
      const CornerFit f = FitCorner(img, {14.4, 13.6}, Dir(a1 + 3), Dir(a2 - 3), o);
      ASSERT_TRUE(f.ok) << f.why;
      EXPECT_NEAR(f.uv.x, cu, 0.01) << a1 << " " << a2 << " k " << k;
      EXPECT_NEAR(f.uv.y, cv_, 0.01) << a1 << " " << a2 << " k " << k;
      EXPECT_NEAR(std::abs(f.contrast), 90.0, 5.0);
    }
  }
}

TEST(CornerFit, SigmaMatchesTheScatterUnderNoise) {
  const double cu = 14.3, cv_ = 13.8, noise = 4.0;
  double ss_u = 0, ss_v = 0, pred = 0;
  const int runs = 100;
  const cv::Mat junction = Junction(cu, cv_, 15, 100, 1.0);
  for (int r = 0; r < runs; ++r) {
    const cv::Mat img = Frame(junction, noise, 100 + r);
    const CornerFit f = FitCorner(img, {14, 14}, Dir(15), Dir(100));
    ASSERT_TRUE(f.ok) << f.why;
    ss_u += (f.uv.x - cu) * (f.uv.x - cu), ss_v += (f.uv.y - cv_) * (f.uv.y - cv_);
    pred += 0.5 * (f.sigma_u * f.sigma_u + f.sigma_v * f.sigma_v);
    EXPECT_NEAR(f.sigma0_grey, noise, 0.25 * noise);  // the residuals are the noise (+ quantisation)
  }
  const double actual = std::sqrt(0.5 * (ss_u + ss_v) / runs), predicted = std::sqrt(pred / runs);
  EXPECT_GT(actual / predicted, 0.75) << actual << " vs " << predicted;
  EXPECT_LT(actual / predicted, 1.33) << actual << " vs " << predicted;
}

TEST(CornerFit, NoCornerOnAnEdgeOrAFlatPatch) {
  cv::Mat flat(41, 41, CV_8U, cv::Scalar(128));
  cv::Mat noise(flat.size(), CV_8U);
  cv::randn(noise, 0, 3);
  flat += noise;
  EXPECT_FALSE(FitCorner(flat, {20, 20}, Dir(0), Dir(90)).ok);
  cv::Mat edge(41, 41, CV_8U, cv::Scalar(40));
  edge.colRange(20, 41).setTo(220);
  const CornerFit f = FitCorner(edge, {20, 20}, Dir(0), Dir(90));
  EXPECT_FALSE(f.ok && f.sigma_v < 0.5) << "an edge has no position along itself";
  EXPECT_FALSE(FitCorner(edge, {2, 20}, Dir(0), Dir(90)).ok);  // window outside the frame
}

}  // namespace
}  // namespace cib::calibrate
