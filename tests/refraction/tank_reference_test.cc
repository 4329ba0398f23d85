// Circular block over a tank: without the refraction model the targets come out too shallow and the
// fit is poor (sigma0 >> 1); with the flat model the bias is gone and sigma0 ~ 1.
#include "tank_reference.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cib::adjust::refraction {
namespace {

TEST(TankReference, RefractionModelRemovesTheBias) {
  const TankAdjustmentResult with = AdjustTankReference(true, 4);
  const TankAdjustmentResult without = AdjustTankReference(false, 4);
  ASSERT_TRUE(with.converged);
  EXPECT_GT(with.observations, 500);
  EXPECT_NEAR(with.sigma0, 1.0, 0.15);
  for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(with.check_mean_m[k]), 3.0 * with.check_rms_m[k] / std::sqrt(with.check_points) + 1e-4);
  EXPECT_LT(std::abs(with.radius_error_m), 1e-3);
  // Straight rays: the apparent depth (points too high by roughly depth (1 - 1/n)) and a misfit.
  EXPECT_GT(without.sigma0, 3.0);
  EXPECT_GT(without.check_mean_m[1], 0.1);
  EXPECT_GT(without.check_rms_m[1], 10.0 * with.check_rms_m[1]);
}

}  // namespace
}  // namespace cib::adjust::refraction
