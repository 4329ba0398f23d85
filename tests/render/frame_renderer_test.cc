// The synthetic camera: truth centres are projections of the 3D centres, anti-aliasing leaves
// circle centres unbiased, occlusion hides what is behind and the truth says so.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "render/frame_renderer.h"
#include "render/target_pattern.h"

namespace cib::render {
namespace {

// One camera at the origin of a free pose looking along -Z (R = I), targets in front of it.
Scene TestScene() {
  Scene s;
  s.camera.width = 320, s.camera.height = 240, s.camera.c = 500, s.camera.cx = 159.5, s.camera.cy = 119.5;
  BlockPlan b;
  b.id = "I";
  b.radius_m = 0.0;
  b.stops = 1;
  s.blocks = {b};
  return s;
}

Target Retro(const std::string& id, double x, double y, double z, double diameter) {
  Target t;
  t.id = id;
  t.kind = TargetKind::kRetro;
  t.center[0] = x, t.center[1] = y, t.center[2] = z;
  t.normal[0] = 0, t.normal[1] = 0, t.normal[2] = 1;  // facing the camera on +Z
  t.diameter_m = diameter;
  return t;
}

adjust::Pose<double> Origin() { return adjust::FreePose<double>(0, 0, 0, 0, 0, 0); }

// Centroid of (value - black) over a window: for a fronto-parallel disc on a uniform board it is
// the image of the disc centre, so it measures the renderer's sub-pixel bias directly.
void Centroid(const cv::Mat& refl, double u0, double v0, int half, double* u, double* v) {
  double s = 0, su = 0, sv = 0;
  for (int r = static_cast<int>(v0) - half; r <= static_cast<int>(v0) + half; ++r)
    for (int c = static_cast<int>(u0) - half; c <= static_cast<int>(u0) + half; ++c) {
      const double w = refl.at<float>(r, c) - kBlack;
      s += w, su += w * c, sv += w * r;
    }
  *u = su / s, *v = sv / s;
}

TEST(FrameRenderer, TruthCentreIsTheProjectionOfTheCentre) {
  Scene s = TestScene();
  s.camera.k1 = -3e-7, s.camera.p1 = 2e-6;  // strong distortion: truth must still be ProjectToPixel
  s.field.targets = {Retro("A", 0.7, -0.4, -5.0, 0.1)};
  const FrameRenderer r(s);
  const auto truth = r.Truth(Origin());
  ASSERT_EQ(truth.size(), 1u);
  double u, v;
  ASSERT_TRUE(adjust::ProjectToPixel(s.camera, Origin(), s.field.targets[0].center, &u, &v));
  EXPECT_DOUBLE_EQ(truth[0].u, u);
  EXPECT_DOUBLE_EQ(truth[0].v, v);
  EXPECT_TRUE(truth[0].visible);
  // Without distortion it is plain collinearity: u = cx + c X / -Z, v = cy - c Y / -Z.
  s.camera.k1 = s.camera.p1 = 0;
  const auto t2 = FrameRenderer(s).Truth(Origin());
  EXPECT_NEAR(t2[0].u, 159.5 + 500 * 0.7 / 5.0, 1e-9);
  EXPECT_NEAR(t2[0].v, 119.5 + 500 * 0.4 / 5.0, 1e-9);
  EXPECT_NEAR(t2[0].diameter_px, 10.0, 0.01);
}

TEST(FrameRenderer, AntiAliasedDiscCentroidIsUnbiased) {
  // A 15 px disc at many sub-pixel positions: the centroid of the rendered coverage must match the
  // true centre to a few thousandths of a pixel (a point-sampled render is off by ~0.05 px).
  Scene s = TestScene();
  double worst = 0;
  for (int k = 0; k < 10; ++k) {
    const double x = 0.1 + 0.0137 * k, y = -0.05 + 0.0093 * k;
    s.field.targets = {Retro("A", x, y, -5.0, 0.15)};
    const FrameRenderer r(s);
    const cv::Mat refl = r.RenderReflectance(Origin());
    const auto truth = r.Truth(Origin());
    double u, v;
    Centroid(refl, truth[0].u, truth[0].v, 12, &u, &v);
    worst = std::max({worst, std::abs(u - truth[0].u), std::abs(v - truth[0].v)});
  }
  EXPECT_LT(worst, 0.003);
}

TEST(FrameRenderer, NearTargetHidesFarTarget) {
  Scene s = TestScene();
  s.field.targets = {Retro("far", 0.0, 0.0, -8.0, 0.5), Retro("near", 0.01, 0.0, -3.0, 0.1)};
  const FrameRenderer r(s);
  const auto truth = r.Truth(Origin());
  ASSERT_EQ(truth.size(), 2u);
  EXPECT_FALSE(truth[0].visible);
  EXPECT_EQ(truth[0].why_not, "occluded");
  EXPECT_TRUE(truth[1].visible);
  // The near disc is painted over the far one: at the common centre we see the near disc, and
  // just outside the near board (half side 0.125 m at 3 m = 21 px) the far board (39 px) is black.
  const cv::Mat refl = r.RenderReflectance(Origin());
  EXPECT_NEAR(refl.at<float>(120, 161), kRetroBright, 1e-3);
  EXPECT_NEAR(refl.at<float>(120, 161 + 26), kBlack, 1e-3);
  // A pole in front hides it too.
  s.field.targets = {Retro("far", 0.0, 0.0, -8.0, 0.2)};
  s.poles = {Pole{0.0, -4.0, 0.02, -1.0, 1.0}};
  const auto t2 = FrameRenderer(s).Truth(Origin());
  EXPECT_EQ(t2[0].why_not, "occluded");
}

TEST(FrameRenderer, NoiseAndGainBehave) {
  Scene s = TestScene();
  s.field.targets = {Retro("A", 0.0, 0.0, -5.0, 0.2)};
  const FrameRenderer r(s);
  FrameConditions c;
  c.noise_grey = 0, c.blur_px = 0, c.gain = 1.0;
  const cv::Mat clean = r.Render(Origin(), c).image;
  EXPECT_EQ(clean.at<uchar>(10, 10), static_cast<int>(std::lround(s.imaging.background * s.imaging.white_grey)));
  c.noise_grey = 2.0;
  const cv::Mat noisy = r.Render(Origin(), c).image;
  cv::Mat diff;
  cv::Mat(noisy(cv::Rect(0, 0, 100, 100))).convertTo(diff, CV_32F);
  cv::Scalar mean, sd;
  cv::meanStdDev(diff, mean, sd);
  EXPECT_NEAR(sd[0], 2.0, 0.15);
  c.noise_grey = 0, c.gain = 1.2;
  const cv::Mat bright = r.Render(Origin(), c).image;
  EXPECT_NEAR(bright.at<uchar>(10, 10), 1.2 * clean.at<uchar>(10, 10), 1.0);
}

TEST(FrameRenderer, MotionBlurSmearsAlongTheRows) {
  // A bright disc on its black board: horizontal motion blur of 6 px widens the disc's
  // horizontal edge ramp to about 6 px and leaves the vertical one sharp.
  Scene s = TestScene();
  s.field.targets = {Retro("A", 0.0, 0.0, -5.0, 0.4)};  // 40 px disc
  const FrameRenderer r(s);
  FrameConditions c;
  c.noise_grey = 0, c.blur_px = 0, c.motion_blur_px = 6.0;
  const auto f = r.Render(Origin(), c);
  const int cu = static_cast<int>(std::lround(f.truth[0].u)), cv_ = static_cast<int>(std::lround(f.truth[0].v));
  auto ramp = [](const std::vector<int>& p) {  // samples strictly between the two plateaus
    const int lo = *std::min_element(p.begin(), p.end()), hi = *std::max_element(p.begin(), p.end());
    int n = 0;
    for (int x : p) n += (x > lo + 0.1 * (hi - lo) && x < hi - 0.1 * (hi - lo));
    return n;
  };
  std::vector<int> row, col;
  for (int k = 8; k < 32; ++k) row.push_back(f.image.at<uchar>(cv_, cu + k)), col.push_back(f.image.at<uchar>(cv_ + k, cu));
  EXPECT_GE(ramp(row), 4);
  EXPECT_LE(ramp(col), 1);
}

}  // namespace
}  // namespace cib::render
