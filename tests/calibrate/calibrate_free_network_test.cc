// Field calibration as a free network: no control points, the datum by inner constraints over the
// targets' approximate coordinates (adjust/inner_constraints.h). The camera is recovered within 3
// sigma of the truth and equals the control-point solution's within a fraction of sigma; its sigma
// does not depend on the weight of the conditions; a distance gives the scale instead.
#include <gtest/gtest.h>

#include <cmath>

#include "calibrate/calibrate.h"
#include "test_session.h"

namespace cib::calibrate {
namespace {

struct Session {
  render::CalibrationPlan plan;
  CalibrationFolder folder;
  std::vector<ImagePoints> views;
};

const Session& FieldSession() {
  static const Session s = [] {
    Session s;
    s.plan.kind = render::CalibrationPlan::Kind::kField;
    s.plan.camera = render::DefaultCalibrationCamera(false);  // pincushion
    s.plan.images = 12;
    s.plan.seed = 5;
    s.folder = ReadCalibrationFolder(testing::RenderSession(s.plan, "free_network"));
    s.views = DetectViews(s.folder);
    return s;
  }();
  return s;
}

double Sigma(const CameraSolution& s, const std::string& name) {
  for (size_t i = 0; i < s.estimated.size(); ++i)
    if (s.estimated[i] == name) return s.sigma[i];
  return 0;
}

TEST(CalibrateFreeNetwork, WithoutControlTheCameraIsTheControlSolutionsAndTheTruth) {
  const Session& s = FieldSession();
  CalibrateOptions control;
  control.datum = FieldDatum::kControl;
  const CalibrationRun with_control = CalibrateViews(s.folder, s.views, control);
  EXPECT_EQ(with_control.datum, "control");
  CalibrationFolder no_control = s.folder;
  no_control.doc.erase("control");  // no control at all: --datum auto chooses the inner constraints
  const CalibrationRun inner = CalibrateViews(no_control, s.views, CalibrateOptions{});
  EXPECT_EQ(inner.datum, "inner");
  EXPECT_EQ(inner.ToJson()["datum"], "inner");
  const CameraSolution& a = inner.solution;
  const CameraSolution& b = with_control.solution;
  ASSERT_EQ(a.estimated.size(), 10u);
  ASSERT_EQ(a.estimated, b.estimated);
  for (size_t i = 0; i < a.estimated.size(); ++i) {
    const std::string& n = a.estimated[i];
    const double est = CameraParameter(a.camera, n), truth = CameraParameter(s.plan.camera, n);
    EXPECT_LT(std::abs(est - truth), 3.0 * a.sigma[i]) << n << ": " << est << ", true " << truth << ", sigma " << a.sigma[i];
    // The 5 control points (0.1 mm) are more than a datum: they add shape information, which moves
    // the camera by a fraction of its sigma and can only shrink its sigma (a minimal datum would
    // change nothing: AScaleBarGivesTheScale, tests/adjust/inner_constraints_test.cc).
    EXPECT_LT(std::abs(est - CameraParameter(b.camera, n)), 0.75 * a.sigma[i])
        << n << ": inner " << est << ", control " << CameraParameter(b.camera, n) << ", sigma " << a.sigma[i];
    EXPECT_GT(a.sigma[i] / b.sigma[i], 0.95) << n;
    EXPECT_LT(a.sigma[i] / b.sigma[i], 1.2) << n;
  }
  EXPECT_LT(inner.rms_px, 0.15);
  EXPECT_NEAR(inner.solution.sigma0, with_control.solution.sigma0, 0.05 * with_control.solution.sigma0);
  // --datum inner with the control points in the folder: they are approximations only.
  CalibrateOptions forced;
  forced.datum = FieldDatum::kInner;
  const CalibrationRun inner_forced = CalibrateViews(s.folder, s.views, forced);
  EXPECT_EQ(inner_forced.datum, "inner");
  for (const std::string& n : a.estimated)
    EXPECT_LT(std::abs(CameraParameter(inner_forced.solution.camera, n) - CameraParameter(a.camera, n)), 0.05 * Sigma(a, n))
        << n;
}

TEST(CalibrateFreeNetwork, CameraSigmaDoesNotDependOnTheConstraintWeight) {
  const Session& s = FieldSession();
  CalibrateOptions stiff, soft;
  stiff.datum = soft.datum = FieldDatum::kInner;
  stiff.inner_constraint_sigma_m = 1e-5;  // the default
  soft.inner_constraint_sigma_m = 1e-3;
  const CameraSolution a = CalibrateViews(s.folder, s.views, stiff).solution;
  const CameraSolution b = CalibrateViews(s.folder, s.views, soft).solution;
  for (size_t i = 0; i < a.estimated.size(); ++i) {
    const std::string& n = a.estimated[i];
    EXPECT_NEAR(a.sigma[i] / b.sigma[i], 1.0, 1e-3) << n;
    EXPECT_LT(std::abs(CameraParameter(a.camera, n) - CameraParameter(b.camera, n)), 1e-2 * a.sigma[i]) << n;
  }
}

TEST(CalibrateFreeNetwork, AScaleBarGivesTheScale) {
  const Session& s = FieldSession();
  CalibrationFolder bar = s.folder;
  bar.doc.erase("control");
  // T00 and T34 (the wall's opposite corners) at their true distance.
  const nlohmann::json truth = testing::ReadJson(s.folder.dir + "/truth.json");
  double a[3] = {0, 0, 0}, b[3] = {0, 0, 0};
  for (const auto& p : truth["points"])
    for (int c = 0; c < 3; ++c) {
      const char* key = c == 0 ? "X" : (c == 1 ? "Y" : "Z");
      if (p["id"] == "T00") a[c] = p[key].get<double>();
      if (p["id"] == "T34") b[c] = p[key].get<double>();
    }
  const double d = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
  bar.doc["distances"] = nlohmann::json::array({{{"from", "T00"}, {"to", "T34"}, {"d", d}}});
  const CalibrationRun with_bar = CalibrateViews(bar, s.views, CalibrateOptions{});
  EXPECT_EQ(with_bar.datum, "inner+distances");
  CalibrationFolder no_control = s.folder;
  no_control.doc.erase("control");
  const CalibrationRun inner = CalibrateViews(no_control, s.views, CalibrateOptions{});
  for (size_t i = 0; i < inner.solution.estimated.size(); ++i) {
    const std::string& n = inner.solution.estimated[i];
    EXPECT_LT(std::abs(CameraParameter(with_bar.solution.camera, n) - CameraParameter(inner.solution.camera, n)),
              0.01 * inner.solution.sigma[i])
        << n;
  }
  // A distance naming a target that is not there.
  bar.doc["distances"][0]["to"] = "T99";
  try {
    CalibrateViews(bar, s.views, CalibrateOptions{});
    FAIL() << "expected CalibrationError";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("distances[0]: T99"), std::string::npos) << e.what();
  }
}

TEST(CalibrateFreeNetwork, MissingApproximateCoordinatesAreNamed) {
  const Session& s = FieldSession();
  CalibrationFolder f = s.folder;
  f.doc.erase("control");
  f.doc["targets"][3].erase("X");
  try {
    CalibrateViews(f, s.views, CalibrateOptions{});
    FAIL() << "expected CalibrationError";
  } catch (const CalibrationError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("targets[3].X"), std::string::npos) << m;
    EXPECT_NE(m.find("approximate coordinates"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace cib::calibrate
