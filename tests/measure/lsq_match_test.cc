// NCC search (eq. 38) and LSQ matching (eq. 39-41) on rendered uncoded targets (thesis Fig. 10a):
// the template from one frame is found in the next to a few hundredths of a pixel, the LSQ sigma
// agrees with the actual scatter, and an empty window is declared "not visible".
#include <gtest/gtest.h>

#include <cmath>

#include "measure/lsq_match.h"
#include "render/frame_renderer.h"

namespace cib::measure {
namespace {

render::Scene OneTarget() {
  render::Scene s;
  s.camera.width = 320, s.camera.height = 240, s.camera.c = 600, s.camera.cx = 159.5, s.camera.cy = 119.5;
  render::BlockPlan b;
  b.id = "I", b.radius_m = 0, b.stops = 1;
  s.blocks = {b};
  render::Target t;
  t.id = "U1";
  t.kind = render::TargetKind::kUncoded;
  t.center[0] = 0.05, t.center[1] = 0.02, t.center[2] = -4.0;
  t.normal[0] = 0, t.normal[1] = 0, t.normal[2] = 1;
  t.diameter_m = 0.12;  // 18 px
  s.field.targets = {t};
  return s;
}

TEST(LsqMatch, FindsTheTargetInTheNextFrame) {
  const render::Scene s = OneTarget();
  const render::FrameRenderer r(s);
  const auto pose1 = adjust::FreePose<double>(0, 0, 0, 0, 0, 0);
  // Next stop: the camera turned a little and moved (the target shifts ~10 px, slight perspective change).
  const auto pose2 = adjust::FreePose<double>(0.001, adjust::DegToRad(1.0), 0.002, 0.02, 0.0, 0.01);
  double sum_e2 = 0, sum_s2 = 0;
  const int runs = 20;
  for (int k = 0; k < runs; ++k) {
    render::FrameConditions c;
    c.noise_grey = 2.0, c.blur_px = 0.6, c.seed = 100 + k;
    const auto f1 = r.Render(pose1, c);
    c.seed = 200 + k, c.gain = 1.1;  // another exposure: the radiometric parameters take it
    const auto f2 = r.Render(pose2, c);
    ASSERT_TRUE(f1.truth[0].visible && f2.truth[0].visible);
    const cv::Mat templ = CutTemplate(f1.image, {f1.truth[0].u, f1.truth[0].v}, 14);
    const NccResult ncc = NccSearch(f2.image, templ, {f2.truth[0].u + 4.0, f2.truth[0].v - 3.0}, 10, 0.7);
    ASSERT_TRUE(ncc.found) << ncc.rho;
    EXPECT_LT(std::hypot(ncc.position.x - f2.truth[0].u, ncc.position.y - f2.truth[0].v), 0.7);
    const LsqResult lsq = LsqMatch(f2.image, templ, ncc.position);
    ASSERT_TRUE(lsq.ok);
    const double du = lsq.position.x - f2.truth[0].u, dv = lsq.position.y - f2.truth[0].v;
    EXPECT_LT(std::hypot(du, dv), 0.1);
    EXPECT_NEAR(lsq.r_t, 1.0 / 1.1 - 1.0, 0.02);  // f = g (1 + r_t) + r_s, g exposed 1.1 times f
    sum_e2 += du * du + dv * dv;
    sum_s2 += lsq.sigma_u * lsq.sigma_u + lsq.sigma_v * lsq.sigma_v;
  }
  const double rms = std::sqrt(sum_e2 / (2 * runs)), sig = std::sqrt(sum_s2 / (2 * runs));
  EXPECT_LT(rms, 0.05);
  // The template carries noise too (and it is interpolated), so the two-image scatter can exceed
  // the one-image sigma of the fit a little; a factor of two would mean the estimate is wrong.
  EXPECT_GT(rms / sig, 0.6);
  EXPECT_LT(rms / sig, 1.8);
}

TEST(NccSearch, EmptyWindowIsNotVisible) {
  const render::Scene s = OneTarget();
  const render::FrameRenderer r(s);
  const auto pose = adjust::FreePose<double>(0, 0, 0, 0, 0, 0);
  render::FrameConditions c;
  const auto f = r.Render(pose, c);
  const cv::Mat templ = CutTemplate(f.image, {f.truth[0].u, f.truth[0].v}, 14);
  const NccResult there = NccSearch(f.image, templ, {f.truth[0].u + 3, f.truth[0].v}, 8, 0.7);
  EXPECT_TRUE(there.found);
  EXPECT_GT(there.rho, 0.95);  // sub-pixel template against integer shifts
  const NccResult empty = NccSearch(f.image, templ, {60, 60}, 8, 0.7);
  EXPECT_FALSE(empty.found);
}

}  // namespace
}  // namespace cib::measure
