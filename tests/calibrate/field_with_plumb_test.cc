// The field calibration alternated with plumb lines (thesis 5.4, calibrate/field_with_plumb.h) on
// rendered sessions of one camera: the alternation converges, the report lists its rounds, and the
// final camera (c, cx, cy, a, b from the field, the distortion from the lines) is within 3 sigma of
// the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "calibrate/calibration_report.h"
#include "calibrate/field_with_plumb.h"
#include "calibrate/plumb/plumb_render.h"
#include "test_session.h"

namespace cib::calibrate {
namespace {

TEST(FieldWithPlumb, AlternationConvergesToTheTruth) {
  render::CalibrationPlan plan;
  plan.kind = render::CalibrationPlan::Kind::kField;
  plan.camera = render::DefaultCalibrationCamera();
  plan.camera.k3 = 0;  // the lines solve k1, k2, p1, p2 (the thesis's choice); k3 stays at the field's value
  plan.images = 12;
  plan.seed = 11;
  const CalibrationFolder folder = ReadCalibrationFolder(testing::RenderSession(plan, "field_plumb"));
  const std::string plumb_dir = (std::filesystem::path(::testing::TempDir()) / ("cib_calib_field_plumb_lines_" + std::to_string(getpid()))).string();
  std::filesystem::remove_all(plumb_dir);
  plumb::PlumbRenderOptions lines;
  lines.rolls_deg = {0.0, 90.0, 180.0, 270.0};
  plumb::RenderPlumbSession(plan.camera, lines, plumb_dir);

  FieldPlumbOptions opt;
  opt.field.fix = {"k3"};
  const CalibrationRun run = CalibrateFieldWithPlumbLines(folder, plumb_dir, opt);
  EXPECT_EQ(run.method, "field+plumb");
  ASSERT_GE(run.alternation.size(), 4u);  // round 0 (the field alone), at least two rounds, the sigma line
  EXPECT_NE(run.alternation[1].find("round 1"), std::string::npos);
  EXPECT_NE(run.alternation[run.alternation.size() - 2].find("largest change"), std::string::npos);
  const std::string report = CalibrationReportText(run);
  EXPECT_NE(report.find("plumb-line alternation: round 1"), std::string::npos) << report;
  EXPECT_NE(report.find("(plumb lines)"), std::string::npos) << report;
  const nlohmann::json j = run.ToJson();
  EXPECT_EQ(j["method"], "field+plumb");
  ASSERT_TRUE(j["plumb"].contains("sigma"));

  // c, cx, cy, a, b: the field's estimate, its sigma with the lines' distortion error propagated
  // (the field's own, with the distortion held exact, is smaller: cx and cy follow p1, p2).
  ASSERT_TRUE(j.contains("sigma_field_only"));
  EXPECT_GT(j["sigma"]["cx"].get<double>(), j["sigma_field_only"]["cx"].get<double>());
  const CameraSolution& s = run.solution;
  ASSERT_EQ(s.estimated, (std::vector<std::string>{"c", "cx", "cy", "a", "b"}));
  for (size_t i = 0; i < s.estimated.size(); ++i) {
    const std::string& n = s.estimated[i];
    const double err = CameraParameter(s.camera, n) - CameraParameter(plan.camera, n);
    EXPECT_LT(std::abs(err), 3.0 * s.sigma[i]) << n << ": " << CameraParameter(s.camera, n) << ", true "
                                               << CameraParameter(plan.camera, n) << ", sigma " << s.sigma[i];
  }
  // The distortion: the plumb lines' estimate and sigma (with the field's principal point error propagated).
  ASSERT_TRUE(j["plumb"].contains("sigma_lines_only"));
  for (const char* n : {"k1", "k2", "p1", "p2"}) {
    const double sigma = j["plumb"]["sigma"][n].get<double>();
    const double err = CameraParameter(s.camera, n) - CameraParameter(plan.camera, n);
    EXPECT_LT(std::abs(err), 3.0 * sigma) << n << ": " << CameraParameter(s.camera, n) << ", true "
                                          << CameraParameter(plan.camera, n) << ", sigma " << sigma;
  }
}

TEST(FieldWithPlumb, LinesOfAnotherCameraAreRefused) {
  render::CalibrationPlan plan;
  plan.kind = render::CalibrationPlan::Kind::kField;
  plan.camera = render::DefaultCalibrationCamera();
  plan.images = 4;
  const CalibrationFolder folder = ReadCalibrationFolder(testing::RenderSession(plan, "field_plumb_other"));
  const std::string plumb_dir = (std::filesystem::path(::testing::TempDir()) / ("cib_plumb_lines_other_camera_" + std::to_string(getpid()))).string();
  std::filesystem::remove_all(plumb_dir);
  adjust::CameraIntrinsics other = plan.camera;
  other.width = 640, other.height = 480, other.cx = 320, other.cy = 240;
  plumb::RenderPlumbSession(other, plumb::PlumbRenderOptions{}, plumb_dir);
  try {
    CalibrateFieldWithPlumbLines(folder, plumb_dir, FieldPlumbOptions{});
    FAIL() << "expected CalibrationError";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("same camera"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cib::calibrate
