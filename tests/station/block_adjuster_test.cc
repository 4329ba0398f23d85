// The online adjustment of a session's completed blocks (host/station/block_adjuster.h): the project
// restricted to the blocks done so far, the scale from the radius when no distance is seen, and a
// clear message when a block gave nothing to adjust.
#include "block_adjuster.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <set>
#include <stdexcept>
#include <string>

#include "adjust/simulate_heikkinen.h"

namespace {

using nlohmann::json;

json SimulatedProject(int points) {
  cib::adjust::HeikkinenScenario s;
  s.points = points;
  s.images_per_block = 12;
  s.seed = 3;
  const cib::adjust::HeikkinenTruth truth = cib::adjust::MakeHeikkinenScene(s);
  std::mt19937_64 rng(7);
  return json::parse(cib::adjust::ProjectToJson(cib::adjust::MakeHeikkinenProject(s, truth, rng, nullptr)));
}

TEST(BlockAdjuster, BlockIAloneUsesOnlyItsImagesAndObservations) {
  const json project = SimulatedProject(40);
  const cib::station::BlockSolution s = cib::station::AdjustBlocks(project, {"I"}, nullptr, 0.005);
  EXPECT_EQ(s.blocks, "I");
  // (Whether block I alone converges depends on its geometry: with the camera looking along the
  // circle, far points seen in a few of its images only are weakly intersected. Not asserted here.)
  ASSERT_EQ(s.result["blocks"].size(), 1u);
  EXPECT_EQ(s.result["blocks"][0]["id"], "I");
  std::set<std::string> images;
  for (const json& im : s.result["blocks"][0]["images"]) images.insert(im["id"].get<std::string>());
  int in_block_one = 0;
  for (const json& o : project["observations"]) in_block_one += images.count(o["image"].get<std::string>()) ? 1 : 0;
  EXPECT_EQ(s.n_observations, in_block_one);
  for (const json& o : s.result["observations"]) EXPECT_TRUE(images.count(o["image"].get<std::string>())) << o.dump();
}

TEST(BlockAdjuster, BothBlocksWarmStartedFromBlockI) {
  const json project = SimulatedProject(40);
  const cib::station::BlockSolution one = cib::station::AdjustBlocks(project, {"I"}, nullptr, 0.005);
  const cib::station::BlockSolution both = cib::station::AdjustBlocks(project, {"I", "II"}, &one.result, 0.005);
  EXPECT_EQ(both.blocks, "I+II");
  EXPECT_TRUE(both.converged) << both.message;
  EXPECT_EQ(both.result["blocks"].size(), 2u);
  EXPECT_EQ(both.n_observations, static_cast<int>(project["observations"].size()));
  EXPECT_GT(both.redundancy, one.redundancy);
}

TEST(BlockAdjuster, NoDistanceSeenTakesTheScaleFromTheRadiusAndSaysSo) {
  json project = SimulatedProject(40);
  project["distances"] = json::array();
  const cib::station::BlockSolution s = cib::station::AdjustBlocks(project, {"I", "II"}, nullptr, 0.005);
  EXPECT_TRUE(s.converged) << s.message;
  EXPECT_NE(s.message.find("scale from the radius prior"), std::string::npos) << s.message;
}

TEST(BlockAdjuster, ABlockWithNothingMeasuredSaysWhatIsMissing) {
  json project = SimulatedProject(20);
  // Keep only block II's observations: block I has images but no measurement.
  json kept = json::array();
  for (const json& o : project["observations"])
    if (o["image"].get<std::string>().rfind("II", 0) == 0) kept.push_back(o);
  project["observations"] = kept;
  try {
    cib::station::AdjustBlocks(project, {"I"}, nullptr, 0.005);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("I: nothing to adjust"), std::string::npos) << e.what();
  }
}

}  // namespace

// A session's solution comes with its report: summary.txt and the plots (PNG and SVG) of
// adjust/report_plots.h in the folder given, and the files are listed; the progress has the step.
TEST(BlockAdjuster, WritesTheSolutionsReportAndPlotsIntoTheFolderGiven) {
  const json project = SimulatedProject(40);
  const std::string dir = ::testing::TempDir() + "/cib-block-report-" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::vector<std::string> steps;
  const cib::station::BlockSolution s = cib::station::AdjustBlocks(
      project, {"I", "II"}, nullptr, 0.005, [&](int, int, const std::string& what) { steps.push_back(what); }, dir);
  ASSERT_TRUE(s.converged) << s.message;
  EXPECT_EQ(s.report_error, "");
  for (const char* f : {"summary.txt", "residuals.png", "residuals.svg", "point_sigma.png", "point_sigma.svg",
                        "plan.png", "plan.svg"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
    EXPECT_NE(std::find(s.report_files.begin(), s.report_files.end(), dir + "/" + f), s.report_files.end()) << f;
  }
  EXPECT_NE(std::find(steps.begin(), steps.end(), "report and plots"), steps.end());
  EXPECT_GT(std::filesystem::file_size(dir + "/point_sigma.png"), 10000u);
  std::filesystem::remove_all(dir);
}
