// The plain chessboard and the symmetric and asymmetric circle grids end to end on rendered
// sessions: every point in the frame found with its identity and an accurate centre whose sigma
// is honest, the camera recovered within its sigmas with sigma0 near 1 (the points weighted by
// their own sigma), a view without the board named and skipped, wrong points rejected by data
// snooping by name, a blurred view named.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "support/board_truth.h"
#include "calibrate/calibrate.h"
#include "render/calibration_board.h"
#include "test_session.h"

namespace cib::calibrate {
namespace {

struct Pattern {
  const char* name;
  nlohmann::json board;
  bool symmetric;  // looks the same turned by 180 deg
};

std::vector<Pattern> Patterns() {
  using nlohmann::json;
  return {{"chessboard", json::parse(R"({"pattern": "chessboard", "inner_corners": [9, 6], "square": 0.03})"), false},
          {"circles", json::parse(R"({"pattern": "circles", "grid": [7, 5], "spacing": 0.04, "diameter": 0.02})"), true},
          {"asymmetric_circles",
           json::parse(R"({"pattern": "asymmetric_circles", "grid": [4, 11], "spacing": 0.02, "diameter": 0.012})"), false}};
}

render::CalibrationPlan PatternPlan(const Pattern& p, int poses) {
  render::CalibrationPlan plan = testing::SmallBoardPlan(poses);
  plan.board = p.board;
  return plan;
}

int BoardPoints(const Pattern& p) { return static_cast<int>(render::CalibrationBoardFromJson(p.board)->Points().size()); }

class BoardPatterns : public ::testing::TestWithParam<Pattern> {};

TEST_P(BoardPatterns, PointsFoundWithTheirIdentityAndAnHonestSigma) {
  const Pattern& p = GetParam();
  const std::string dir = testing::RenderSession(PatternPlan(p, 6), std::string("pattern_detect_") + p.name);
  const std::vector<ImagePoints> views = DetectViews(ReadCalibrationFolder(dir));
  const cib::testing::BoardAcceptance a = cib::testing::CompareWithTruth(dir + "/truth.json", views, p.symmetric, BoardPoints(p));
  std::printf("%s: found %d of %d, wrong %d, rms %.4f px, max %.4f px, error/sigma %.2f\n", p.name, a.found, a.in_frame,
              a.wrong, a.rms_px, a.max_px, a.rms_ratio);
  EXPECT_EQ(a.views_detected, a.views);
  EXPECT_GT(a.coverage(), 0.9);
  EXPECT_EQ(a.wrong, 0);
  EXPECT_LT(a.rms_px, 0.03);
  EXPECT_GT(a.rms_ratio, 0.6);
  EXPECT_LT(a.rms_ratio, 1.6);
}

TEST_P(BoardPatterns, RecoversTheCameraWithSigma0NearOne) {
  const Pattern& p = GetParam();
  const render::CalibrationPlan plan = PatternPlan(p, 10);
  const std::string dir = testing::RenderSession(plan, std::string("pattern_calib_") + p.name);
  const CalibrationRun run = Calibrate(ReadCalibrationFolder(dir), CalibrateOptions{});
  const CameraSolution& s = run.solution;
  EXPECT_TRUE(run.detector_sigma);
  std::printf("%s: sigma0 %.3f, rms %.4f px, median point sigma %.4f px, %zu rejected\n", p.name, s.sigma0, run.rms_px,
              run.median_point_sigma_px, run.rejected.size());
  EXPECT_GT(s.sigma0, 0.6);
  EXPECT_LT(s.sigma0, 1.6);
  for (size_t i = 0; i < s.estimated.size(); ++i) {
    const std::string& n = s.estimated[i];
    const double err = CameraParameter(s.camera, n) - CameraParameter(plan.camera, n);
    EXPECT_LT(std::abs(err), 4.0 * s.sigma[i]) << p.name << " " << n << ": estimated " << CameraParameter(s.camera, n)
                                               << ", true " << CameraParameter(plan.camera, n) << ", sigma " << s.sigma[i];
  }
  EXPECT_LT(run.rejected.size(), 0.01 * run.observations + 1);
}

INSTANTIATE_TEST_SUITE_P(Calibrate, BoardPatterns, ::testing::ValuesIn(Patterns()),
                         [](const ::testing::TestParamInfo<Pattern>& i) { return std::string(i.param.name); });

bool HasWarning(const CalibrationRun& run, const std::string& part) {
  for (const std::string& w : run.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

TEST(BoardPatternsBadViews, AViewWithoutTheBoardIsNamedAndSkipped) {
  const Pattern p = Patterns()[0];
  const std::string dir = testing::RenderSession(PatternPlan(p, 6), "pattern_missing");
  cv::Mat blank(600, 800, CV_8U, cv::Scalar(120));
  cv::randn(blank, 120, 8);
  ASSERT_TRUE(cv::imwrite(dir + "/V02.png", blank));
  const CalibrationRun run = Calibrate(ReadCalibrationFolder(dir), CalibrateOptions{});
  EXPECT_EQ(run.views.size(), 5u);
  EXPECT_TRUE(HasWarning(run, "V02: the 9 x 6 chessboard was not found")) << (run.warnings.empty() ? "" : run.warnings[0]);
}

TEST(BoardPatternsBadViews, MisorderedPointsAreRejectedByNameAndABlurredViewIsNamed) {
  const Pattern p = Patterns()[0];
  const render::CalibrationPlan plan = PatternPlan(p, 10);
  const std::string dir = testing::RenderSession(plan, "pattern_wrong");
  // V03 moved while it was exposed: 7 px of motion blur along its rows.
  const cv::Mat v3 = cv::imread(dir + "/V03.png", cv::IMREAD_GRAYSCALE);
  cv::Mat blurred;
  cv::blur(v3, blurred, cv::Size(7, 1));
  ASSERT_TRUE(cv::imwrite(dir + "/V03.png", blurred));
  const CalibrationFolder folder = ReadCalibrationFolder(dir);
  std::vector<ImagePoints> views = DetectViews(folder);
  // In V05 two neighbouring corners carry each other's ids (a mis-ordered detection).
  ImagePoints& v5 = views[5];
  ASSERT_GT(v5.points.size(), 20u);
  std::swap(v5.uv[10], v5.uv[11]);
  const std::string a = v5.points[10], b = v5.points[11];
  const CalibrationRun run = CalibrateViews(folder, views, CalibrateOptions{});
  int named = 0;
  for (const RejectedPoint& r : run.rejected) named += r.image == "V05" && (r.point == a || r.point == b);
  EXPECT_EQ(named, 2);
  EXPECT_TRUE(HasWarning(run, "V05 " + a + ": rejected by data snooping"));
  EXPECT_TRUE(HasWarning(run, "V03: its points are")) << "the blurred view is not named";
  // The rest of the calibration stands: the camera within its sigmas.
  const CameraSolution& s = run.solution;
  for (size_t i = 0; i < s.estimated.size(); ++i) {
    const std::string& n = s.estimated[i];
    EXPECT_LT(std::abs(CameraParameter(s.camera, n) - CameraParameter(plan.camera, n)), 4.0 * s.sigma[i]) << n;
  }
}

}  // namespace
}  // namespace cib::calibrate
