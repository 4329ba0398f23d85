#include "calibrate/board_detection.h"

#include <opencv2/imgproc.hpp>

#include "render/calibration_scenes.h"

namespace cib::calibrate {

ImagePoints DetectBoardCorners(const cv::Mat& grey, const cv::Ptr<cv::aruco::CharucoBoard>& board,
                               const std::string& image_id) {
  ImagePoints out;
  out.image = image_id;
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners, rejected;
  const cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  cv::aruco::detectMarkers(grey, board->dictionary, corners, ids, params, rejected);
  if (ids.empty()) return out;
  const cv::Ptr<cv::aruco::Board> as_board = board.staticCast<cv::aruco::Board>();
  cv::aruco::refineDetectedMarkers(grey, as_board, corners, ids, rejected);
  std::vector<cv::Point2f> ch_corners;
  std::vector<int> ch_ids;
  // minMarkers 2: a corner is kept only when both neighbouring markers were found.
  cv::aruco::interpolateCornersCharuco(corners, ids, grey, board, ch_corners, ch_ids, cv::noArray(), cv::noArray(), 2);
  if (ch_corners.empty()) return out;
  // The window stays well inside a square (a corner's neighbours are a square side away).
  cv::cornerSubPix(grey, ch_corners, cv::Size(4, 4), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 60, 1e-4));
  for (size_t i = 0; i < ch_ids.size(); ++i) {
    out.points.push_back(render::BoardCornerId(ch_ids[i]));
    out.uv.emplace_back(ch_corners[i].x, ch_corners[i].y);
  }
  return out;
}

}  // namespace cib::calibrate
