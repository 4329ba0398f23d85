// cib-project/1 parsing and validation: round trips, field-naming errors, unknown fields as warnings.
#include <functional>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "project/project.h"

namespace cib::project {
namespace {

const char* kMinimal = R"({
  "format": "cib-project/1",
  "camera": {"width": 1280, "height": 1024, "c": 1400.0, "cx": 639.5, "cy": 511.5},
  "model": "tilt",
  "blocks": [
    {"id": "I", "type": "circular", "omega": 0.5, "phi": 1.0, "kappa": -0.5, "radius": 0.5,
     "prior": {"radius": 0.01, "alpha": 0.05},
     "images": [{"id": "I-00", "alpha": 0.0}, {"id": "I-01", "alpha": 12.0, "theta": 0.1}]},
    {"id": "II", "type": "circular", "phi": 180.0, "radius": 0.5, "estimate": ["height"],
     "images": [{"id": "II-00", "alpha": 0.0}]},
    {"id": "F", "type": "free",
     "images": [{"id": "L", "omega": 3.0, "phi": 0.0, "kappa": -7.0, "X0": 30, "Y0": -30, "Z0": 475}]}
  ],
  "points": [{"id": "P17", "X": 3.1, "Y": 0.4, "Z": -6.0},
             {"id": "C1", "X": 10.0, "Y": 2.0, "Z": -5.0, "sigma": [0.001, 0.002, 0.003], "medium": "water"}],
  "observations": [{"image": "I-01", "point": "P17", "u": 512.25, "v": 300.75, "sigma": 0.2},
                   {"image": "L", "point": "P17", "u": 10, "v": 20}],
  "distances": [{"from": "P17", "to": "C1", "d": 2.0, "sigma": 0.0001}],
  "interface": null
})";

TEST(ProjectIo, ParsesTheSpecExample) {
  const Project p = ParseProject(kMinimal);
  EXPECT_EQ(p.model, BlockModel::kTilt);
  ASSERT_EQ(p.blocks.size(), 3u);
  EXPECT_DOUBLE_EQ(p.blocks[0].omega_deg, 0.5);
  EXPECT_TRUE(p.blocks[0].prior.radius_m.has_value());
  EXPECT_DOUBLE_EQ(*p.blocks[0].prior.alpha_deg, 0.05);
  EXPECT_FALSE(p.blocks[0].prior.omega_deg.has_value());
  EXPECT_TRUE(p.blocks[1].estimate_height);
  EXPECT_FALSE(p.blocks[2].circular);
  EXPECT_DOUBLE_EQ(p.blocks[2].images[0].z0_m, 475.0);
  EXPECT_DOUBLE_EQ(p.blocks[0].images[1].theta_deg, 0.1);
  EXPECT_TRUE(p.points[1].control);
  EXPECT_DOUBLE_EQ(p.points[1].sigma_m[2], 0.003);
  EXPECT_EQ(p.points[1].medium, "water");
  EXPECT_DOUBLE_EQ(p.observations[0].sigma_px, 0.2);
  EXPECT_DOUBLE_EQ(p.observations[1].sigma_px, 1.0);  // default sigma_px
  EXPECT_TRUE(p.warnings.empty());
}

TEST(ProjectIo, RoundTrip) {
  const Project p = ParseProject(kMinimal);
  const Project q = ParseProject(ProjectToJson(p));
  EXPECT_EQ(ProjectToJson(p), ProjectToJson(q));
  EXPECT_EQ(q.blocks[1].images[0].id, "II-00");
  EXPECT_DOUBLE_EQ(q.observations[0].u_px, 512.25);
  EXPECT_DOUBLE_EQ(q.distances[0].sigma_m, 0.0001);
}

TEST(ProjectIo, UnknownFieldsAreWarnings) {
  nlohmann::json j = nlohmann::json::parse(kMinimal);
  j["colour"] = "blue";
  j["blocks"][0]["images"][1]["exposure"] = 3;
  const Project p = ParseProject(j.dump());
  ASSERT_EQ(p.warnings.size(), 2u);
  EXPECT_NE(p.warnings[0].find("blocks[0].images[1].exposure"), std::string::npos);
  EXPECT_NE(p.warnings[1].find("colour"), std::string::npos);
}

// Every bad input names the field.
void ExpectError(const std::function<void(nlohmann::json&)>& edit, const std::string& field) {
  nlohmann::json j = nlohmann::json::parse(kMinimal);
  edit(j);
  try {
    ParseProject(j.dump());
    FAIL() << "no error for " << field;
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

TEST(ProjectIo, BadInputNamesTheField) {
  ExpectError([](nlohmann::json& j) { j["format"] = "cib-project/2"; }, "format");
  ExpectError([](nlohmann::json& j) { j.erase("camera"); }, "camera");
  ExpectError([](nlohmann::json& j) { j["camera"]["c"] = -3; }, "camera.c");
  ExpectError([](nlohmann::json& j) { j["model"] = "fancy"; }, "model");
  ExpectError([](nlohmann::json& j) { j["blocks"][0]["radius"] = "half"; }, "blocks[0].radius");
  ExpectError([](nlohmann::json& j) { j["blocks"][1]["images"][0].erase("alpha"); }, "blocks[1].images[0].alpha");
  ExpectError([](nlohmann::json& j) { j["blocks"][2]["images"][0].erase("Z0"); }, "blocks[2].images[0].Z0");
  ExpectError([](nlohmann::json& j) { j["blocks"][0]["type"] = "square"; }, "blocks[0].type");
  ExpectError([](nlohmann::json& j) { j["blocks"][0]["prior"]["radius"] = 0; }, "blocks[0].prior.radius");
  ExpectError([](nlohmann::json& j) { j["blocks"][1]["images"][0]["id"] = "I-00"; }, "blocks[1].images[0].id");
  ExpectError([](nlohmann::json& j) { j["observations"][1]["image"] = "nowhere"; }, "observations[1].image");
  ExpectError([](nlohmann::json& j) { j["observations"][0]["sigma"] = 0; }, "observations[0].sigma");
  ExpectError([](nlohmann::json& j) { j["distances"][0]["to"] = "Q"; }, "distances[0].to");
  ExpectError([](nlohmann::json& j) { j["points"][1]["sigma"] = "tight"; }, "points[1].sigma");
  ExpectError([](nlohmann::json& j) { j["points"][0].erase("Z"); }, "points[0].X");
  ExpectError([](nlohmann::json& j) { j["camera"]["estimate"] = {"c", "zoom"}; }, "camera.estimate[1]");
}

TEST(ProjectIo, NotJson) {
  try {
    ParseProject("{ not json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "(document)");
  }
}

// A project built in code is held to the same rules as a parsed one.
TEST(ProjectIo, ValidateNamesTheFieldOfATypedProject) {
  const Project good = ParseProject(kMinimal);
  auto expect = [&](const std::function<void(Project&)>& edit, const std::string& field) {
    Project p = good;
    edit(p);
    try {
      ValidateProject(p);
      FAIL() << "no error for " << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  EXPECT_NO_THROW(ValidateProject(good));
  expect([](Project& p) { p.blocks[2].images[0].id = "I-01"; }, "blocks[2].images[0].id");
  expect([](Project& p) { p.blocks[1].id = "I"; }, "blocks[1].id");
  expect([](Project& p) { p.observations[1].point = "nowhere"; }, "observations[1].point");
  expect([](Project& p) { p.points[0].medium = "oil"; }, "points[0].medium");
  expect([](Project& p) { p.distances[0].d_m = 0; }, "distances[0].d");
  expect([](Project& p) { p.blocks.clear(); }, "blocks");
  expect([](Project& p) { p.camera.width = 0; }, "camera.width");
}

}  // namespace
}  // namespace cib::project
