// ChArUco corners in one photograph (OpenCV 4.6 contrib, old aruco API): markers by
// cv::aruco::detectMarkers (refined against the board), chessboard corners by
// interpolateCornersCharuco, then cornerSubPix with a tight criterion. Point ids "B017"
// (render/calibration_scenes.h).
#ifndef CIB_CALIBRATE_BOARD_DETECTION_H
#define CIB_CALIBRATE_BOARD_DETECTION_H

#include <opencv2/aruco/charuco.hpp>

#include "calibrate/calibration_folder.h"

namespace cib::calibrate {

ImagePoints DetectBoardCorners(const cv::Mat& grey, const cv::Ptr<cv::aruco::CharucoBoard>& board,
                               const std::string& image_id);

}  // namespace cib::calibrate

#endif
