// Alternation of plumb lines with a field calibration (thesis 5.4), with a simple field callback:
// a "field" whose principal point is biased by the error of the decentring distortion it is given,
// as the thesis notes for p1 and y_p. Starting from a wrong principal point, the alternation must
// reach the common fixed point, the truth within the plumb lines' precision.
#include "calibrate/plumb/plumb_alternate.h"

#include <gtest/gtest.h>

#include <cmath>

#include "plumb_test_data.h"

namespace cib::calibrate::plumb {
namespace {

TEST(PlumbAlternate, ConvergesToTheTruthFromAWrongPrincipalPoint) {
  const auto truth = testing::Barrel();
  PlumbRenderOptions o;
  o.lines_per_image = 8;
  o.seed = 9;
  const auto s = testing::RenderAndMeasure(truth, o);
  const auto lines = AllLines(s.images);

  // Field: c, cx, cy with sigma 0.3 px; its principal point moves with the decentring error.
  // px per unit of p. A principal point shift d moves the plumb lines' p by about k1 d, so the loop
  // gain is about 0.2 and the fixed point's errors are those of the plumb lines amplified by at
  // most 1 / (1 - 0.2): the tolerance below is 3 / 0.8 sigma.
  const double gain = 0.2 / std::abs(truth.k1);
  const double k = 3.0 / 0.8;
  int calls = 0;
  FieldCalibration field = [&](const adjust::CameraIntrinsics& cam) {
    ++calls;
    FieldStep f;
    f.camera = cam;
    f.camera.c = truth.c;
    f.camera.cx = truth.cx - gain * (cam.p1 - truth.p1);
    f.camera.cy = truth.cy + gain * (cam.p2 - truth.p2);
    f.sigma = {{"c", 0.5}, {"cx", 0.3}, {"cy", 0.3}};
    return f;
  };
  adjust::CameraIntrinsics start = truth;
  start.cx += 6.0;
  start.cy -= 4.0;
  start.k1 = start.k2 = start.p1 = start.p2 = 0;
  const AlternationResult r = AlternatePlumbAndField(start, lines, field, AlternationOptions());
  EXPECT_TRUE(r.converged) << r.history.back();
  EXPECT_GT(r.rounds, 2);
  EXPECT_EQ(calls, r.rounds);
  // The fixed point of both solutions: the field's principal point for the final distortion, which
  // is the truth up to the plumb lines' own error of p (amplified by the field's gain).
  EXPECT_NEAR(r.camera.cx, truth.cx - gain * (r.camera.p1 - truth.p1), 0.03);
  EXPECT_NEAR(r.camera.cy, truth.cy + gain * (r.camera.p2 - truth.p2), 0.03);
  EXPECT_LT(std::abs(r.camera.cx - truth.cx), gain * k * r.plumb.sigma.at("p1"));
  EXPECT_LT(std::abs(r.camera.cy - truth.cy), gain * k * r.plumb.sigma.at("p2"));
  // Started 6 and 4 px off.
  EXPECT_LT(std::abs(r.camera.cx - truth.cx), 1.0);
  EXPECT_LT(std::abs(r.camera.cy - truth.cy), 1.0);
  EXPECT_LT(std::abs(r.camera.k1 - truth.k1), k * r.plumb.sigma.at("k1"));
  EXPECT_LT(std::abs(r.camera.p1 - truth.p1), k * r.plumb.sigma.at("p1"));
  EXPECT_LT(std::abs(r.camera.p2 - truth.p2), k * r.plumb.sigma.at("p2"));
  // The first plumb solution, with the wrong principal point, was off: the alternation mattered.
  const PlumbSolution first = AdjustPlumbLines(start, lines, PlumbAdjustOptions());
  EXPECT_GT(std::abs(first.camera.p1 - truth.p1), 3 * first.sigma.at("p1"));
}

TEST(PlumbAlternate, StopsAfterMaxRoundsWhenTheFieldDoesNotSettle) {
  const auto truth = testing::Barrel();
  PlumbRenderOptions o;
  o.lines_per_image = 6;
  o.rolls_deg = {0, 90};
  const auto lines = AllLines(testing::RenderAndMeasure(truth, o).images);
  int calls = 0;
  FieldCalibration field = [&](const adjust::CameraIntrinsics& cam) {
    FieldStep f;
    f.camera = cam;
    f.camera.c = truth.c + (++calls % 2 ? 5.0 : -5.0);  // oscillates by 10 sigma
    f.sigma = {{"c", 1.0}};
    return f;
  };
  AlternationOptions opt;
  opt.max_rounds = 3;
  const AlternationResult r = AlternatePlumbAndField(truth, lines, field, opt);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.rounds, 3);
  EXPECT_EQ(calls, 3);
}

}  // namespace
}  // namespace cib::calibrate::plumb
