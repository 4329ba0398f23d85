// OpenCV's camera model next to ours. OpenCV distorts the normalised projection (x_d = f(x_n),
// u = fx x_d + cx); the spec corrects the observation (eq. 17, 20): the two families are not the same
// functions, so a conversion is a least-squares fit over the frame. Used for the initial values of a
// board calibration (cv::calibrateCamera) and for the comparison in the benchmark.
#ifndef CIB_CALIBRATE_OPENCV_MODEL_H
#define CIB_CALIBRATE_OPENCV_MODEL_H

#include <opencv2/core.hpp>

#include <map>
#include <string>
#include <vector>

#include "adjust/camera_model.h"
#include "calibrate/calibration_folder.h"

namespace cib::calibrate {

// Our camera (all ten parameters) fitted to OpenCV's (K 3x3, dist 1x5 or more) by least squares on a
// 41 x 31 grid over the frame: the correction of each grid pixel's observation must give OpenCV's
// undistorted projection times c. rms_px (optional): RMS of the fit (px, in corrected coordinates).
adjust::CameraIntrinsics FitOurModelToOpenCv(const cv::Mat& camera_matrix, const cv::Mat& dist_coeffs, int width,
                                             int height, double* rms_px = nullptr);

// OpenCV's rational camera model (COLMAP's FULL_OPENCV: the same parameters in the same order):
// the normalised projection (x, y) = (X/Z, Y/Z) of the camera looking along +z with y down is
// distorted, x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6) + 2 p1 x y +
// p2 (r^2 + 2 x^2), y_d likewise with p1 and p2 swapped, then u = fx x_d + cx, v = fy y_d + cy
// (pixel centres at integers, as OpenCV and our pixel coordinates).
struct OpenCvCamera {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;            // px
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;    // OpenCV's order
  double k4 = 0, k5 = 0, k6 = 0;                     // the rational denominator
  double fit_rms_px = 0, fit_max_px = 0;             // of the fit to our model, over the frame
};
// Where OpenCV's model puts the normalised projection (x, y) (pixel coordinates).
void OpenCvProject(const OpenCvCamera& cam, double x, double y, double* u, double* v);

// The OpenCV camera that reproduces ours (all ten parameters): least squares over a 41 x 31 grid of
// the frame, such that every grid pixel's correction (eq. 17, 20) mapped through OpenCV's model lands
// on that pixel again; fit_rms_px and fit_max_px are measured on a denser 81 x 61 grid. Exact to
// better than 0.001 px for the distortion of a real lens; a skew b has no counterpart in OpenCV's
// model and shows in fit_max_px (about |b| times the frame's half height).
OpenCvCamera FitOpenCvToOurModel(const adjust::CameraIntrinsics& camera);

// Pose of OpenCV's (rvec, tvec) (object -> OpenCV camera: x right, y down, z forward) in the spec's
// convention (object -> camera with y up, looking along -z).
adjust::Pose<double> PoseFromOpenCv(const cv::Mat& rvec, const cv::Mat& tvec);

// cv::calibrateCamera with its standard 5-parameter model (k1, k2, p1, p2, k3; no rational model)
// on the given views of known points (object coordinates by point id).
struct OpenCvCalibration {
  cv::Mat camera_matrix, dist_coeffs;
  double rms_px = 0;                          // OpenCV's reprojection RMS (px)
  std::vector<adjust::Pose<double>> poses;    // per view, in our convention
  std::vector<cv::Mat> rvecs, tvecs;          // per view, OpenCV's
};
OpenCvCalibration CalibrateWithOpenCv(const std::vector<ImagePoints>& views,
                                      const std::map<std::string, cv::Point3d>& object, int width, int height);

// Where OpenCV's model puts a point (pixel coordinates).
cv::Point2d ProjectOpenCv(const OpenCvCalibration& cal, size_t view, const cv::Point3d& object);

}  // namespace cib::calibrate

#endif
