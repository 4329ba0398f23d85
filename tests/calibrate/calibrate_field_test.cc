// Field calibration on a small rendered session: three stations with four rolls each, targets as
// free points with the datum from the folder's control points.
#include <gtest/gtest.h>

#include <cmath>

#include "calibrate/calibrate.h"
#include "test_session.h"

namespace cib::calibrate {
namespace {

TEST(CalibrateField, RecoversTheCameraWithinItsSigmas) {
  render::CalibrationPlan plan;
  plan.kind = render::CalibrationPlan::Kind::kField;
  plan.camera = render::DefaultCalibrationCamera(false);  // pincushion
  plan.images = 12;
  plan.seed = 5;
  const std::string dir = testing::RenderSession(plan, "field_recover");
  const CalibrationRun run = Calibrate(ReadCalibrationFolder(dir), CalibrateOptions{});
  const CameraSolution& s = run.solution;
  ASSERT_FALSE(s.estimated.empty());
  for (size_t i = 0; i < s.estimated.size(); ++i) {
    const std::string& n = s.estimated[i];
    const double err = CameraParameter(s.camera, n) - CameraParameter(plan.camera, n);
    EXPECT_LT(std::abs(err), 4.0 * s.sigma[i]) << n << ": estimated " << CameraParameter(s.camera, n) << ", true "
                                                << CameraParameter(plan.camera, n) << ", sigma " << s.sigma[i];
  }
  EXPECT_LT(run.rms_px, 0.15);
}

TEST(CalibrateField, ControlFileReplacesTheFolderControl) {
  render::CalibrationPlan plan;
  plan.kind = render::CalibrationPlan::Kind::kField;
  plan.camera = render::DefaultCalibrationCamera();
  plan.images = 8;
  const std::string dir = testing::RenderSession(plan, "field_control");
  // Two control points only: not a control datum for free blocks (the engine needs three);
  // --datum auto then adjusts a free network with inner constraints (calibrate_free_network_test).
  nlohmann::json doc = testing::ReadJson(dir + "/calibration.json");
  doc["control"] = nlohmann::json::array({doc["control"][0], doc["control"][1]});
  std::ofstream(dir + "/calibration.json") << doc.dump();
  CalibrateOptions control_datum;
  control_datum.datum = FieldDatum::kControl;
  EXPECT_THROW(Calibrate(ReadCalibrationFolder(dir), control_datum), adjust::InputError);
  EXPECT_EQ(Calibrate(ReadCalibrationFolder(dir), CalibrateOptions{}).datum, "inner");
  // A control file with the true coordinates of three more targets restores it.
  const nlohmann::json truth = testing::ReadJson(dir + "/truth.json");
  nlohmann::json control = nlohmann::json::array();
  for (const auto& p : truth["points"])
    if (p["id"] == "T02" || p["id"] == "T30" || p["id"] == "T18")
      control.push_back({{"id", p["id"]}, {"X", p["X"]}, {"Y", p["Y"]}, {"Z", p["Z"]}, {"sigma", 0.0001}});
  std::ofstream(dir + "/control.json") << nlohmann::json({{"control", control}}).dump();
  CalibrateOptions opt;
  opt.control_path = dir + "/control.json";
  const CalibrationRun run = Calibrate(ReadCalibrationFolder(dir), opt);
  EXPECT_EQ(run.datum, "control");
  EXPECT_LT(run.rms_px, 0.2);
}

}  // namespace
}  // namespace cib::calibrate
