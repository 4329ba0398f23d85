// Plumb-line adjustment on rendered images with known distortion: recovery within 3 sigma, sigma0
// consistent with the centroids' noise, and the messages for data that cannot determine it.
#include "calibrate/plumb/plumb_adjust.h"

#include <gtest/gtest.h>

#include <cmath>

#include "plumb_test_data.h"

namespace cib::calibrate::plumb {
namespace {

using testing::RenderAndMeasure;

void ExpectRecovered(const adjust::CameraIntrinsics& truth, const PlumbSolution& s) {
  const std::map<std::string, double> want = {{"k1", truth.k1}, {"k2", truth.k2}, {"p1", truth.p1}, {"p2", truth.p2}};
  const std::map<std::string, double> got = {{"k1", s.camera.k1}, {"k2", s.camera.k2}, {"p1", s.camera.p1},
                                             {"p2", s.camera.p2}};
  for (const auto& [name, v] : want) {
    ASSERT_TRUE(s.sigma.count(name)) << name;
    EXPECT_LT(std::abs(got.at(name) - v), 3 * s.sigma.at(name)) << name << " " << got.at(name) << " truth " << v;
    EXPECT_LT(s.sigma.at(name), 0.25 * std::abs(v)) << name << ": significant at 4 sigma";
  }
  // Weights from the centroids' own sigma: sigma0 ~ 1.
  EXPECT_GT(s.sigma0, 0.75);
  EXPECT_LT(s.sigma0, 1.35);
  EXPECT_TRUE(s.converged);
  EXPECT_EQ(s.camera.c, truth.c);  // held fixed
  EXPECT_EQ(s.camera.cx, truth.cx);
}

adjust::CameraIntrinsics WithoutDistortion(adjust::CameraIntrinsics c) {
  c.k1 = c.k2 = c.k3 = c.p1 = c.p2 = 0;
  return c;
}

TEST(PlumbAdjust, RecoversBarrelDistortionAndDecentring) {
  PlumbRenderOptions o;
  o.seed = 3;
  const auto truth = testing::Barrel();
  const auto s = RenderAndMeasure(truth, o);
  const PlumbSolution sol = AdjustPlumbLines(WithoutDistortion(truth), AllLines(s.images), PlumbAdjustOptions());
  ExpectRecovered(truth, sol);
  // k1 and k2 are always correlated (|rho| > 0.9 warns), nothing else is wrong.
  ASSERT_EQ(sol.warnings.size(), 1u);
  EXPECT_NE(sol.warnings[0].find("k1 and k2 are correlated"), std::string::npos) << sol.warnings[0];
  EXPECT_EQ(sol.estimated.size(), 4u);
  EXPECT_EQ(sol.camera.k3, 0.0);
}

TEST(PlumbAdjust, RecoversPincushionWithBrightLinesAffinityAndSkew) {
  PlumbRenderOptions o;
  o.seed = 4;
  o.dark_lines = false;
  o.rolls_deg = {0, 90, 180, 270};
  auto truth = testing::Pincushion();
  truth.a = 1.003;  // held at these values, as the field would give them
  truth.b = -0.002;
  const auto s = RenderAndMeasure(truth, o);
  ExpectRecovered(truth, AdjustPlumbLines(WithoutDistortion(truth), AllLines(s.images), PlumbAdjustOptions()));
}

TEST(PlumbAdjust, WarnsAboutK2K3AndFixingK3Helps) {
  PlumbRenderOptions o;
  o.seed = 5;
  o.lines_per_image = 8;
  const auto truth = testing::Barrel();
  const auto s = RenderAndMeasure(truth, o);
  PlumbAdjustOptions opt;
  opt.estimate = {"k1", "k2", "k3", "p1", "p2"};
  const PlumbSolution all = AdjustPlumbLines(WithoutDistortion(truth), AllLines(s.images), opt);
  bool warned = false;
  for (const auto& w : all.warnings) warned |= w.find("k2 and k3 are correlated") != std::string::npos;
  EXPECT_TRUE(warned);
  opt.estimate = {"k1", "k2", "p1", "p2"};
  const PlumbSolution fixed = AdjustPlumbLines(WithoutDistortion(truth), AllLines(s.images), opt);
  EXPECT_LT(fixed.sigma.at("k2"), 0.5 * all.sigma.at("k2"));
}

std::string DataError(const adjust::CameraIntrinsics& truth, const PlumbRenderOptions& o) {
  const auto s = RenderAndMeasure(truth, o);
  try {
    AdjustPlumbLines(WithoutDistortion(truth), AllLines(s.images), PlumbAdjustOptions());
  } catch (const PlumbDataError& e) {
    return e.what();
  }
  return "";
}

TEST(PlumbAdjust, TooFewLinesSaysHowManyToPhotograph) {
  PlumbRenderOptions o;
  o.lines_per_image = 2;
  o.rolls_deg = {0, 90};
  const std::string m = DataError(testing::Barrel(), o);
  EXPECT_NE(m.find("only 4 straight line(s)"), std::string::npos) << m;
  EXPECT_NE(m.find("photograph about 12"), std::string::npos) << m;
}

TEST(PlumbAdjust, LinesInOneDirectionAskForA90DegreeRoll) {
  PlumbRenderOptions o;
  o.lines_per_image = 6;
  o.single_direction = true;
  const std::string m = DataError(testing::Barrel(), o);
  EXPECT_NE(m.find("run vertically"), std::string::npos) << m;
  EXPECT_NE(m.find("turn the camera 90 degrees"), std::string::npos) << m;
}

TEST(PlumbAdjust, LinesInTheCentreOnlyAskForTheEdges) {
  PlumbRenderOptions o;
  o.lines_per_image = 6;
  o.extent = 0.35;
  o.length = 0.4;
  PlumbMeasureOptions m;
  m.min_length = 0.15;
  const auto truth = testing::Barrel();
  const auto s = RenderAndMeasure(truth, o, m);
  try {
    AdjustPlumbLines(WithoutDistortion(truth), AllLines(s.images), PlumbAdjustOptions());
    FAIL() << "no error";
  } catch (const PlumbDataError& e) {
    EXPECT_NE(std::string(e.what()).find("only the centre of the frame"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("edges and corners"), std::string::npos) << e.what();
  }
}

TEST(PlumbAdjust, ABentLineIsNamedAndLeftOut) {
  PlumbRenderOptions o;
  o.seed = 6;
  o.rolls_deg = {0, 90};
  o.lines_per_image = 8;
  o.bent_line = 2;       // the third line from the left in every image ...
  o.bent_sag_px = 2.0;
  const auto truth = testing::Barrel();
  auto s = RenderAndMeasure(truth, o);
  // ... straight again in the second image: only line 3 of plumb-00.png is bent.
  o.bent_line = -1;
  const auto straight = RenderAndMeasure(truth, o);
  s.images[1] = straight.images[1];
  const PlumbSolution sol = AdjustPlumbLines(WithoutDistortion(truth), AllLines(s.images), PlumbAdjustOptions());
  ASSERT_FALSE(sol.warnings.empty());
  EXPECT_NE(sol.warnings[0].find("line 3 of plumb-00.png (vertical"), std::string::npos) << sol.warnings[0];
  EXPECT_NE(sol.warnings[0].find("is not straight"), std::string::npos) << sol.warnings[0];
  int left_out = 0;
  for (const auto& l : sol.lines) left_out += l.left_out ? 1 : 0;
  EXPECT_EQ(left_out, 1);
  EXPECT_TRUE(sol.lines[2].left_out);
  ExpectRecovered(truth, sol);
}

TEST(PlumbAdjust, RejectsParametersItCannotSolve) {
  PlumbAdjustOptions o;
  o.estimate = {"k1", "cx"};
  EXPECT_NE(o.Check().find("cannot determine c, cx, cy"), std::string::npos);
}

}  // namespace
}  // namespace cib::calibrate::plumb

namespace cib::calibrate::plumb {
namespace {

TEST(PlumbAdjust, RejectsLinesWithoutPointsOrSigma) {
  MeasuredLine l;
  l.image = "x.png";
  l.points = {{10, 10, 0.1}, {10, 20, 0.1}};
  auto cam = testing::Barrel();
  EXPECT_THROW(AdjustPlumbLines(cam, std::vector<MeasuredLine>(8, l), PlumbAdjustOptions()), std::invalid_argument);
  l.points.push_back({10, 30, 0.0});
  EXPECT_THROW(AdjustPlumbLines(cam, std::vector<MeasuredLine>(8, l), PlumbAdjustOptions()), std::invalid_argument);
}

}  // namespace
}  // namespace cib::calibrate::plumb
