// Board calibration end to end on a small rendered session: the estimated camera parameters agree
// with the true camera within their sigmas, sigma0 matches the actual image point errors, and
// camera.json / the report are written.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "calibrate/calibrate.h"
#include "calibrate/calibration_report.h"
#include "test_session.h"

namespace cib::calibrate {
namespace {

// RMS (px) of the detected points about the exact truth: the actual image noise of the detector.
double DetectionRms(const std::string& dir, const CalibrationRun& run) {
  const nlohmann::json truth = testing::ReadJson(dir + "/truth.json");
  std::map<std::pair<std::string, std::string>, cv::Point2d> exact;
  for (const auto& o : truth["observations"]) exact[{o["image"], o["point"]}] = {o["u"].get<double>(), o["v"].get<double>()};
  double ss = 0;
  int n = 0;
  for (const ImagePoints& v : run.views)
    for (size_t i = 0; i < v.points.size(); ++i) {
      const auto it = exact.find({v.image, v.points[i]});
      if (it == exact.end()) continue;  // found although the truth calls it hidden (e.g. > 70 deg oblique)
      const cv::Point2d d = v.uv[i] - it->second;
      ss += d.dot(d);
      n += 2;
    }
  return std::sqrt(ss / n);  // per coordinate
}

TEST(CalibrateBoard, RecoversTheCameraWithinItsSigmas) {
  const render::CalibrationPlan plan = testing::SmallBoardPlan(10);
  const std::string dir = testing::RenderSession(plan, "board_recover");
  CalibrateOptions opt;
  opt.sigma_px = 0.05;
  const CalibrationRun run = Calibrate(ReadCalibrationFolder(dir), opt);
  const CameraSolution& s = run.solution;
  ASSERT_FALSE(s.estimated.empty());
  for (size_t i = 0; i < s.estimated.size(); ++i) {
    const std::string& n = s.estimated[i];
    const double err = CameraParameter(s.camera, n) - CameraParameter(plan.camera, n);
    EXPECT_GT(s.sigma[i], 0) << n;
    EXPECT_LT(std::abs(err), 4.0 * s.sigma[i]) << n << ": estimated " << CameraParameter(s.camera, n) << ", true "
                                                << CameraParameter(plan.camera, n) << ", sigma " << s.sigma[i];
  }
  // sigma0 * sigma_px is the a-posteriori sigma of an image coordinate: it matches the detector's
  // actual error about the truth (to within the part of it the adjustment absorbs).
  const double actual = DetectionRms(dir, run);
  EXPECT_GT(s.sigma0 * opt.sigma_px, 0.6 * actual);
  EXPECT_LT(s.sigma0 * opt.sigma_px, 1.3 * actual);
  EXPECT_LT(run.rms_px, 0.1);

  const std::string out = dir + "/calibration";
  WriteCalibrationReport(run, out);
  const nlohmann::json cam = testing::ReadJson(out + "/camera.json");
  EXPECT_EQ(cam["format"], "cib-camera/1");
  EXPECT_NEAR(cam["camera"]["c"].get<double>(), s.camera.c, 1e-9);
  EXPECT_EQ(cam["correlation"].size(), s.estimated.size());
  EXPECT_TRUE(std::filesystem::exists(out + "/residuals.png"));
  EXPECT_TRUE(std::filesystem::exists(out + "/distortion.png"));
}

TEST(CalibrateBoard, FixedParametersAreHeldAndReported) {
  const std::string dir = testing::RenderSession(testing::SmallBoardPlan(6), "board_fix");
  CalibrateOptions opt;
  opt.fix = {"k2", "cx"};
  const CalibrationRun run = Calibrate(ReadCalibrationFolder(dir), opt);
  for (const std::string& n : opt.fix) {
    EXPECT_EQ(std::count(run.solution.estimated.begin(), run.solution.estimated.end(), n), 0) << n;
    EXPECT_EQ(CameraParameter(run.solution.camera, n), CameraParameter(run.initial, n)) << n;
  }
  EXPECT_THROW(
      {
        CalibrateOptions bad;
        bad.fix = {"k9"};
        Calibrate(ReadCalibrationFolder(dir), bad);
      },
      CalibrationError);
}

TEST(CalibrateBoard, HighCorrelationsBecomeWarnings) {
  const std::string dir = testing::RenderSession(testing::SmallBoardPlan(6), "board_rho");
  CalibrateOptions opt;
  opt.max_abs_rho = 0.0;  // every pair is "too high": each must be reported with the --fix advice
  const CalibrationRun run = Calibrate(ReadCalibrationFolder(dir), opt);
  const size_t m = run.solution.estimated.size();
  ASSERT_EQ(run.solution.warnings.size(), m * (m - 1) / 2);
  EXPECT_NE(run.solution.warnings[0].find("--fix"), std::string::npos);
}

}  // namespace
}  // namespace cib::calibrate
