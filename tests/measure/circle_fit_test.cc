// Ellipse fit and the perspective-bias correction of the circle centre.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "measure/circle_fit.h"
#include "render/frame_renderer.h"

namespace cib::measure {
namespace {

TEST(ConicFit, RecoversAnEllipseExactly) {
  std::vector<cv::Point2d> pts;
  const double cu = 101.3, cv_ = 57.8, a = 12.0, b = 7.0, t = 0.4;
  for (int k = 0; k < 40; ++k) {
    const double s = 2 * M_PI * k / 40;
    pts.push_back({cu + a * std::cos(s) * std::cos(t) - b * std::sin(s) * std::sin(t),
                   cv_ + a * std::cos(s) * std::sin(t) + b * std::sin(s) * std::cos(t)});
  }
  double c[6], u, v;
  ASSERT_TRUE(FitEllipseConic(pts, c));
  ASSERT_TRUE(ConicCentre(c, &u, &v));
  EXPECT_NEAR(u, cu, 1e-9);
  EXPECT_NEAR(v, cv_, 1e-9);
}

// An oblique, large, close bright disc (retro-target) rendered without noise: the ellipse centre
// is off the image of the circle centre by a few tenths of a pixel; the correction removes it.
TEST(CircleFit, PerspectiveBiasIsCorrected) {
  render::Scene s;
  s.camera.width = 640, s.camera.height = 480, s.camera.c = 800, s.camera.cx = 319.5, s.camera.cy = 239.5;
  render::BlockPlan b;
  b.id = "I", b.radius_m = 0, b.stops = 1;
  s.blocks = {b};
  render::Target t;
  t.id = "A";
  t.kind = render::TargetKind::kRetro;
  t.center[0] = 0.25, t.center[1] = 0.1, t.center[2] = -1.0;
  const double tilt = adjust::DegToRad(55.0);
  t.normal[0] = std::sin(tilt), t.normal[1] = 0, t.normal[2] = std::cos(tilt);
  t.diameter_m = 0.12;
  s.field.targets = {t};
  const render::FrameRenderer r(s);
  const auto pose = adjust::FreePose<double>(0, 0, 0, 0, 0, 0);
  render::FrameConditions cond;
  cond.noise_grey = 0, cond.blur_px = 0.5;
  const auto frame = r.Render(pose, cond);
  ASSERT_EQ(frame.truth.size(), 1u);
  // Plane-to-image homography from four projected plane points (no distortion: exact).
  double e1[3], e2[3];
  render::TargetAxes(t, e1, e2);
  std::vector<cv::Point2f> plane, img;
  for (int k = 0; k < 4; ++k) {
    const double ps = (k == 0 || k == 3) ? -0.1 : 0.1, pt = k < 2 ? -0.1 : 0.1;
    double p[3], u, v;
    for (int i = 0; i < 3; ++i) p[i] = t.center[i] + ps * e1[i] + pt * e2[i];
    ASSERT_TRUE(adjust::ProjectToPixel(s.camera, pose, p, &u, &v));
    plane.emplace_back(static_cast<float>(ps), static_cast<float>(pt));
    img.emplace_back(static_cast<float>(u), static_cast<float>(v));
  }
  CircleGuide g;
  g.plane_to_image = cv::Matx33d(cv::getPerspectiveTransform(plane, img));
  g.radius = 0.06, g.r_inner = 0.03, g.r_outer = 0.1, g.r_outer_level = 0.085;
  g.rays = 180;
  const CircleFit fit = FitCircle(frame.image, g);
  ASSERT_TRUE(fit.ok) << fit.why;
  const double tu = frame.truth[0].u, tv = frame.truth[0].v;
  const double bias = std::hypot(fit.bias_u, fit.bias_v);
  EXPECT_GT(bias, 0.2);  // the uncorrected ellipse centre would be this far off
  EXPECT_GT(std::hypot(fit.u + fit.bias_u - tu, fit.v + fit.bias_v - tv), 0.2);
  EXPECT_LT(std::hypot(fit.u - tu, fit.v - tv), 0.03);
}

}  // namespace
}  // namespace cib::measure
