// `cib calibrate board|field DIR`: detection, data checks, initial values, the self-calibrating
// adjustment of one free block of all images in the engine (host/adjust), and the camera read out
// with its covariance. The board's corners are control points held fixed (the board geometry is
// known); the field's targets are free points with the datum from control points (the folder's
// "control" list or --control FILE; sigma 0 holds a coordinate, sigma > 0 weights it) or, with
// fewer than 3 control points or --datum inner, a free network with inner constraints over the
// targets' approximate coordinates (adjust/inner_constraints.h; the folder's "distances" give the
// scale, else the approximate coordinates hold it).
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

// Datum of the field: kAuto is kControl with at least 3 observed control points, else kInner.
enum class FieldDatum { kAuto, kControl, kInner };
// "auto", "control", "inner" -> FieldDatum; throws CalibrationError naming --datum.
FieldDatum ParseFieldDatum(const std::string& name);

struct CalibrateOptions {
  std::vector<std::string> fix;  // camera parameters held at their initial values ("k3", "p1", ...)
  FieldDatum datum = FieldDatum::kAuto;      // field only
  double inner_constraint_sigma_m = 1e-5;    // sigma of the inner-constraint pseudo-observations (m)
  // Field: start from this camera instead of the folder's nominal one (the parameters in `fix` are
  // held at its values: the plumb-line alternation holds the distortion so).
  std::optional<adjust::CameraIntrinsics> initial_camera;
  std::string control_path;      // field: control points replacing / adding to the folder's
  // Weights: each image point's own sigma where its detector measures one (chessboard, circle
  // grids: board_detection.h), floored at min_sigma_px; sigma_px for the others (ChArUco, the
  // field) and for all when detector_sigma is false (`--sigma-px`).
  double sigma_px = 0.05;        // a-priori sigma of an image point (px)
  bool detector_sigma = true;
  double min_sigma_px = 0.005;
  // With the detector's sigmas: estimate the image error they do not show (sigma0 > 1) as one
  // extra sigma added to every point's, and solve again with it (calibrate.cc SolveWeighted).
  bool extra_sigma = true;
  // Board: data snooping (adjust, thesis 6.4.2) rejects image points with gross errors by name;
  // a view with many of them is reported as wrong.
  bool snooping = true;
  double snoop_alpha = 1e-5;         // of the w-test: only gross errors (|w| > 4.4), a detector's tail is not one
  double wrong_view_fraction = 0.2;  // a view is wrong when more than this fraction (and 3) is rejected
  double blurred_view_factor = 2.5;  // a view whose median point sigma exceeds this x the median view's
  double max_abs_rho = 0.9;      // correlations above this are reported
  DataLimits limits;
};

// An image point rejected by data snooping: its residual with the final camera and pose.
struct RejectedPoint {
  std::string image, point;
  double residual_px = 0;  // |measured - reprojected|
  double sigma_px = 0;     // its a-priori sigma
};

struct CalibrationRun {
  std::string kind;
  // The datum: "board" (its corners fixed), "control" (control points) or "inner" (free network,
  // 7 inner constraints), "inner+distances" (6, the scale from the folder's distances).
  std::string datum;
  // Set by the plumb-line alternation (field_with_plumb.h): the method ("field+plumb"), one line
  // per round, and the JSON of the last plumb-line solution. Empty otherwise.
  std::string method;
  std::vector<std::string> alternation;
  nlohmann::json plumb;
  nlohmann::json field_only_sigma;  // the alternation: the field's own sigma (the distortion held exact)
  CameraSolution solution;
  std::vector<std::string> warnings;          // data warnings (dropped images, unsupported parameters)
  adjust::SolveReport solve;
  std::vector<ImagePoints> views;             // the image points used (sigma: the weights' sigma, px)
  std::vector<std::vector<cv::Point2d>> residuals;  // per view and point: measured minus reprojected (px)
  std::vector<std::vector<bool>> rejected_mask;     // per view and point: rejected by data snooping
  std::vector<RejectedPoint> rejected;              // the same as a list
  double rms_px = 0;                          // reprojection RMS (px, over the points kept: sqrt(sum |v|^2 / n))
  int observations = 0;                       // image points in the adjustment (rejected ones included)
  double sigma_px = 0;                        // the a-priori sigma of points without their own
  bool detector_sigma = false;                // some points weighted by the detector's own sigma
  double median_point_sigma_px = 0;           // median of the detector's sigmas of the points
  double sigma0_detector = 0;                 // sigma0 with the detector's sigmas alone
  double extra_sigma_px = 0;                  // the extra image error added to them (0: none needed)
  adjust::CameraIntrinsics initial;           // the initial camera
  std::optional<OpenCvCalibration> opencv;    // board: cv::calibrateCamera on the same points
  std::vector<std::string> image_ids;         // views' image ids
  std::vector<adjust::Pose<double>> poses;    // adjusted poses

  nlohmann::json ToJson() const;              // camera.json: the solution plus the run's figures
};

// Detects, checks, solves. Throws CalibrationError (bad data, with advice) or adjust::InputError.
CalibrationRun Calibrate(const CalibrationFolder& folder, const CalibrateOptions& options);
// The same on image points already detected (DetectViews): repeated solutions reuse them.
CalibrationRun CalibrateViews(const CalibrationFolder& folder, const std::vector<ImagePoints>& detected,
                              const CalibrateOptions& options);

// The image points of every photograph of the folder (board corners or field targets).
std::vector<ImagePoints> DetectViews(const CalibrationFolder& folder);

}  // namespace cib::calibrate

#endif
