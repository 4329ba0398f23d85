// The rendered calibration sessions: the detected points must lie on the exact truth written beside
// the frames (so the renderer's inverse distortion and the detectors agree to a fraction of a pixel).
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "calibrate/calibrate.h"
#include "test_session.h"

namespace cib::calibrate {
namespace {

using testing::ReadJson;
using testing::RenderSession;

// RMS distance (px) of the detected points from the truth, and how many were matched.
double TruthRms(const std::string& dir, int* matched, int* truth_count) {
  const nlohmann::json truth = ReadJson(dir + "/truth.json");
  std::map<std::pair<std::string, std::string>, cv::Point2d> exact;
  for (const auto& o : truth["observations"]) exact[{o["image"], o["point"]}] = {o["u"].get<double>(), o["v"].get<double>()};
  *truth_count = static_cast<int>(exact.size());
  double ss = 0;
  *matched = 0;
  for (const ImagePoints& v : DetectViews(ReadCalibrationFolder(dir))) {
    for (size_t i = 0; i < v.points.size(); ++i) {
      const auto it = exact.find({v.image, v.points[i]});
      EXPECT_NE(it, exact.end()) << v.image << " " << v.points[i] << " detected but not in the truth";
      if (it == exact.end()) continue;
      ss += (v.uv[i] - it->second).dot(v.uv[i] - it->second);
      ++*matched;
    }
  }
  return std::sqrt(ss / std::max(1, *matched));
}

TEST(CalibrationRender, BoardCornersDetectedOnTheTruth) {
  render::CalibrationPlan plan = testing::SmallBoardPlan(4);
  const std::string dir = RenderSession(plan, "render_board");
  int matched = 0, truth = 0;
  const double rms = TruthRms(dir, &matched, &truth);
  EXPECT_GT(matched, 0.8 * truth);  // nearly every corner in the frame is found
  EXPECT_LT(rms, 0.08) << matched << " corners";
}

TEST(CalibrationRender, FieldTargetsDetectedOnTheTruth) {
  render::CalibrationPlan plan;
  plan.kind = render::CalibrationPlan::Kind::kField;
  plan.camera = render::DefaultCalibrationCamera(false);
  plan.images = 2;
  const std::string dir = RenderSession(plan, "render_field");
  int matched = 0, truth = 0;
  const double rms = TruthRms(dir, &matched, &truth);
  EXPECT_GT(matched, 0.8 * truth);
  EXPECT_LT(rms, 0.08) << matched << " targets";
}

TEST(CalibrationRender, LookAtPoseLooksAtTheTarget) {
  const double c[3] = {0.3, -0.2, 1.5}, t[3] = {0, 0, 0};
  const adjust::Pose<double> pose = render::LookAtPose(c, t, 90.0);
  double o, p, k;
  adjust::OpkFromRotation(pose.cam_from_object, &o, &p, &k);
  const adjust::Pose<double> back = adjust::FreePose(o, p, k, c[0], c[1], c[2]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(back.cam_from_object.m[i][j], pose.cam_from_object.m[i][j], 1e-12);
  // The target is on the optical axis, in front of the camera.
  double pc[3];
  adjust::PointInCamera(pose, t, pc);
  EXPECT_NEAR(pc[0], 0, 1e-12);
  EXPECT_NEAR(pc[1], 0, 1e-12);
  EXPECT_LT(pc[2], 0);
}

}  // namespace
}  // namespace cib::calibrate
