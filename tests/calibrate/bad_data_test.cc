// Bad calibration data gives a message that says what to photograph differently.
#include <gtest/gtest.h>

#include "calibrate/calibrate.h"
#include "test_session.h"

namespace cib::calibrate {
namespace {

// The CalibrationError message of calibrating the folder ("" if it did not throw one).
std::string Failure(const std::string& dir) {
  try {
    Calibrate(ReadCalibrationFolder(dir), CalibrateOptions{});
  } catch (const CalibrationError& e) {
    return e.what();
  }
  return "";
}

TEST(BadCalibrationData, TooFewPoses) {
  const std::string msg = Failure(testing::RenderSession(testing::SmallBoardPlan(3), "bad_few"));
  EXPECT_NE(msg.find("too few photographs"), std::string::npos) << msg;
  EXPECT_NE(msg.find("at least 6 poses"), std::string::npos) << msg;
}

TEST(BadCalibrationData, AllImagesParallelToTheBoard) {
  render::CalibrationPlan plan = testing::SmallBoardPlan(5);
  plan.max_tilt_deg = 0;
  const std::string msg = Failure(testing::RenderSession(plan, "bad_parallel"));
  EXPECT_NE(msg.find("parallel"), std::string::npos) << msg;
  EXPECT_NE(msg.find("tilted"), std::string::npos) << msg;
}

TEST(BadCalibrationData, NoRolls) {
  render::CalibrationPlan plan = testing::SmallBoardPlan(5);
  plan.rolls = false;
  const std::string msg = Failure(testing::RenderSession(plan, "bad_rolls"));
  EXPECT_NE(msg.find("no rolls"), std::string::npos) << msg;
  EXPECT_NE(msg.find("turned 90 deg"), std::string::npos) << msg;
}

TEST(BadCalibrationData, FieldWithoutRolls) {
  render::CalibrationPlan plan;
  plan.kind = render::CalibrationPlan::Kind::kField;
  plan.camera = render::DefaultCalibrationCamera();
  plan.images = 5;
  plan.rolls = false;
  const std::string msg = Failure(testing::RenderSession(plan, "bad_field_rolls"));
  EXPECT_NE(msg.find("no rolls"), std::string::npos) << msg;
}

TEST(BadCalibrationData, TooFewCornersPerImage) {
  render::CalibrationPlan plan = testing::SmallBoardPlan(4);
  plan.blur_px = 7.0;  // out of focus: the markers cannot be read
  const std::string msg = Failure(testing::RenderSession(plan, "bad_corners"));
  EXPECT_NE(msg.find("too few corners per image"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sharp"), std::string::npos) << msg;
}

}  // namespace
}  // namespace cib::calibrate
