// Line measurement on rendered plumb-line images: every line found once, centroids on the true
// (distorted) line to a fraction of their sigma, both polarities, crossings and bent lines kept apart.
#include "calibrate/plumb/plumb_measure.h"

#include <gtest/gtest.h>

#include <cmath>

#include "plumb_test_data.h"

namespace cib::calibrate::plumb {
namespace {

using testing::Barrel;
using testing::RenderAndMeasure;

// Distance (px, corrected image) of a measured point from the nearest true line of its image.
double TrueDistance(const adjust::CameraIntrinsics& cam, const std::vector<PlumbLineTruth>& truth,
                    const PlumbPoint& p) {
  double dist[7];
  adjust::DistortionArray(cam, dist);
  double xc, yc;
  adjust::CorrectObservation(dist, p.u_px - cam.cx, cam.cy - p.v_px, &xc, &yc);
  double best = 1e9;
  for (const auto& l : truth) {
    const double t = xc * std::cos(l.alpha_rad) + yc * std::sin(l.alpha_rad) - l.d_px;
    if (std::abs(t) < std::abs(best)) best = t;
  }
  return best;
}

void ExpectOnTrueLines(const adjust::CameraIntrinsics& cam, const testing::Session& s, int lines_per_image) {
  for (size_t i = 0; i < s.images.size(); ++i) {
    EXPECT_EQ(static_cast<int>(s.images[i].lines.size()), lines_per_image) << s.images[i].image;
    double sum2 = 0, sig2 = 0;
    int n = 0;
    for (const auto& l : s.images[i].lines) {
      EXPECT_GT(l.points.size(), 60u) << l.Describe();
      for (const auto& p : l.points) {
        const double e = TrueDistance(cam, s.truth[i], p);
        sum2 += e * e;
        sig2 += p.sigma_px * p.sigma_px;
        ++n;
        EXPECT_LT(std::abs(e), 6 * p.sigma_px + 0.02) << l.Describe() << " at v " << p.v_px;
      }
    }
    // The centroids scatter about the truth by their predicted sigma (no bias of the method).
    ASSERT_GT(n, 0);
    const double ratio = std::sqrt(sum2 / sig2);
    EXPECT_GT(ratio, 0.6) << s.images[i].image;
    EXPECT_LT(ratio, 1.5) << s.images[i].image;
  }
}

TEST(PlumbMeasure, DarkLinesOnBrightGiveCentroidsOnTheTrueLines) {
  PlumbRenderOptions o;
  o.lines_per_image = 8;
  const auto cam = Barrel();
  const auto s = RenderAndMeasure(cam, o);
  ASSERT_EQ(s.images.size(), 3u);
  EXPECT_EQ(s.images[0].polarity, "dark");
  EXPECT_NEAR(s.images[0].noise_grey, o.noise_grey, 0.5);
  EXPECT_TRUE(s.images[0].lines[0].vertical);
  EXPECT_FALSE(s.images[1].lines[0].vertical);
  ExpectOnTrueLines(cam, s, 8);
}

TEST(PlumbMeasure, BrightLinesOnDarkAreFoundByTheAutomaticPolarity) {
  PlumbRenderOptions o;
  o.lines_per_image = 6;
  o.dark_lines = false;
  o.rolls_deg = {90.0};
  o.width_px = 2.0;
  const auto cam = Barrel();
  const auto s = RenderAndMeasure(cam, o);
  EXPECT_EQ(s.images[0].polarity, "bright");
  ExpectOnTrueLines(cam, s, 6);
}

TEST(PlumbMeasure, CrossingLinesAreSeparatedAndTheCrossingsRejected) {
  PlumbRenderOptions o;
  o.lines_per_image = 5;
  const auto cam = Barrel();
  auto lines = PlumbLinesForRoll(cam, o, 0.0);
  const auto horizontal = PlumbLinesForRoll(cam, o, 90.0);
  lines.insert(lines.end(), horizontal.begin(), horizontal.end());
  const cv::Mat img = RenderPlumbImage(cam, lines, o, 7);
  const ImageLines m = MeasurePlumbImage(img, "grid.png", 0, PlumbMeasureOptions());
  int vertical = 0, horizontal_found = 0, rejected = 0;
  for (const auto& l : m.lines) {
    (l.vertical ? vertical : horizontal_found)++;
    rejected += l.rejected;
    for (const auto& p : l.points) EXPECT_LT(std::abs(TrueDistance(cam, lines, p)), 6 * p.sigma_px + 0.02);
  }
  EXPECT_EQ(vertical, 5);
  EXPECT_EQ(horizontal_found, 5);
  EXPECT_GT(rejected, 0);  // samples at the crossings
}

}  // namespace
}  // namespace cib::calibrate::plumb
