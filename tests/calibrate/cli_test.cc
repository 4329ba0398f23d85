// `cib render --calibration` and `cib calibrate` from the command line: files written, exit codes,
// and the one-line message for bad data.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace {

struct CmdResult {
  int code;
  std::string err;
};

CmdResult Cib(const std::string& args) {
  static int calls = 0;
  const std::string err_file = std::filesystem::temp_directory_path() /
                               ("cib_calib_cli_err_" + std::to_string(getpid()) + "_" + std::to_string(calls++) + ".txt");
  const int status = std::system((std::string(CIB_EXE) + " " + args + " >/dev/null 2>" + err_file).c_str());
  std::ifstream in(err_file);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WEXITSTATUS(status), ss.str()};
}

std::string Dir(const std::string& name) {
  const std::string d = std::filesystem::temp_directory_path() / ("cib_calib_cli_" + std::to_string(getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  return d;
}

TEST(CalibrateCli, BoardRenderedAndCalibrated) {
  const std::string d = Dir("board");
  ASSERT_EQ(Cib("render --calibration board --poses 6 --seed 3 --out " + d).code, 0);
  EXPECT_TRUE(std::filesystem::exists(d + "/V05.png"));
  const CmdResult r = Cib("calibrate board " + d + " --fix k3 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(d + "/calibration/camera.json");
  const nlohmann::json cam = nlohmann::json::parse(in);
  EXPECT_EQ(cam["method"], "board");
  EXPECT_EQ(cam["fixed"], nlohmann::json::array({"k3"}));
  EXPECT_EQ(cam["estimated"].size(), 9u);
  EXPECT_TRUE(cam["opencv_in_our_model"].contains("p2"));
}

TEST(CalibrateCli, BadDataIsOneLineWithExitTwo) {
  const std::string d = Dir("parallel");
  ASSERT_EQ(Cib("render --calibration board --poses 5 --tilt 0 --out " + d).code, 0);
  const CmdResult r = Cib("calibrate board " + d);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("parallel to the board"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  // The wrong method for the folder, an unknown method, an unknown parameter to fix.
  EXPECT_EQ(Cib("calibrate field " + d).code, 2);
  const CmdResult m = Cib("calibrate spiral " + d);
  EXPECT_EQ(m.code, 2);
  EXPECT_NE(m.err.find("not available"), std::string::npos) << m.err;
  EXPECT_EQ(Cib("calibrate board " + d + " --fix k7").code, 2);
  EXPECT_EQ(Cib("render --calibration disc --out " + d).code, 2);
}

TEST(CalibrateCli, ChessboardWithCameraEffectsAndBadDesignsOrEffectsNamed) {
  const std::string d = Dir("chess");
  const std::string board = "--board '{\"pattern\": \"chessboard\", \"inner_corners\": [9, 6], \"square\": 0.03}'";
  ASSERT_EQ(Cib("render --calibration board --poses 6 --seed 5 " + board +
                " --imaging '{\"jpeg_quality\": 90, \"vignetting\": 0.3, \"shot_noise\": 0.3}' --out " + d).code, 0);
  const CmdResult r = Cib("calibrate board " + d + " --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(d + "/calibration/camera.json");
  const nlohmann::json cam = nlohmann::json::parse(in);
  EXPECT_EQ(cam["weights"], "detector");
  EXPECT_GT(cam["median_point_sigma_px"].get<double>(), 0.0);
  // --sigma-px: one a-priori sigma for every point instead.
  ASSERT_EQ(Cib("calibrate board " + d + " --quiet --sigma-px 0.02 --out " + d + "/apriori").code, 0);
  std::ifstream in2(d + "/apriori/camera.json");
  EXPECT_EQ(nlohmann::json::parse(in2)["weights"], "a-priori");
  // Each bad design or effect: exit 2, one line naming the field.
  const std::pair<std::string, std::string> bad[] = {
      {"--board '{\"pattern\": \"hexagons\"}'", "board.pattern"},
      {"--board '{\"pattern\": \"chessboard\", \"inner_corners\": [9], \"square\": 0.03}'", "board.inner_corners"},
      {"--board '{\"pattern\": \"circles\", \"grid\": [7, 5], \"spacing\": 0.02, \"diameter\": 0.03}'", "board.diameter: need 0 < diameter < spacing, got diameter 0.03"},
      {"--imaging '{\"jpeg_quality\": 101}'", "imaging.jpeg_quality: must be a whole number in 0 .. 100 (got 101)"},
      {"--imaging '{\"exposure\": 0}'", "imaging.exposure"},
      {"--imaging '{\"motion_blur_deg\": 1}'", "imaging.motion_blur_deg"},
      {"--imaging '{\"vignetting\": 1.5'", "--imaging"},
      {"--imaging '{\"sharpness\": 2}'", "imaging.sharpness: unknown"}};
  for (const auto& [option, field] : bad) {
    const CmdResult e = Cib("render --calibration board --poses 4 " + option + " --out " + Dir("chess_bad"));
    EXPECT_EQ(e.code, 2) << option;
    EXPECT_NE(e.err.find(field), std::string::npos) << option << ": " << e.err;
    EXPECT_EQ(std::count(e.err.begin(), e.err.end(), '\n'), 1) << e.err;
  }
}

TEST(CalibrateCli, PlumbLinesRenderedAndCalibrated) {
  const std::string d = Dir("plumb");
  ASSERT_EQ(Cib("render --calibration plumb --lines 10 --seed 2 --out " + d).code, 0);
  EXPECT_TRUE(std::filesystem::exists(d + "/plumb_truth.json"));
  // The camera's c, cx, cy, a, b are needed: without --camera the method says so.
  const CmdResult none = Cib("calibrate plumb " + d);
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("--camera"), std::string::npos) << none.err;
  const CmdResult r = Cib("calibrate plumb " + d + " --camera " + d + "/plumb_truth.json --from-zero --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(d + "/calibration/camera.json");
  const nlohmann::json cam = nlohmann::json::parse(in);
  EXPECT_EQ(cam["method"], "plumb");
  std::ifstream tin(d + "/plumb_truth.json");
  const nlohmann::json truth = nlohmann::json::parse(tin);
  // Started from no distortion, the solution found the true k1 (not the zero it started from).
  const double k1 = cam["camera"]["k1"].get<double>(), k1_true = truth["camera"]["k1"].get<double>();
  EXPECT_NE(k1_true, 0.0);
  EXPECT_NEAR(k1, k1_true, 0.05 * std::abs(k1_true)) << cam.dump();
}

TEST(CalibrateCli, FieldAsFreeNetworkAlternatedWithPlumbLines) {
  const std::string f = Dir("field_free"), pl = Dir("field_free_plumb");
  ASSERT_EQ(Cib("render --calibration field --poses 8 --seed 4 --out " + f).code, 0);
  ASSERT_EQ(Cib("render --calibration plumb --camera " + f + "/truth.json --rolls 0,90,180,270 --out " + pl).code, 0);
  const CmdResult r = Cib("calibrate field " + f + " --datum inner --plumb " + pl + " --fix k3 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(f + "/calibration/camera.json");
  const nlohmann::json cam = nlohmann::json::parse(in);
  EXPECT_EQ(cam["method"], "field+plumb");
  EXPECT_EQ(cam["datum"], "inner");
  EXPECT_GE(cam["alternation"].size(), 3u);
  std::ifstream rep(f + "/calibration/report.txt");
  std::stringstream text;
  text << rep.rdbuf();
  EXPECT_NE(text.str().find("datum: free network, inner constraints"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("plumb-line alternation: round 1"), std::string::npos) << text.str();
  // A datum the method does not know, and --datum for the board.
  const CmdResult bad = Cib("calibrate field " + f + " --datum loose");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--datum"), std::string::npos) << bad.err;
}

}  // namespace
