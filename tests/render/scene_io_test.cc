// Scene files: round trip, field-naming errors, and the default scene's layout (thesis Exp. I).
#include <gtest/gtest.h>

#include <cmath>

#include "render/coded_marker.h"
#include "render/default_scene.h"
#include "render/scene_io.h"
#include "render/session_writer.h"

namespace cib::render {
namespace {

TEST(SceneIo, RoundTripKeepsEveryField) {
  const Scene a = DefaultScene();
  const Scene b = SceneFromJson(SceneToJson(a));
  ASSERT_EQ(a.targets.size(), b.targets.size());
  ASSERT_EQ(a.blocks.size(), b.blocks.size());
  EXPECT_DOUBLE_EQ(a.camera.k1, b.camera.k1);
  EXPECT_DOUBLE_EQ(a.blocks[1].phi_deg, b.blocks[1].phi_deg);
  EXPECT_DOUBLE_EQ(a.blocks[1].nominal.radius_m, b.blocks[1].nominal.radius_m);
  for (size_t i = 0; i < a.targets.size(); ++i) {
    EXPECT_EQ(a.targets[i].id, b.targets[i].id);
    EXPECT_EQ(a.targets[i].code, b.targets[i].code);
    EXPECT_NEAR(a.targets[i].center[2], b.targets[i].center[2], 1e-12);
  }
  EXPECT_EQ(b.distances.size(), 1u);
}

TEST(SceneIo, ErrorsNameTheField) {
  nlohmann::json doc = SceneToJson(DefaultScene());
  doc["targets"][3]["code"] = 0;  // bit pattern with a black centre cell: not usable
  try {
    SceneFromJson(doc);
    FAIL() << "accepted an unusable code";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("targets[3].code"), std::string::npos) << e.what();
  }
  doc = SceneToJson(DefaultScene());
  doc["targets"][1]["kind"] = "square";
  EXPECT_THROW(SceneFromJson(doc), SceneError);
  doc = SceneToJson(DefaultScene());
  doc["blocks"][0].erase("id");
  try {
    SceneFromJson(doc);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("blocks[0].id"), std::string::npos) << e.what();
  }
}

std::string Refusal(const nlohmann::json& doc) {
  try {
    SceneFromJson(doc);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(accepted)";
}

// What cannot be rendered (or would be a wrong truth) is refused with its field and value.
TEST(SceneIo, ImpossibleValuesAreRefusedWithFieldAndValue) {
  const nlohmann::json base = SceneToJson(DefaultScene());
  nlohmann::json d = base;
  d["imaging"] = 3;
  EXPECT_EQ(Refusal(d), "imaging: must be an object (got 3)");
  d = base;
  d["imaging"]["exposure_sigma"] = -0.1;
  EXPECT_EQ(Refusal(d), "imaging.exposure_sigma: must be in 0 .. 0.5 (got -0.1)");
  d = base;
  d["distances"][0]["d"] = -1;
  EXPECT_EQ(Refusal(d), "distances[0].d: must be > 0 (got -1)");
  d = base;
  d["targets"][2]["center"] = 3;  // a number where a list belongs
  EXPECT_EQ(Refusal(d), "targets[2].center: must be an array of 3 numbers (got 3)");
  d = base;
  d["poles"] = 3;
  EXPECT_EQ(Refusal(d), "poles: must be an array (got 3)");
  d = base;
  d["blocks"][1]["radius"] = -0.5;
  EXPECT_EQ(Refusal(d), "blocks[1].radius: must be in 0 .. 100 (got -0.5)");
  d = base;
  d["blocks"][0]["stops"] = 1.5;
  EXPECT_EQ(Refusal(d), "blocks[0].stops: must be a whole number in 1 .. 1000 (got 1.5)");
}

// A render that would run for hours is refused before any work, with the number that is too large.
TEST(SceneIo, ARenderOverTheBudgetIsRefusedWithItsNumber) {
  Scene s = DefaultScene();
  SessionOptions o;
  EXPECT_NO_THROW(CheckSessionOptions(s, o));
  EXPECT_LT(EstimateRenderSeconds(SessionWork(s, o)), 60.0);
  s.imaging.blur_px = 1e4;
  try {
    CheckSessionOptions(s, o);
    FAIL() << "accepted a 10000 px blur";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("imaging.blur_px: 10000 px is wider than the frame", 0), 0u) << e.what();
  }
  s.imaging.blur_px = 900;  // narrower than the frame, but hours of work
  try {
    CheckSessionOptions(s, o);
    FAIL() << "accepted a 900 px blur";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("imaging.blur_px: 900 px is too large: rendering would take about", 0), 0u)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("at most "), std::string::npos) << e.what();
  }
  s = DefaultScene();
  o.blur_px = std::nan("");
  EXPECT_THROW(CheckSessionOptions(s, o), SceneError);
  o.blur_px.reset();
  o.noise_grey = -1;
  EXPECT_THROW(CheckSessionOptions(s, o), SceneError);
}

TEST(SceneIo, WithoutBlockPlanTheThesisTwoByThirty) {
  nlohmann::json doc = SceneToJson(DefaultScene());
  doc.erase("blocks");
  const Scene s = SceneFromJson(doc);
  ASSERT_EQ(s.blocks.size(), 2u);
  EXPECT_EQ(s.blocks[0].stops, 30);
  EXPECT_EQ(s.blocks[1].stops, 30);
  EXPECT_NEAR(s.blocks[1].phi_deg - s.blocks[0].phi_deg, 180.0, 2.0);
}

TEST(DefaultScene, LikeExperimentOne) {
  const Scene s = DefaultScene();
  int pole_targets = 0;
  double dmin = 1e9, dmax = 0;
  for (const auto& t : s.targets) {
    EXPECT_TRUE(IsUsableCode(t.code));
    if (t.id.rfind("SB", 0) == 0) continue;
    ++pole_targets;
    const double d = std::hypot(t.center[0], t.center[2]);
    dmin = std::min(dmin, d), dmax = std::max(dmax, d);
  }
  EXPECT_EQ(pole_targets, 43);
  EXPECT_GT(dmin, 2.0);
  EXPECT_LT(dmax, 22.0);
  EXPECT_LT(dmin, 3.0);
  EXPECT_GT(dmax, 20.0);
  ASSERT_EQ(s.distances.size(), 1u);
  EXPECT_NEAR(s.distances[0].d_m, 2.0, 0.01);
  EXPECT_EQ(s.blocks[0].stops, 30);
  EXPECT_DOUBLE_EQ(s.blocks[0].step_deg, 12.0);
}

TEST(CodedMarker, UsableCodesHaveWhiteCentre) {
  ASSERT_GE(UsableCodes().size(), 45u);
  for (int id : UsableCodes()) {
    const cv::Mat b = MarkerBits(id);
    EXPECT_TRUE(b.at<uchar>(1, 1) && b.at<uchar>(2, 2) && b.at<uchar>(1, 2) && b.at<uchar>(2, 1));
  }
}

}  // namespace
}  // namespace cib::render
