// ChArUco corners (board_detection.h): OpenCV 4.6 contrib, old aruco API.
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgproc.hpp>

#include "calibrate/board_detection.h"

namespace cib::calibrate {

namespace {

class CharucoDetector : public BoardDetector {
 public:
  explicit CharucoDetector(const render::CharucoBoard& board) : board_(board.opencv()) {}

  ImagePoints Detect(const cv::Mat& grey, const std::string& image_id) const override {
    ImagePoints out;
    out.image = image_id;
    std::vector<int> ids;
    std::vector<std::vector<cv::Point2f>> corners, rejected;
    const cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
    cv::aruco::detectMarkers(grey, board_->dictionary, corners, ids, params, rejected);
    if (ids.empty()) return out;
    const cv::Ptr<cv::aruco::Board> as_board = board_.staticCast<cv::aruco::Board>();
    cv::aruco::refineDetectedMarkers(grey, as_board, corners, ids, rejected);
    std::vector<cv::Point2f> ch_corners;
    std::vector<int> ch_ids;
    // minMarkers 2: a corner is kept only when both neighbouring markers were found.
    cv::aruco::interpolateCornersCharuco(corners, ids, grey, board_, ch_corners, ch_ids, cv::noArray(), cv::noArray(), 2);
    if (ch_corners.empty()) return out;
    // The window stays well inside a square (a corner's neighbours are a square side away).
    cv::cornerSubPix(grey, ch_corners, cv::Size(4, 4), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 60, 1e-4));
    for (size_t i = 0; i < ch_ids.size(); ++i) {
      out.points.push_back(render::BoardPointId(ch_ids[i]));
      out.uv.emplace_back(ch_corners[i].x, ch_corners[i].y);
    }
    return out;
  }

 private:
  cv::Ptr<cv::aruco::CharucoBoard> board_;
};

}  // namespace

std::unique_ptr<BoardDetector> MakeCharucoDetector(const render::CharucoBoard& board) {
  return std::make_unique<CharucoDetector>(board);
}

}  // namespace cib::calibrate
