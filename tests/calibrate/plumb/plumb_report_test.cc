// Report of a plumb-line calibration: the propagated sigma of the distortion curve, the text.
#include "calibrate/plumb/plumb_report.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cib::calibrate::plumb {
namespace {

TEST(PlumbReport, RadialSigmaPropagatesTheCorrelatedSigmas) {
  PlumbSolution s;
  s.estimated = {"k1", "k2"};
  s.sigma = {{"k1", 1e-10}, {"k2", 2e-16}};
  s.correlation = Eigen::Matrix2d{{1.0, -0.9}, {-0.9, 1.0}};
  const double r = 500;
  // var = (r^3 s1)^2 + (r^5 s2)^2 + 2 rho r^3 r^5 s1 s2
  const double a = std::pow(r, 3) * 1e-10, b = std::pow(r, 5) * 2e-16;
  EXPECT_NEAR(RadialDistortionSigmaPx(s, r), std::sqrt(a * a + b * b - 2 * 0.9 * a * b), 1e-12);
  s.camera.k1 = -2e-8;
  EXPECT_NEAR(RadialDistortionPx(s.camera, r), -2e-8 * std::pow(r, 3), 1e-12);
}

TEST(PlumbReport, TextSaysWhatIsHeldFixedAndNamesEveryLine) {
  PlumbSolution s;
  s.estimated = {"k1"};
  s.sigma = {{"k1", 1e-10}};
  s.correlation = Eigen::MatrixXd::Identity(1, 1);
  s.camera.c = 1400;
  s.camera.k1 = -2e-8;
  s.r0_px = 800;
  LineResult l;
  l.name = "line 2 of a.png (vertical, at u = 100)";
  l.residual_px = {0.1, -0.1};
  l.left_out = true;
  s.lines = {l};
  s.warnings = {"something"};
  const std::string t = PlumbReportText(s);
  EXPECT_NE(t.find("held fixed (plumb lines cannot determine them): c 1400"), std::string::npos) << t;
  EXPECT_NE(t.find("k2      0.000000e+00         fixed"), std::string::npos) << t;
  EXPECT_NE(t.find("line 2 of a.png (vertical, at u = 100): 2"), std::string::npos) << t;
  EXPECT_NE(t.find("LEFT OUT"), std::string::npos) << t;
  // The curve at the half-diagonal: -2e-8 * 800^3 = -10.240 px.
  EXPECT_NE(t.find("-10.240"), std::string::npos) << t;
}

}  // namespace
}  // namespace cib::calibrate::plumb
