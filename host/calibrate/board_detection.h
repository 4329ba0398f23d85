// The points of a calibration board (render/calibration_board.h) in one photograph, one detector
// per pattern behind one interface. A detector returns the points it found with their board ids
// ("B017") and pixel coordinates; a view where the board is not found has no points (the caller
// names it and skips it: data_check.h).
//   charuco  markers by cv::aruco::detectMarkers (refined against the board), chessboard corners by
//            interpolateCornersCharuco (a corner needs both neighbouring markers), then cornerSubPix
//            with a tight criterion (charuco_detection.cc); no sigma of its own
//   chessboard  the whole grid by findChessboardCornersSB (findChessboardCorners as the fallback),
//            put into the board's order, every corner measured by the least-squares corner fit with
//            its sigma (corner_fit.h; chessboard_detection.cc)
//   circles, asymmetric_circles  the grid by findCirclesGrid, put into the board's order, every
//            centre measured by the ellipse fit of measure/circle_fit.h with its sigma
//            (circle_grid_detection.cc)
// Where the points are measured with a sigma, `cib calibrate` weights them by it (calibrate.h).
#ifndef CIB_CALIBRATE_BOARD_DETECTION_H
#define CIB_CALIBRATE_BOARD_DETECTION_H

#include <opencv2/core.hpp>

#include <memory>
#include <string>

#include "calibrate/calibration_folder.h"
#include "render/calibration_board.h"

namespace cib::calibrate {

class BoardDetector {
 public:
  virtual ~BoardDetector() = default;
  virtual ImagePoints Detect(const cv::Mat& grey, const std::string& image_id) const = 0;
};

// The detector of the board's pattern (the board must outlive it).
std::unique_ptr<BoardDetector> MakeBoardDetector(const render::CalibrationBoard& board);

// The detectors of the patterns (board_detection.cc dispatches to them).
std::unique_ptr<BoardDetector> MakeCharucoDetector(const render::CharucoBoard& board);
std::unique_ptr<BoardDetector> MakeChessboardDetector(const render::Chessboard& board);
std::unique_ptr<BoardDetector> MakeCircleGridDetector(const render::CircleGrid& board);

}  // namespace cib::calibrate

#endif
