// The command entry points end to end: render a session to disk, calibrate it from the files.
#include "calibrate/plumb/plumb_command.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "calibrate/plumb/plumb_io.h"
#include "render/scene_io.h"
#include "plumb_test_data.h"

namespace cib::calibrate::plumb {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("cib_plumb_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

TEST(PlumbCommand, RendersAndCalibratesFromTheFolder) {
  const fs::path dir = TempDir("cmd");
  const auto truth = testing::Barrel();
  std::ofstream(dir / "camera.json") << nlohmann::json({{"camera", render::CameraToJson(truth)}}).dump();
  PlumbRenderOptions o;
  o.lines_per_image = 8;
  std::ostringstream out, err;
  ASSERT_EQ(RunRenderPlumb((dir / "s").string(), (dir / "camera.json").string(), o, out, err), 0) << err.str();
  EXPECT_TRUE(fs::exists(dir / "s" / "plumb-02.png"));
  EXPECT_TRUE(fs::exists(dir / "s" / "plumb_truth.json"));

  CalibratePlumbArgs args;
  args.dir = (dir / "s").string();
  args.camera_path = (dir / "s" / "plumb_truth.json").string();
  args.from_zero = true;
  args.out_dir = (dir / "cal").string();
  const int rc = RunCalibratePlumb(args, out, err);
  ASSERT_EQ(rc, 0) << err.str();
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "cal" / "camera.json"));
  EXPECT_EQ(j.at("format"), "cib-camera/1");
  EXPECT_EQ(j.at("method"), "plumb");
  EXPECT_EQ(j.at("fixed").size(), 6u);  // c, cx, cy, a, b, k3
  EXPECT_EQ(j.at("camera").at("c").get<double>(), truth.c);
  const double k1 = j.at("camera").at("k1").get<double>(), sk1 = j.at("sigma").at("k1").get<double>();
  EXPECT_LT(std::abs(k1 - truth.k1), 3 * sk1);
  EXPECT_NEAR(j.at("covariance")[0][0].get<double>(), sk1 * sk1, 1e-6 * sk1 * sk1);
  EXPECT_EQ(j.at("correlation").size(), 4u);
  EXPECT_TRUE(fs::exists(dir / "cal" / "report.txt"));
  EXPECT_TRUE(fs::exists(dir / "cal" / "distortion.png"));
  EXPECT_TRUE(fs::exists(dir / "cal" / "residuals.png"));
  fs::remove_all(dir);
}

TEST(PlumbCommand, BadInputGivesOneLineAndExitTwo) {
  const fs::path dir = TempDir("bad");
  std::ostringstream out, err;
  CalibratePlumbArgs args;
  args.dir = dir.string();
  EXPECT_EQ(RunCalibratePlumb(args, out, err), 2);
  EXPECT_NE(err.str().find("--camera"), std::string::npos);
  std::ofstream(dir / "camera.json") << R"({"camera": {"width": 640, "height": 512, "c": -3}})";
  args.camera_path = (dir / "camera.json").string();
  err.str("");
  EXPECT_EQ(RunCalibratePlumb(args, out, err), 2);
  EXPECT_NE(err.str().find("camera.c: must be > 0"), std::string::npos) << err.str();
  std::ofstream(dir / "camera.json") << R"({"camera": {"width": 640, "height": 512, "c": 700}})";
  err.str("");
  EXPECT_EQ(RunCalibratePlumb(args, out, err), 2);
  EXPECT_NE(err.str().find("no images"), std::string::npos) << err.str();
  args.fix = {"cx"};
  err.str("");
  EXPECT_EQ(RunCalibratePlumb(args, out, err), 2);
  EXPECT_NE(err.str().find("--fix: \"cx\""), std::string::npos) << err.str();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cib::calibrate::plumb
