// OpenCV's camera model converted into ours: poses and the least-squares fit of our correction model.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <random>

#include "calibrate/opencv_model.h"

namespace cib::calibrate {
namespace {

TEST(OpenCvModel, PoseConversionProjectsTheSame) {
  const cv::Mat rvec = (cv::Mat_<double>(3, 1) << 0.2, -0.3, 1.1), tvec = (cv::Mat_<double>(3, 1) << 0.05, -0.02, 0.6);
  const cv::Mat k = (cv::Mat_<double>(3, 3) << 900, 0, 400, 0, 900, 300, 0, 0, 1);
  adjust::CameraIntrinsics cam;
  cam.width = 800, cam.height = 600, cam.c = 900, cam.cx = 400, cam.cy = 300;
  const adjust::Pose<double> pose = PoseFromOpenCv(rvec, tvec);
  const std::vector<cv::Point3d> pts = {{0, 0, 0}, {0.1, 0.05, 0}, {-0.08, 0.1, 0.02}};
  std::vector<cv::Point2d> cvp;
  cv::projectPoints(pts, rvec, tvec, k, cv::noArray(), cvp);
  for (size_t i = 0; i < pts.size(); ++i) {
    const double xyz[3] = {pts[i].x, pts[i].y, pts[i].z};
    double u, v;
    ASSERT_TRUE(adjust::ProjectToPixel(cam, pose, xyz, &u, &v));
    EXPECT_NEAR(u, cvp[i].x, 1e-9);
    EXPECT_NEAR(v, cvp[i].y, 1e-9);
  }
}

TEST(OpenCvModel, FittedCorrectionReproducesOpenCvOverTheFrame) {
  const cv::Mat k = (cv::Mat_<double>(3, 3) << 880, 0, 403.7, 0, 878.5, 296.2, 0, 0, 1);
  const cv::Mat dist = (cv::Mat_<double>(1, 5) << -0.06, 0.02, 0.0011, -0.0007, -0.004);
  double rms = 0;
  const adjust::CameraIntrinsics cam = FitOurModelToOpenCv(k, dist, 800, 600, &rms);
  EXPECT_LT(rms, 0.05);
  // The affinity carries fx / fy; the barrel of OpenCV (k1 < 0 distorts inward) is a positive correction.
  EXPECT_NEAR(cam.a, 880.0 / 878.5, 2e-4);
  EXPECT_GT(cam.k1, 0);
  // Projections of points spread over the frame agree (our inverse correction vs OpenCV's distortion).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-0.42, 0.42), uy(-0.3, 0.3);
  const cv::Mat rvec = cv::Mat::zeros(3, 1, CV_64F), tvec = cv::Mat::zeros(3, 1, CV_64F);
  double worst = 0;
  for (int i = 0; i < 200; ++i) {
    const cv::Point3d p(ux(rng), uy(rng), 1.0);  // OpenCV camera frame
    std::vector<cv::Point2d> cvp;
    cv::projectPoints(std::vector<cv::Point3d>{p}, rvec, tvec, k, dist, cvp);
    // Our camera frame: y up, looking along -z.
    adjust::Pose<double> pose = PoseFromOpenCv(rvec, tvec);
    const double xyz[3] = {p.x, p.y, p.z};
    double u, v;
    ASSERT_TRUE(adjust::ProjectToPixel(cam, pose, xyz, &u, &v));
    worst = std::max(worst, std::hypot(u - cvp[0].x, v - cvp[0].y));
  }
  EXPECT_LT(worst, 0.1);
}

}  // namespace
}  // namespace cib::calibrate
