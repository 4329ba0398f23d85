// The field reader every document uses: a refusal names the field and the value; a text that does
// not parse names the field being read.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "common/camera_json.h"
#include "common/json_fields.h"

namespace cib::json_fields {
namespace {

struct TestError : std::runtime_error {
  TestError(const std::string& field, const std::string& problem) : std::runtime_error(field + ": " + problem) {}
};

std::string Refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const TestError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(JsonFields, RefusalsNameTheFieldAndTheValue) {
  const json doc = json::parse(R"({"w": 0, "c": -1.5, "s": "x", "n": 1.5, "list": [1, 2], "o": 3})");
  Reader<TestError> r(doc, "camera");
  EXPECT_EQ(Refusal([&] { r.Integer("w", 1, 100); }), "camera.w: must be a whole number in 1 .. 100 (got 0)");
  EXPECT_EQ(Refusal([&] { r.Integer("n", 1, 100); }), "camera.n: must be a whole number in 1 .. 100 (got 1.5)");
  EXPECT_EQ(Refusal([&] { r.Number("c", Positive()); }), "camera.c: must be > 0 (got -1.5)");
  EXPECT_EQ(Refusal([&] { r.Number("s"); }), "camera.s: must be a number (got \"x\")");
  EXPECT_EQ(Refusal([&] { r.Number("missing"); }), "camera.missing: missing");
  EXPECT_EQ(Refusal([&] { r.Numbers("list", 3); }), "camera.list: must be an array of 3 numbers (got an array of 2)");
  EXPECT_EQ(Refusal([&] { r.Object("o"); }), "camera.o: must be an object (got 3)");
  EXPECT_EQ(Refusal([&] { r.Array("o", true); }), "camera.o: must be an array (got 3)");
  EXPECT_DOUBLE_EQ(r.Number("absent", 7.0), 7.0);
  EXPECT_EQ(Refusal([&] { Reader<TestError>(json::array(), ""); }), "(document): must be an object (got an empty array)");
}

TEST(JsonFields, BoundsContainOnlyFiniteNumbers) {
  EXPECT_FALSE(Positive().Contains(std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(NonNegative().Contains(std::nan("")));
  EXPECT_TRUE(Within(0, 1).Contains(1.0));
  EXPECT_FALSE(Within(0, 1).Contains(1.0000001));
  EXPECT_EQ(Within(0, 255).Text(), "must be in 0 .. 255");
  EXPECT_EQ(Bounds({0.0, 100.0, true, false}).Text(), "must be > 0 and <= 100");
}

TEST(JsonFields, AnOverflowNamesItsField) {
  const std::string text = R"({"camera": {"c": 1400, "k1": 1e400}, "blocks": [{"id": "I"}, {"id": "II", "radius": 1e999}]})";
  EXPECT_EQ(Refusal([&] { Parse<TestError>(text, "p.json"); }),
            "p.json: camera.k1: not valid JSON: '1e400' is out of range of a double (the largest is 1.8e308)");
  const std::string text2 = R"({"blocks": [{"id": "I"}, {"id": "II", "radius": 1e999}]})";
  EXPECT_NE(Refusal([&] { Parse<TestError>(text2, "p.json"); }).find("p.json: blocks[1].radius: "), std::string::npos);
  const std::string broken = "{\"a\": [1, 2,\n";
  const std::string m = Refusal([&] { Parse<TestError>(broken, "p.json"); });
  EXPECT_NE(m.find("p.json: a[2]: not valid JSON: line 2"), std::string::npos) << m;
  EXPECT_EQ(m.find("json.exception"), std::string::npos) << m;
}

TEST(CameraJson, ImpossibleCamerasAreRefusedAndSuspiciousOnesWarned) {
  const json good = json::parse(R"({"width": 1280, "height": 1024, "c": 1400, "k1": -2.5e-8})");
  std::vector<std::string> w;
  const adjust::CameraIntrinsics c = ReadCamera<TestError>(good, "camera", &w);
  EXPECT_EQ(c.width, 1280);
  EXPECT_DOUBLE_EQ(c.cx, 639.5);
  EXPECT_TRUE(w.empty()) << w.front();
  json bad = good;
  bad["a"] = -1;
  EXPECT_EQ(Refusal([&] { ReadCamera<TestError>(bad, "camera", &w); }), "camera.a: must be > 0 (got -1)");
  json odd = good;
  odd["k1"] = 1e6;  // px^-2: the corner moves by ~1e14 px
  odd["a"] = 1.5;
  odd["cx"] = -3;
  w.clear();
  ReadCamera<TestError>(odd, "camera", &w);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_NE(w[0].find("camera.cx: -3 px is outside the frame"), std::string::npos) << w[0];
  EXPECT_NE(w[1].find("camera.a: affinity 1.5"), std::string::npos) << w[1];
  EXPECT_NE(w[2].find("camera.k1..p2: the distortion moves a corner"), std::string::npos) << w[2];
}

}  // namespace
}  // namespace cib::json_fields
