// `cib calibrate board` on real photographs: OpenCV's own chessboard sample (Debian opencv-doc,
// left01..14.jpg, 9 x 6 inner corners, 640 x 480 JPEG; installed by tools/setup-debian.sh and used
// where the package puts them). Side by side with OpenCV's own calibration of the same photographs
// (docs/benchmarks.md has the whole table, tools/bench/calibrate/opencv_samples.sh).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "calibrate/calibrate.h"
#include "calibrate/opencv_model.h"

namespace cib::calibrate {
namespace {

const char* kData = "/usr/share/doc/opencv-doc/examples/data";

std::string LeftFolder() {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / ("cib_opencv_left_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  nlohmann::json doc = {{"format", "cib-calibration/1"},
                        {"kind", "board"},
                        {"camera", {{"width", 640}, {"height", 480}, {"c", 540}}},
                        {"board", {{"pattern", "chessboard"}, {"inner_corners", {9, 6}}, {"square", 0.025}}},
                        {"images", nlohmann::json::array()}};
  for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
    char id[16];
    std::snprintf(id, sizeof id, "left%02d", i);
    doc["images"].push_back({{"id", id}, {"file", std::string(kData) + "/" + id + ".jpg"}});
  }
  std::ofstream(dir / "calibration.json") << doc.dump(1);
  return dir.string();
}

TEST(RealPhotographs, OpenCvChessboardSampleCalibratesBetterThanOpenCvItself) {
  if (!std::filesystem::exists(std::string(kData) + "/left01.jpg"))
    GTEST_SKIP() << kData << "/left01.jpg missing: the Debian package opencv-doc is not installed (tools/setup-debian.sh)";
  const CalibrationFolder folder = ReadCalibrationFolder(LeftFolder());
  const CalibrationRun ours = Calibrate(folder, CalibrateOptions{});
  const OpenCvChessboardRun cv = CalibrateChessboardWithOpenCv(folder, 9, 6, 0.025);
  EXPECT_EQ(ours.views.size(), 13u);
  EXPECT_EQ(cv.images.size(), 13u);
  EXPECT_LE(ours.rejected.size(), 2u);
  // Reprojection RMS at most OpenCV's: its own pipeline (0.41 px) and calibrateCamera on our points.
  EXPECT_LT(ours.rms_px, cv.calibration.rms_px);
  ASSERT_TRUE(ours.opencv.has_value());
  EXPECT_LE(ours.rms_px, ours.opencv->rms_px);
  // The pixels alone promise more than real photographs keep (sigma0 ~8 with the detector's sigmas):
  // the extra image error (~0.11 px) is estimated, and sigma0 is 1 with it.
  EXPECT_GT(ours.sigma0_detector, 3.0);
  EXPECT_GT(ours.extra_sigma_px, 0.05);
  EXPECT_LT(ours.extra_sigma_px, 0.2);
  EXPECT_NEAR(ours.solution.sigma0, 1.0, 0.05);
  // The principal point and c agree with OpenCV's within 3 sigma of the two combined (its own
  // sigma from calibrateCamera, ours from the adjustment; c against OpenCV's fy, cy against its cy:
  // our y axis points up, cy is a row in both).
  const cv::Mat& k = cv.calibration.camera_matrix;
  const CameraSolution& s = ours.solution;
  auto sigma_of = [&](const std::string& n) {
    const auto it = std::find(s.estimated.begin(), s.estimated.end(), n);
    return s.sigma[it - s.estimated.begin()];
  };
  const std::pair<std::string, int> pairs[] = {{"c", 1}, {"cx", 2}, {"cy", 3}};
  const double theirs[] = {k.at<double>(1, 1), k.at<double>(0, 2), k.at<double>(1, 2)};
  for (int i = 0; i < 3; ++i) {
    const double combined = std::hypot(sigma_of(pairs[i].first), cv.sigma_intrinsics.at<double>(pairs[i].second));
    EXPECT_LT(std::abs(CameraParameter(s.camera, pairs[i].first) - theirs[i]), 3.0 * combined) << pairs[i].first;
  }
}

}  // namespace
}  // namespace cib::calibrate
