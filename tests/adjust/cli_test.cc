// `cib adjust` exit codes and messages: 0 converged, 1 not converged (result written), 2 invalid input.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "simulate_heikkinen.h"

namespace cib::adjust {
namespace {

struct CmdResult {
  int code;
  std::string err;
};

CmdResult Cib(const std::string& args) {
  // One stderr file per call: ctest runs the cases of this file in parallel processes.
  static int calls = 0;
  const std::string err_file = std::filesystem::temp_directory_path() /
                               ("cib_adjust_cli_err_" + std::to_string(getpid()) + "_" + std::to_string(calls++) + ".txt");
  const int status = std::system((std::string(CIB_EXE) + " " + args + " >/dev/null 2>" + err_file).c_str());
  std::ifstream in(err_file);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WEXITSTATUS(status), ss.str()};
}

std::string Dir() {
  const std::string d = std::filesystem::temp_directory_path() / ("cib_adjust_cli_" + std::to_string(getpid()));
  std::filesystem::create_directories(d);
  return d;
}

Project Small() {
  HeikkinenScenario s;
  s.points = 30;
  s.images_per_block = 12;
  s.noise_px = 0.2;
  const HeikkinenTruth truth = MakeHeikkinenScene(s);
  std::mt19937_64 rng(1);
  return MakeHeikkinenProject(s, truth, rng, nullptr);
}

TEST(CibAdjust, ConvergedWritesResult) {
  const std::string d = Dir();
  SaveProject(Small(), d + "/ok.json");
  std::filesystem::remove(d + "/ok_result.json");
  const CmdResult r = Cib("adjust " + d + "/ok.json --out " + d + "/ok_result.json");
  EXPECT_EQ(r.code, 0) << r.err;
  std::ifstream in(d + "/ok_result.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_NEAR(j["sigma0"].get<double>(), 1.0, 0.2);
  EXPECT_EQ(j["blocks"][0]["correlation"]["names"].size(), 4u);
}

// `cib report` writes its summary and the plots in the formats asked for; an unknown format is
// invalid input named in the message, before anything is adjusted or written.
TEST(CibReport, WritesPlotsInTheFormatsAskedAndRefusesAnUnknownOne) {
  const std::string d = Dir();
  SaveProject(Small(), d + "/rep.json");
  std::filesystem::remove_all(d + "/rep");
  const CmdResult bad = Cib("report " + d + "/rep.json --out " + d + "/rep --format png,jpeg");
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_NE(bad.err.find("'jpeg'"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(d + "/rep"));
  const CmdResult ok = Cib("report " + d + "/rep.json --out " + d + "/rep --format pdf,svg");
  ASSERT_EQ(ok.code, 0) << ok.err;
  for (const char* f : {"summary.txt", "point_sigma.pdf", "point_sigma.svg", "residuals.pdf", "plan.svg"})
    EXPECT_TRUE(std::filesystem::exists(d + "/rep/" + f)) << f;
  EXPECT_FALSE(std::filesystem::exists(d + "/rep/point_sigma.png")) << "png was not asked for";
}

TEST(CibAdjust, InvalidInputExit2NamesFieldNoResult) {
  const std::string d = Dir();
  nlohmann::json j = nlohmann::json::parse(ProjectToJson(Small()));
  j["blocks"][1]["radius"] = -1;
  std::ofstream(d + "/bad.json") << j.dump();
  std::filesystem::remove(d + "/bad_result.json");
  const CmdResult r = Cib("adjust " + d + "/bad.json --out " + d + "/bad_result.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("blocks[1].radius"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(d + "/bad_result.json"));
}

TEST(CibAdjust, NoScaleExit2) {
  const std::string d = Dir();
  Project p = Small();
  p.distances.clear();
  SaveProject(p, d + "/noscale.json");
  const CmdResult r = Cib("adjust " + d + "/noscale.json --out " + d + "/noscale_result.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no scale: add a distance or a control point"), std::string::npos) << r.err;
}

TEST(CibAdjust, UnknownFieldWarnsOnly) {
  const std::string d = Dir();
  nlohmann::json j = nlohmann::json::parse(ProjectToJson(Small()));
  j["operator"] = "J. H.";
  std::ofstream(d + "/warn.json") << j.dump();
  const CmdResult r = Cib("adjust " + d + "/warn.json --out " + d + "/warn_result.json");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.err.find("warning: operator: unknown field ignored"), std::string::npos) << r.err;
}

TEST(CibAdjust, NotConvergedExit1ResultStillWritten) {
  const std::string d = Dir();
  nlohmann::json j = nlohmann::json::parse(ProjectToJson(Small()));
  j["blocks"][0]["omega"] = 4.0;  // far from the truth; one iteration cannot converge
  std::ofstream(d + "/slow.json") << j.dump();
  std::filesystem::remove(d + "/slow_result.json");
  const CmdResult r = Cib("adjust " + d + "/slow.json --out " + d + "/slow_result.json --max-iterations 1 --no-staged");
  EXPECT_EQ(r.code, 1) << r.err;
  std::ifstream in(d + "/slow_result.json");
  ASSERT_TRUE(in.good());
  EXPECT_FALSE(nlohmann::json::parse(in)["converged"].get<bool>());
}

}  // namespace
}  // namespace cib::adjust
