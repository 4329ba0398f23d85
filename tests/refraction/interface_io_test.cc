// The spec's interface object: parsing, errors naming the field, round trip, parameter-block layout,
// and the ray policies the engine plugs into its residuals.
#include "interface_io.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "refracted_ray.h"

namespace cib::adjust::refraction {
namespace {

using nlohmann::json;

std::string ErrorOf(const json& j) {
  try {
    ParseInterface(j);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(InterfaceIo, ParsesTheSpecExamples) {
  EXPECT_EQ(ParseInterface(json(nullptr)).type, InterfaceType::kNone);
  const InterfaceModel p = ParseInterface(json::parse(R"({"type": "plane", "normal": [0, 2, 0], "offset": -1.5, "n": 1.34,
                                                          "estimate": ["offset"]})"));
  EXPECT_EQ(p.type, InterfaceType::kPlane);
  EXPECT_DOUBLE_EQ(p.plane.normal.y(), 1.0);
  EXPECT_DOUBLE_EQ(p.plane.offset_m, -1.5);
  EXPECT_TRUE(p.estimate_offset);
  EXPECT_FALSE(p.estimate_n);
  std::vector<std::string> warnings;
  const InterfaceModel w = ParseInterface(
      json::parse(R"({"type": "wave", "normal": [0, 1, 0], "offset": 0.0, "n": 1.333, "direction": [1, 0, 0],
                      "waves": [{"k": 0.0279, "a": 0.01, "b": 1.26}, {"k": 0.25, "a": 0.0, "b": 0.07}],
                      "per_image": true, "estimate": ["a", "b"], "colour": "blue"})"),
      &warnings);
  EXPECT_EQ(w.type, InterfaceType::kWave);
  EXPECT_EQ(w.wave.count, 2);
  EXPECT_DOUBLE_EQ(w.wave.waves[0].b_m, 1.26);
  EXPECT_TRUE(w.per_image && w.estimate_a && w.estimate_b && !w.estimate_offset);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("interface.colour"), std::string::npos);
  // Round trip.
  const InterfaceModel w2 = ParseInterface(InterfaceToJson(w));
  EXPECT_EQ(InterfaceToJson(w2), InterfaceToJson(w));
}

TEST(InterfaceIo, ErrorsNameTheField) {
  EXPECT_NE(ErrorOf(json::parse(R"({"type": "lake"})")).find("interface.type"), std::string::npos);
  EXPECT_NE(ErrorOf(json::parse(R"({"type": "plane", "offset": 0})")).find("interface.normal"), std::string::npos);
  EXPECT_NE(ErrorOf(json::parse(R"({"type": "plane", "normal": [0, 1, 0]})")).find("interface.offset"),
            std::string::npos);
  EXPECT_NE(ErrorOf(json::parse(R"({"type": "plane", "normal": [0, 1, 0], "offset": 0, "n": 0.5})")).find("interface.n"),
            std::string::npos);
  EXPECT_NE(ErrorOf(json::parse(R"({"type": "wave", "normal": [0, 1, 0], "offset": 0, "direction": [1, 0, 0],
                                   "waves": [{"k": 0.1, "a": 0.0}]})"))
                .find("interface.waves[0].b"),
            std::string::npos);
  EXPECT_NE(ErrorOf(json::parse(R"({"type": "plane", "normal": [0, 1, 0], "offset": 0, "estimate": ["a"]})"))
                .find("interface.estimate"),
            std::string::npos);
}

TEST(InterfaceIo, ParameterBlockLayout) {
  const InterfaceModel w = ParseInterface(
      json::parse(R"({"type": "wave", "normal": [0, 1, 0], "offset": 0.5, "n": 1.333, "direction": [1, 0, 0],
                      "waves": [{"k": 0.1, "a": 1, "b": 2}, {"k": 0.3, "a": 3, "b": 4}], "estimate": ["b", "offset"]})"));
  EXPECT_EQ(InterfaceBlock(w), (std::vector<double>{0.5, 1.333, 1, 3, 2, 4}));
  EXPECT_EQ(InterfaceBlockConstantIndices(w), (std::vector<int>{1, 2, 3}));  // n, a_1, a_2 fixed
  EXPECT_EQ(InterfaceWaveBlock(w), (std::vector<double>{1, 3, 2, 4}));
}

// A residual written the way the engine's are, with the policy held as a member.
template <typename Ray>
struct PolicyResidual {
  Ray ray;
  template <typename T>
  bool operator()(const T* pose6, const T* point, const T* iface, T* r) const {
    const Pose<T> pose = FreePose(pose6[0], pose6[1], pose6[2], pose6[3], pose6[4], pose6[5]);
    return ray(pose, point, iface, T(1400.0), &r[0], &r[1]);
  }
};

TEST(InterfaceIo, RayPoliciesAgreeWithTheModels) {
  const InterfaceModel m = ParseInterface(json::parse(
      R"({"type": "wave", "normal": [0, 1, 0], "offset": 0.0, "n": 1.333, "direction": [0.8, 0, 0.6],
          "waves": [{"k": 0.0179, "a": 0.07, "b": 0.6}, {"k": 0.2515, "a": 0.002, "b": 0.07}]})"));
  const WaveRay ray{m.wave, {}};
  double pose6[6] = {DegToRad(-88.0), DegToRad(3.0), DegToRad(-7.0), 30.0, 500.0, -20.0};
  double point[3] = {60.0, -10.0, 40.0};
  std::vector<double> iface = InterfaceBlock(m);
  // Fixed-interface call and block call give the same image point.
  const Pose<double> pose = FreePose(pose6[0], pose6[1], pose6[2], pose6[3], pose6[4], pose6[5]);
  double x1, y1, x2, y2;
  ASSERT_TRUE(ray(pose, point, 1400.0, &x1, &y1));
  ASSERT_TRUE(ray(pose, point, iface.data(), 1400.0, &x2, &y2));
  EXPECT_DOUBLE_EQ(x1, x2);
  EXPECT_DOUBLE_EQ(y1, y2);
  // And their derivatives through AutoDiff match numeric differentiation.
  ceres::AutoDiffCostFunction<PolicyResidual<WaveRay>, 2, 6, 3, 6> ad(new PolicyResidual<WaveRay>{ray});
  ceres::NumericDiffCostFunction<PolicyResidual<WaveRay>, ceres::CENTRAL, 2, 6, 3, 6> nd(new PolicyResidual<WaveRay>{ray});
  const double* params[3] = {pose6, point, iface.data()};
  double r1[2], r2[2], j1[3][18], j2[3][18];
  double* jac1[3] = {j1[0], j1[1], j1[2]};
  double* jac2[3] = {j2[0], j2[1], j2[2]};
  ASSERT_TRUE(ad.Evaluate(params, r1, jac1));
  ASSERT_TRUE(nd.Evaluate(params, r2, jac2));
  const int sizes[3] = {6, 3, 6};
  for (int b = 0; b < 3; ++b)
    for (int k = 0; k < 2 * sizes[b]; ++k)
      EXPECT_NEAR(j1[b][k], j2[b][k], 1e-4 * (1.0 + std::abs(j2[b][k]))) << b << " " << k;
  // The pre-check names the reason for a point above the water.
  const double C[3] = {30.0, 500.0, -20.0}, above[3] = {0.0, 3.0, 0.0};
  EXPECT_EQ(CheckWaveObservation(m.wave, C, above), RefractionStatus::kPointNotInWater);
}

struct TiltResidual {
  PlaneRay ray;
  template <typename T>
  bool operator()(const T* pose6, const T* point, const T* iface, const T* normal, T* r) const {
    const Pose<T> pose = FreePose(pose6[0], pose6[1], pose6[2], pose6[3], pose6[4], pose6[5]);
    return ray(pose, point, iface, normal, T(1400.0), &r[0], &r[1]);
  }
};

TEST(InterfaceIo, EstimatedTiltOfAPlane) {
  const InterfaceModel m = ParseInterface(
      json::parse(R"({"type": "plane", "normal": [0.01, 1, -0.02], "offset": -0.3, "estimate": ["normal"]})"));
  EXPECT_TRUE(m.estimate_normal);
  EXPECT_TRUE(ParseInterface(InterfaceToJson(m)).estimate_normal);
  const PlaneRay ray{m.plane};
  double pose6[6] = {DegToRad(-85.0), DegToRad(4.0), DegToRad(20.0), 0.3, 2.1, -0.2};
  double point[3] = {0.5, -1.5, 0.7};
  std::vector<double> iface = InterfaceBlock(m);
  double normal[3] = {m.plane.normal.x(), m.plane.normal.y(), m.plane.normal.z()};
  ceres::AutoDiffCostFunction<TiltResidual, 2, 6, 3, 2, 3> ad(new TiltResidual{ray});
  ceres::NumericDiffCostFunction<TiltResidual, ceres::CENTRAL, 2, 6, 3, 2, 3> nd(new TiltResidual{ray});
  const double* params[4] = {pose6, point, iface.data(), normal};
  double r1[2], r2[2], j1[4][18], j2[4][18];
  double* jac1[4] = {j1[0], j1[1], j1[2], j1[3]};
  double* jac2[4] = {j2[0], j2[1], j2[2], j2[3]};
  ASSERT_TRUE(ad.Evaluate(params, r1, jac1));
  ASSERT_TRUE(nd.Evaluate(params, r2, jac2));
  const int sizes[4] = {6, 3, 2, 3};
  for (int b = 0; b < 4; ++b)
    for (int k = 0; k < 2 * sizes[b]; ++k)
      EXPECT_NEAR(j1[b][k], j2[b][k], 1e-5 * (1.0 + std::abs(j2[b][k]))) << b << " " << k;
}

}  // namespace
}  // namespace cib::adjust::refraction
