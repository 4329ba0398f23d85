// A calibration session folder as `cib render --calibration` writes it and a user assembles it
// (docs/calibration.md): calibration.json ("cib-calibration/1": kind, nominal camera, image list,
// board design or field targets and control) and the frames. Also the error every step of
// `cib calibrate` throws for bad data: its message says what to photograph differently.
#ifndef CIB_CALIBRATE_CALIBRATION_FOLDER_H
#define CIB_CALIBRATE_CALIBRATION_FOLDER_H

#include <opencv2/core.hpp>

#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>
#include <vector>

#include "adjust/camera_model.h"

namespace cib::calibrate {

// Bad calibration data or input: one line naming what is wrong and what to do about it.
class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// The adjustment ran but did not converge (exit status 1 of `cib calibrate`).
class NotConvergedError : public CalibrationError {
 public:
  using CalibrationError::CalibrationError;
};

// The image points measured in one photograph.
struct ImagePoints {
  std::string image;                // image id
  std::vector<std::string> points;  // point ids (board corners "B017", field targets "T05")
  std::vector<cv::Point2d> uv;      // pixel coordinates
  std::vector<double> sigma;        // the detector's own sigma of each point (px); empty if it gives none
  std::string failure;              // why the detector found nothing ("the 9 x 6 chessboard was not found ...")
  std::vector<std::string> notes;   // points found but not measured, with the reason ("B017: too little contrast")
};

// Approximate or control coordinates of a point (m).
struct KnownPoint {
  std::string id;
  double xyz[3] = {0, 0, 0};
  double sigma_m = -1;  // < 0: approximate (initial value only); >= 0: control with this sigma (0 = fixed)
};

struct CalibrationFolder {
  std::string dir;
  std::string kind;                          // "board" or "field"
  adjust::CameraIntrinsics nominal;          // width, height and a nominal c (cx, cy at the centre)
  std::vector<std::string> images, files;    // ids and file paths
  nlohmann::json doc;                        // calibration.json as read
};

// Throws CalibrationError naming the file and the field.
CalibrationFolder ReadCalibrationFolder(const std::string& dir);
// Reads a frame as 8-bit grey; throws CalibrationError if it cannot be read.
cv::Mat ReadFrame(const CalibrationFolder& folder, size_t image);
// Points with coordinates (the field's "targets" and "control" lists, a control file): a point
// with a "sigma" is a control point, one without an approximation (initial value only).
std::vector<KnownPoint> ReadKnownPoints(const nlohmann::json& list, const std::string& what);
// A control file: a list of points, or {"control": [...]} or {"points": [...]} (a cib-project/1 works).
std::vector<KnownPoint> ReadControlFile(const std::string& path);

}  // namespace cib::calibrate

#endif
