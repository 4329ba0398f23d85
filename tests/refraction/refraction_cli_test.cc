// `cib simulate okamoto` and `cib simulate tank` from the command line: the documents they write,
// a written project adjusted by `cib adjust` (with the bias without the interface), and bad options
// refused with exit 2 and a one-line message naming the option.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

struct CmdResult {
  int code;
  std::string out, err;
};

CmdResult Cib(const std::string& args) {
  static int calls = 0;
  const std::string base = std::filesystem::temp_directory_path() /
                           ("cib_refr_cli_" + std::to_string(getpid()) + "_" + std::to_string(calls++));
  const int status =
      std::system((std::string(CIB_EXE) + " " + args + " >" + base + ".out 2>" + base + ".err").c_str());
  auto read = [](const std::string& f) {
    std::ifstream in(f);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  return {WEXITSTATUS(status), read(base + ".out"), read(base + ".err")};
}

std::string Dir() {
  const std::string d = std::filesystem::temp_directory_path() / ("cib_refr_cli_" + std::to_string(getpid()));
  std::filesystem::create_directories(d);
  return d;
}

nlohmann::json Read(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(CibSimulateOkamoto, WritesTheSimulationDocumentAndPrintsThePaper) {
  const std::string d = Dir();
  const CmdResult r = Cib("simulate okamoto --depth 10 --photography non-simultaneous --runs 2 --seed 3 --json " + d +
                          "/ok.json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("paper, Table 6"), std::string::npos) << r.out;
  const nlohmann::json j = Read(d + "/ok.json");
  EXPECT_EQ(j["scenario"], "okamoto");
  EXPECT_EQ(j["adjustment"], "engine");
  EXPECT_EQ(j["runs"], 2);
  EXPECT_EQ(j["photography"], "non-simultaneous");
  EXPECT_EQ(j["paper"]["table"], "6");
  EXPECT_LT(j["reference"]["max_point_difference_m"].get<double>(), 1e-4);
}

TEST(CibSimulateOkamoto, WrittenProjectAdjustsWithCibAdjust) {
  const std::string d = Dir() + "/okproj";
  ASSERT_EQ(Cib("simulate okamoto --photography non-simultaneous --write-project " + d).code, 0);
  const CmdResult r = Cib("adjust " + d + "/project.json --out " + d + "/result.json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json res = Read(d + "/result.json");
  ASSERT_EQ(res["interface"]["images"].size(), 2u);  // per-image waves
  const nlohmann::json truth = Read(d + "/truth.json");
  EXPECT_NEAR(res["interface"]["images"][1]["waves"][1]["a"].get<double>(),
              truth["images"][1]["waves"][1]["a"].get<double>(), 0.05);
}

TEST(CibSimulateTank, BiasWithoutTheInterfaceThroughCibAdjust) {
  const std::string d = Dir() + "/tank";
  ASSERT_EQ(Cib("simulate tank --write-project " + d).code, 0);
  ASSERT_EQ(Cib("adjust " + d + "/project.json --out " + d + "/with.json").code, 0);
  ASSERT_EQ(Cib("adjust " + d + "/project-no-interface.json --out " + d + "/without.json").code, 0);
  const nlohmann::json with = Read(d + "/with.json"), without = Read(d + "/without.json"), truth = Read(d + "/truth.json");
  EXPECT_NEAR(with["sigma0"].get<double>(), 1.0, 0.15);
  EXPECT_GT(without["sigma0"].get<double>(), 3.0);
  double dy_with = 0.0, dy_without = 0.0;
  int n = 0;
  for (size_t k = 0; k < truth["points"].size(); ++k) {
    if (truth["points"][k]["control"].get<bool>()) continue;
    dy_with += with["points"][k]["Y"].get<double>() - truth["points"][k]["Y"].get<double>();
    dy_without += without["points"][k]["Y"].get<double>() - truth["points"][k]["Y"].get<double>();
    ++n;
  }
  EXPECT_LT(std::abs(dy_with / n), 0.002);
  EXPECT_GT(dy_without / n, 0.1);  // apparent depth: too shallow
}

TEST(CibSimulate, BadOptionsAreRefusedNamingThem) {
  CmdResult r = Cib("simulate okamoto --photography sometimes --runs 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--photography"), std::string::npos) << r.err;
  r = Cib("simulate okamoto --depth -3 --runs 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("depth"), std::string::npos) << r.err;
  r = Cib("simulate tank --noise -1 --runs 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("noise"), std::string::npos) << r.err;
  r = Cib("simulate pool");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("okamoto, tank"), std::string::npos) << r.err;
}

}  // namespace
