// `cib calibrate board|field DIR`: detection, data checks, initial values, the self-calibrating
// adjustment of one free block of all images in the engine (host/adjust), and the camera read out
// with its covariance. The board's corners are control points held fixed (the board geometry is
// known); the field's targets are free points with the datum from control points (the folder's
// "control" list or --control FILE; sigma 0 holds a coordinate, sigma > 0 weights it).
#ifndef CIB_CALIBRATE_CALIBRATE_H
#define CIB_CALIBRATE_CALIBRATE_H

#include <optional>
#include <string>
#include <vector>

#include "adjust/adjustment.h"
#include "calibrate/calibration_folder.h"
#include "calibrate/camera_solution.h"
#include "calibrate/data_check.h"
#include "calibrate/opencv_model.h"

namespace cib::calibrate {

struct CalibrateOptions {
  std::vector<std::string> fix;  // camera parameters held at their initial values ("k3", "p1", ...)
  std::string control_path;      // field: control points replacing / adding to the folder's
  double sigma_px = 0.05;        // a-priori sigma of an image point (px)
  double max_abs_rho = 0.9;      // correlations above this are reported
  DataLimits limits;
};

struct CalibrationRun {
  std::string kind;
  CameraSolution solution;
  std::vector<std::string> warnings;          // data warnings (dropped images, unsupported parameters)
  adjust::SolveReport solve;
  std::vector<ImagePoints> views;             // the image points used
  std::vector<std::vector<cv::Point2d>> residuals;  // per view and point: measured minus reprojected (px)
  double rms_px = 0;                          // reprojection RMS (px, over the points: sqrt(sum |v|^2 / n))
  int observations = 0;
  double sigma_px = 0;                        // the a-priori sigma used
  adjust::CameraIntrinsics initial;           // the initial camera
  std::optional<OpenCvCalibration> opencv;    // board: cv::calibrateCamera on the same points
  std::vector<std::string> image_ids;         // views' image ids
  std::vector<adjust::Pose<double>> poses;    // adjusted poses

  nlohmann::json ToJson() const;              // camera.json: the solution plus the run's figures
};

// Detects, checks, solves. Throws CalibrationError (bad data, with advice) or adjust::InputError.
CalibrationRun Calibrate(const CalibrationFolder& folder, const CalibrateOptions& options);

// The image points of every photograph of the folder (board corners or field targets).
std::vector<ImagePoints> DetectViews(const CalibrationFolder& folder);

}  // namespace cib::calibrate

#endif
