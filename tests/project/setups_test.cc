// Set-ups of a cib-project/1 (docs/adjust.md "Set-ups"): parsing, round trip, the refusals naming
// their field, and a project without set-ups being exactly one set-up.
#include <functional>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "project/project.h"

namespace cib::project {
namespace {

const char* kNetwork = R"({
  "format": "cib-project/1",
  "camera": {"width": 1280, "height": 1024, "c": 1400.0},
  "setups": [
    {"id": "S1"},
    {"id": "S2", "phi": 30.0, "X0": 6.0, "Y0": 0.1, "Z0": -2.0, "levelled": true,
     "prior": {"phi": 5.0, "Y0": 0.05}},
    {"id": "S3", "omega": 0.2, "phi": -40.0, "kappa": 0.1, "X0": -3.0, "Z0": 4.0,
     "prior": {"omega": 0.05, "kappa": 0.05}}
  ],
  "blocks": [
    {"id": "I", "radius": 0.5, "images": [{"id": "I-00", "alpha": 0.0}]},
    {"id": "S2/I", "setup": "S2", "radius": 0.5, "images": [{"id": "S2/I-00", "alpha": 0.0}]},
    {"id": "S3/I", "setup": "S3", "radius": 0.5, "images": [{"id": "S3/I-00", "alpha": 0.0}]},
    {"id": "S3/II", "setup": "S3", "phi": 180.0, "radius": 0.5, "images": [{"id": "S3/II-00", "alpha": 0.0}]},
    {"id": "F", "type": "free",
     "images": [{"id": "L", "omega": 0.0, "phi": 0.0, "kappa": 0.0, "X0": 1, "Y0": 0, "Z0": 1}]}
  ],
  "points": [{"id": "P1", "X": 3.0, "Y": 0.0, "Z": -6.0}],
  "observations": [{"image": "I-00", "point": "P1", "u": 10, "v": 20},
                   {"image": "S3/II-00", "point": "P1", "u": 11, "v": 21}]
})";

nlohmann::json Network() { return nlohmann::json::parse(kNetwork); }

TEST(Setups, ParsedWithTheirBlocks) {
  const Project p = ParseProject(kNetwork);
  ASSERT_EQ(SetupCount(p), 3);
  EXPECT_EQ(p.setups[1].id, "S2");
  EXPECT_TRUE(p.setups[1].levelled);
  EXPECT_FALSE(p.setups[2].levelled);
  EXPECT_DOUBLE_EQ(p.setups[1].phi_deg, 30.0);
  EXPECT_DOUBLE_EQ(p.setups[1].x0_m, 6.0);
  EXPECT_DOUBLE_EQ(p.setups[2].kappa_deg, 0.1);
  EXPECT_DOUBLE_EQ(*p.setups[1].prior.sigma[1], 5.0);  // phi: a compass
  EXPECT_DOUBLE_EQ(*p.setups[1].prior.sigma[4], 0.05);  // Y0
  EXPECT_FALSE(p.setups[1].prior.sigma[0].has_value());
  EXPECT_DOUBLE_EQ(*p.setups[2].prior.sigma[0], 0.05);  // omega: a level
  EXPECT_EQ(p.blocks[0].setup, 0);  // no "setup": the first
  EXPECT_EQ(p.blocks[1].setup, 1);
  EXPECT_EQ(p.blocks[2].setup, 2);
  EXPECT_EQ(p.blocks[3].setup, 2);
  EXPECT_EQ(SetupId(p, 2), "S3");
  EXPECT_TRUE(p.warnings.empty());
}

TEST(Setups, RoundTrip) {
  const Project p = ParseProject(kNetwork);
  const std::string text = ProjectToJson(p);
  const Project q = ParseProject(text);
  EXPECT_EQ(ProjectToJson(q), text);
  EXPECT_EQ(q.blocks[1].setup, 1);
  EXPECT_DOUBLE_EQ(*q.setups[2].prior.sigma[2], 0.05);
  EXPECT_EQ(nlohmann::json::parse(text)["blocks"][2]["setup"], "S3");
}

// Every existing project stays valid unchanged: no set-ups is one implicit set-up, and the writer
// adds neither "setups" nor a block's "setup".
TEST(Setups, AProjectWithoutSetupsIsOneSetup) {
  nlohmann::json j = Network();
  j.erase("setups");
  for (auto& b : j["blocks"]) b.erase("setup");
  const Project p = ParseProject(j.dump());
  EXPECT_EQ(SetupCount(p), 1);
  EXPECT_EQ(SetupId(p, 0), "");
  for (const BlockSpec& b : p.blocks) EXPECT_EQ(b.setup, 0);
  const nlohmann::json out = ProjectDocument(p);
  EXPECT_FALSE(out.contains("setups"));
  for (const auto& b : out["blocks"]) EXPECT_FALSE(b.contains("setup"));
}

void ExpectError(const std::function<void(nlohmann::json&)>& edit, const std::string& field) {
  nlohmann::json j = Network();
  edit(j);
  try {
    ParseProject(j.dump());
    FAIL() << "no error for " << field;
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

TEST(Setups, BadSetupsNameTheField) {
  ExpectError([](nlohmann::json& j) {
    j["setups"][2]["id"] = "S2";
    j["blocks"][2]["setup"] = j["blocks"][3]["setup"] = "S2";
  }, "setups[2].id");
  ExpectError([](nlohmann::json& j) { j["setups"][1]["id"] = j["blocks"][1]["setup"] = ""; }, "setups[1].id");
  ExpectError([](nlohmann::json& j) { j["setups"][1].erase("id"); }, "setups[1].id");
  ExpectError([](nlohmann::json& j) { j["setups"][1]["X0"] = "far"; }, "setups[1].X0");
  ExpectError([](nlohmann::json& j) { j["setups"][1]["levelled"] = "yes"; }, "setups[1].levelled");
  ExpectError([](nlohmann::json& j) { j["setups"][1]["omega"] = 0.3; }, "setups[1].omega");
  ExpectError([](nlohmann::json& j) { j["setups"][1]["kappa"] = 0.3; }, "setups[1].kappa");
  ExpectError([](nlohmann::json& j) { j["setups"][1]["prior"]["omega"] = 0.1; }, "setups[1].prior.omega");
  ExpectError([](nlohmann::json& j) { j["setups"][2]["prior"]["X0"] = 0; }, "setups[2].prior.X0");
  ExpectError([](nlohmann::json& j) { j["setups"][0]["prior"] = {{"phi", 1.0}}; }, "setups[0].prior.phi");
  ExpectError([](nlohmann::json& j) { j["blocks"][1]["setup"] = "S9"; }, "blocks[1].setup");
  ExpectError([](nlohmann::json& j) { j["blocks"][4]["setup"] = "S2"; }, "blocks[4].setup");
  ExpectError([](nlohmann::json& j) { j["blocks"][1]["setup"] = "S3"; }, "setups[1]");  // S2 left without a block
  ExpectError([](nlohmann::json& j) { j.erase("setups"); }, "blocks[1].setup");
  ExpectError([](nlohmann::json& j) {
    j["interface"] = {{"type", "plane"}, {"normal", {0, 1, 0}}, {"offset", -1.0}, {"n", 1.333}};
  }, "setups");
}

TEST(Setups, UnknownSetupFieldsAreWarnings) {
  nlohmann::json j = Network();
  j["setups"][1]["tripod"] = "Manfrotto";
  j["setups"][2]["prior"]["roll"] = 1.0;
  const Project p = ParseProject(j.dump());
  ASSERT_EQ(p.warnings.size(), 2u);
  EXPECT_NE(p.warnings[0].find("setups[1].tripod"), std::string::npos) << p.warnings[0];
  EXPECT_NE(p.warnings[1].find("setups[2].prior.roll"), std::string::npos) << p.warnings[1];
}

TEST(Setups, ValidateNamesTheFieldOfATypedProject) {
  const Project good = ParseProject(kNetwork);
  Project p = good;
  p.blocks[2].setup = 7;
  try {
    ValidateProject(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "blocks[2].setup");
  }
  p = good;
  p.blocks[4].setup = 1;  // the free block
  EXPECT_THROW(ValidateProject(p), InputError);
}

// Restrict keeps the set-ups of the kept blocks, renumbered; the first kept one is the datum.
TEST(Setups, RestrictKeepsTheSetupsOfTheKeptBlocks) {
  const Project p = ParseProject(kNetwork);
  const Project r = Restrict(p, {"S3/II", "S2/I"});
  ASSERT_EQ(r.setups.size(), 2u);
  EXPECT_EQ(r.setups[0].id, "S2");
  EXPECT_EQ(r.setups[1].id, "S3");
  EXPECT_FALSE(r.setups[0].prior.sigma[1].has_value());  // the datum takes no prior
  EXPECT_TRUE(r.setups[1].prior.sigma[0].has_value());
  ASSERT_EQ(r.blocks.size(), 2u);
  EXPECT_EQ(r.blocks[0].id, "S2/I");
  EXPECT_EQ(r.blocks[0].setup, 0);
  EXPECT_EQ(r.blocks[1].setup, 1);
  EXPECT_NO_THROW(ValidateProject(r));
  const Project one = Restrict(p, {"I"});
  ASSERT_EQ(one.setups.size(), 1u);
  EXPECT_EQ(one.setups[0].id, "S1");
}

}  // namespace
}  // namespace cib::project
