// The line condition (eq. 42) against hand-computed residuals.
#include "calibrate/plumb/plumb_line_condition.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cib::calibrate::plumb {
namespace {

double Residual(const PlumbLineCondition& c, const double dist_scaled[5], double alpha, double d) {
  const double line[2] = {alpha, d};
  double r = 0;
  c(&dist_scaled[0], &dist_scaled[1], &dist_scaled[2], &dist_scaled[3], &dist_scaled[4], line, &r);
  return r;
}

TEST(PlumbLineCondition, WithoutDistortionIsTheDistanceOverItsSigma) {
  PlumbLineCondition c{30.0, -40.0, 0.2, 0.0, 1.0, 0.0, 800.0};
  const double zero[5] = {0, 0, 0, 0, 0};
  const double alpha = 0.1, d = 25.0;
  // F = 30 cos 0.1 - 40 sin 0.1 - 25; dF/du = cos 0.1; sigma_F = 0.2 cos 0.1.
  const double f = 30 * std::cos(alpha) - 40 * std::sin(alpha) - d;
  EXPECT_NEAR(Residual(c, zero, alpha, d), f / (0.2 * std::cos(alpha)), 1e-9);
  // A horizontal line measured along v: dF/dv = -dF/dy = -sin(alpha).
  PlumbLineCondition h{30.0, -40.0, 0.0, 0.1, 1.0, 0.0, 800.0};
  const double ah = 1.5;
  const double fh = 30 * std::cos(ah) - 40 * std::sin(ah) - d;
  EXPECT_NEAR(Residual(h, zero, ah, d), fh / (0.1 * std::sin(ah)), 1e-9);
}

TEST(PlumbLineCondition, CorrectsWithTheCameraModelInScaledUnits) {
  const double r0 = 500.0, x = 300.0, y = 200.0;
  PlumbLineCondition c{x, y, 1.0, 0.0, 1.0, 0.0, r0};
  const double k1 = -1e-7, p1 = 2e-6;
  const double scaled[5] = {k1 * r0 * r0, 0, 0, p1 * r0, 0};
  // Eq. 20 by hand: r^2 = 130000; x_corr = x (1 + k1 r^2) + p1 (r^2 + 2 x^2).
  const double r2 = x * x + y * y;
  const double xc = x * (1 + k1 * r2) + p1 * (r2 + 2 * x * x);
  const double yc = y * (1 + k1 * r2) + 2 * p1 * x * y;
  // dF/dx for alpha = 0: d(x_corr)/dx = 1 + k1 (r^2 + 2x^2) + 6 p1 x.
  const double dfdx = 1 + k1 * (r2 + 2 * x * x) + 6 * p1 * x;
  EXPECT_NEAR(Residual(c, scaled, 0.0, 290.0), (xc - 290.0) / dfdx, 1e-6);
  PlumbLineCondition cy{x, y, 0.0, 1.0, 1.0, 0.0, r0};
  const double a = 0.5 * adjust::kPi;
  EXPECT_NEAR(Residual(cy, scaled, a, 190.0), (yc - 190.0) / std::abs(1 + k1 * (r2 + 2 * y * y) + 2 * p1 * x),
              1e-6);
}

}  // namespace
}  // namespace cib::calibrate::plumb
