// `cib adjust` exit codes and messages: 0 converged, 1 not converged (result written), 2 invalid input.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "simulate_heikkinen.h"

namespace cib::adjust {
namespace {

struct CmdResult {
  int code;
  std::string err, out;
};

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CmdResult Cib(const std::string& args) {
  // One output file per call: ctest runs the cases of this file in parallel processes.
  static int calls = 0;
  const std::string base = std::filesystem::temp_directory_path() /
                           ("cib_adjust_cli_" + std::to_string(getpid()) + "_" + std::to_string(calls++));
  const int status =
      std::system((std::string(CIB_EXE) + " " + args + " >" + base + ".out 2>" + base + ".err").c_str());
  return {WEXITSTATUS(status), Slurp(base + ".err"), Slurp(base + ".out")};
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

// Every held parameter is listed in the result's "datum" with its rule (spec "Circular block model").
TEST(CibAdjust, DatumListsEveryHold) {
  const std::string d = Dir();
  HeikkinenScenario s;
  s.points = 25;
  s.images_per_block = 12;
  s.noise_px = 0.3;
  s.model = BlockModel::kTiltRoll;
  s.seed = 7;  // the scene of datum_gauge_test.cc
  const HeikkinenTruth truth = MakeHeikkinenScene(s);
  std::mt19937_64 rng(3);
  SaveProject(MakeHeikkinenProject(s, truth, rng, nullptr), d + "/tiltroll.json");
  const CmdResult r = Cib("adjust " + d + "/tiltroll.json --out " + d + "/tiltroll_result.json --no-stats");
  ASSERT_NE(r.code, 2) << r.err;
  std::ifstream in(d + "/tiltroll_result.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  std::vector<std::string> held;
  for (const auto& h : j["datum"]) held.push_back(h["parameter"].get<std::string>());
  EXPECT_EQ(held, (std::vector<std::string>{"I-00.alpha", "I-00.theta", "I-00.nu", "I-03.theta", "I-03.nu",
                                            "II-00.theta", "II-00.nu"}));
  EXPECT_NE(j["datum"][3]["reason"].get<std::string>().find("a constraint"), std::string::npos);
  EXPECT_EQ(j["datum"][0]["reason"].get<std::string>().rfind("spec:", 0), 0u);
}

// Issue 15: what has no meaning is refused naming the field and the value (exit 2, no result file).
TEST(CibAdjust, MeaninglessInputIsRefusedByFieldAndValue) {
  const std::string d = Dir();
  const nlohmann::json good = nlohmann::json::parse(ProjectToJson(Small()));
  struct Case {
    const char* name;
    std::function<std::string(nlohmann::json&)> edit;  // edits the document, returns its text
    const char* says;
  };
  auto text = [](nlohmann::json& j) { return j.dump(); };
  const std::vector<Case> cases = {
      {"a_negative", [&](nlohmann::json& j) { j["camera"]["a"] = -1; return text(j); }, "camera.a: must be > 0, got -1"},
      {"a_zero", [&](nlohmann::json& j) { j["camera"]["a"] = 0; return text(j); }, "camera.a: must be > 0, got 0"},
      {"c_zero", [&](nlohmann::json& j) { j["camera"]["c"] = 0; return text(j); }, "camera.c: must be > 0, got 0"},
      {"sigma_negative", [&](nlohmann::json& j) { j["observations"][0]["sigma"] = -1; return text(j); },
       "observations[0].sigma: must be > 0, got -1"},
      {"sigma_px_zero", [&](nlohmann::json& j) { j["sigma_px"] = 0; return text(j); }, "sigma_px: must be > 0, got 0"},
      {"twice", [&](nlohmann::json& j) { j["observations"].push_back(j["observations"][5]); return text(j); },
       "is observed in image"},
      {"list_20_times",
       [&](nlohmann::json& j) {
         const nlohmann::json one = j["observations"];
         for (int k = 1; k < 20; ++k)
           for (const auto& o : one) j["observations"].push_back(o);
         return text(j);
       },
       "again (first in observations[0])"},
      {"u_1e400",
       [&](nlohmann::json& j) {
         j["observations"][3]["u"] = 123456.5;
         std::string t = text(j);
         t.replace(t.find("123456.5"), 8, "1e400");
         return t;
       },
       "observations[3].u: number out of range: 1e400"},
      {"k1_1e400",
       [&](nlohmann::json& j) {
         j["camera"]["k1"] = 654321.5;
         std::string t = text(j);
         t.replace(t.find("654321.5"), 8, "-1e400");
         return t;
       },
       "camera.k1: number out of range: -1e400"},
      {"u_off_the_sensor", [&](nlohmann::json& j) { j["observations"][0]["u"] = 1e308; return text(j); },
       "observations[0].u: must be on the sensor"},
  };
  for (const Case& c : cases) {
    nlohmann::json j = good;
    const std::string path = d + "/" + c.name + ".json", out = d + "/" + c.name + "_result.json";
    std::ofstream(path) << c.edit(j);
    std::filesystem::remove(out);
    const CmdResult r = Cib("adjust " + path + " --out " + out);
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.name;
  }
}

// Issue 15: a solve that could not do its job says so with its reason (exit 1, never "converged"),
// and the result says "converged": false with the reason.
TEST(CibAdjust, DivergenceIsAFailureWithItsReason) {
  const std::string d = Dir();
  const nlohmann::json good = nlohmann::json::parse(ProjectToJson(Small()));
  struct Case {
    const char* name;
    std::function<void(nlohmann::json&)> edit;
    const char* says;
  };
  const std::vector<Case> cases = {
      {"k1_1e6", [](nlohmann::json& j) { j["camera"]["k1"] = 1e6; }, "diverged: sigma0 = "},
      {"point_1e308", [](nlohmann::json& j) { j["points"][0]["X"] = 1e308; }, "at the initial values observations["},
      {"radius_1e308", [](nlohmann::json& j) { j["blocks"][0]["radius"] = 1e308; }, "at the initial values observations["},
  };
  for (const Case& c : cases) {
    nlohmann::json j = good;
    c.edit(j);
    const std::string path = d + "/" + c.name + ".json", out = d + "/" + c.name + "_result.json";
    std::ofstream(path) << j.dump();
    const CmdResult r = Cib("adjust " + path + " --out " + out);
    EXPECT_EQ(r.code, 1) << c.name << ": " << r.err << r.out;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(r.out.find("converged in"), r.out.find("NOT converged in") + 4) << c.name << ": " << r.out;
    std::ifstream in(out);
    ASSERT_TRUE(in.good()) << c.name;
    const nlohmann::json res = nlohmann::json::parse(in);
    EXPECT_FALSE(res["converged"].get<bool>()) << c.name;
    EXPECT_NE(res.value("failure", std::string()).find(c.says), std::string::npos) << c.name;
    EXPECT_GE(res["iterations"].get<int>(), 0) << c.name;
  }
}

// Issue 15: legal but suspicious values are named in a warning.
TEST(CibAdjust, SuspiciousCameraValuesAreWarnings) {
  const std::string d = Dir();
  nlohmann::json j = nlohmann::json::parse(ProjectToJson(Small()));
  j["camera"]["k1"] = 1e6;
  j["camera"]["a"] = 0.8;
  std::ofstream(d + "/suspicious.json") << j.dump();
  const CmdResult r = Cib("adjust " + d + "/suspicious.json --out " + d + "/suspicious_result.json");
  EXPECT_NE(r.err.find("warning: camera: the distortion (k1 = 1e+06, k2 = 0, k3 = 0, p1 = 0, p2 = 0) moves the image "
                       "corner"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("warning: camera.a = 0.8 is far from 1"), std::string::npos) << r.err;
}

// The per-observation statistics as CSV (issue 13, "Speed and scale").
TEST(CibAdjust, TableOfObservations) {
  const std::string d = Dir();
  const Project p = Small();
  SaveProject(p, d + "/table.json");
  const CmdResult r = Cib("adjust " + d + "/table.json --out " + d + "/table_result.json --table " + d + "/table.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(d + "/table.csv");
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header.rfind("image,point,u_px,v_px,sigma_px,vx_px,vy_px,r_x,r_y,w_x,w_y,", 0), 0u) << header;
  EXPECT_EQ(first.rfind(p.observations[0].image + "," + p.observations[0].point + ",", 0), 0u) << first;
  size_t lines = 2;
  for (std::string l; std::getline(in, l);) ++lines;
  EXPECT_EQ(lines, p.observations.size() + 1);
  // The result is compact (one line) and means what the indented form meant.
  const std::string text = Slurp(d + "/table_result.json");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);
  EXPECT_EQ(nlohmann::json::parse(text)["observations"].size(), p.observations.size());
}

}  // namespace
}  // namespace cib::adjust
