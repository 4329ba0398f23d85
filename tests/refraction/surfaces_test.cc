// Validation of the surface parameters: bad values name their field; good ones are normalised.
#include "surfaces.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace cib::adjust::refraction {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Surfaces, PlaneNormalIsNormalised) {
  PlaneSurface p{{0.0, 2.0, 0.0}, -1.0, 1.333};
  ValidatePlane(&p);
  EXPECT_DOUBLE_EQ(p.normal.norm(), 1.0);
  EXPECT_DOUBLE_EQ(p.normal.y(), 1.0);
}

TEST(Surfaces, BadValuesNameTheField) {
  PlaneSurface p{{0.0, 0.0, 0.0}, 0.0, 1.333};
  EXPECT_NE(ErrorOf([&] { ValidatePlane(&p); }).find("interface.normal"), std::string::npos);
  PlaneSurface q{{0.0, 1.0, 0.0}, 0.0, 0.5};
  EXPECT_NE(ErrorOf([&] { ValidatePlane(&q); }).find("interface.n"), std::string::npos);
  WaveSurface w;
  w.direction = {0.0, 1.0, 1.0};  // not in the reference plane
  EXPECT_NE(ErrorOf([&] { ValidateWave(&w); }).find("interface.direction"), std::string::npos);
  WaveSurface w2;
  w2.count = 1;
  w2.waves[0].k_rad_per_m = 0.0;
  EXPECT_NE(ErrorOf([&] { ValidateWave(&w2); }).find("interface.waves[0].k"), std::string::npos);
  FlatPort port;
  port.glass_thickness_m = -1.0;
  EXPECT_NE(ErrorOf([&] { ValidateFlatPort(&port); }).find("housing.thickness"), std::string::npos);
}

TEST(Surfaces, WaveHeightSlopeCurvature) {
  WaveSurface w;
  w.count = 2;
  w.waves[0] = {0.5, 0.3, 0.4};   // A = 0.5
  w.waves[1] = {2.0, 0.0, -0.1};  // A = 0.1
  ValidateWave(&w);
  EXPECT_NEAR(WaveHeight(w, 1.0), 0.3 * std::sin(0.5) + 0.4 * std::cos(0.5) - 0.1 * std::cos(2.0), 1e-15);
  EXPECT_NEAR(WaveMaxSlope(w), 0.5 * 0.5 + 2.0 * 0.1, 1e-15);
  EXPECT_NEAR(WaveMaxCurvature(w), 0.25 * 0.5 + 4.0 * 0.1, 1e-15);
}

}  // namespace
}  // namespace cib::adjust::refraction
