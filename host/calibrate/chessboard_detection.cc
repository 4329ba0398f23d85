// Plain chessboard (board_detection.h): the whole grid found by OpenCV, put into the board's own
// order, every corner then measured by the least-squares corner fit (corner_fit.h) with its sigma.
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "calibrate/board_detection.h"
#include "calibrate/corner_fit.h"

namespace cib::calibrate {

namespace {

// Mean grey of the quadrilateral of four grid points (the square they enclose).
double SquareGrey(const cv::Mat& grey, const std::vector<cv::Point2f>& quad) {
  cv::Mat mask = cv::Mat::zeros(grey.size(), CV_8U);
  std::vector<cv::Point> poly;
  const cv::Point2f mid = 0.25f * (quad[0] + quad[1] + quad[2] + quad[3]);
  for (const cv::Point2f& p : quad) poly.emplace_back(cv::Point(cvRound(mid.x + 0.6f * (p.x - mid.x)), cvRound(mid.y + 0.6f * (p.y - mid.y))));
  cv::fillConvexPoly(mask, poly, cv::Scalar(255));
  return cv::mean(grey, mask)[0];
}

class ChessboardDetector : public BoardDetector {
 public:
  explicit ChessboardDetector(const render::Chessboard& board) : d_(board.design()) {}

  ImagePoints Detect(const cv::Mat& grey, const std::string& image_id) const override {
    ImagePoints out;
    out.image = image_id;
    const int nx = d_.corners_x, ny = d_.corners_y;
    std::vector<cv::Point2f> c;
    const cv::Size size(nx, ny);
    bool found = cv::findChessboardCornersSB(grey, size, c, cv::CALIB_CB_NORMALIZE_IMAGE);
    if (!found) {
      // The fast check first: without it the search takes ~45 s on a frame without a board.
      found = cv::findChessboardCorners(grey, size, c,
                                        cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
      if (found)
        cv::cornerSubPix(grey, c, cv::Size(5, 5), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 1e-3));
    }
    if (!found || static_cast<int>(c.size()) != nx * ny) {
      out.failure = "the " + std::to_string(nx) + " x " + std::to_string(ny) +
                    " chessboard was not found (all of it must be in the frame, sharp, with its white border)";
      return out;
    }
    ToBoardOrder(grey, &c);
    auto at = [&](int i, int j) { return cv::Point2d(c[static_cast<size_t>(i * nx + j)]); };
    for (int i = 0; i < ny; ++i) {
      for (int j = 0; j < nx; ++j) {
        // The edge directions from the neighbours along the row and the column; the window stays
        // inside the four squares around the corner (0.4 of the shortest neighbour distance).
        const cv::Point2d row = at(i, std::min(j + 1, nx - 1)) - at(i, std::max(j - 1, 0));
        const cv::Point2d col = at(std::min(i + 1, ny - 1), j) - at(std::max(i - 1, 0), j);
        double spacing = 1e30;
        for (const auto& [di, dj] : {std::pair{0, 1}, {0, -1}, {1, 0}, {-1, 0}}) {
          const int ii = i + di, jj = j + dj;
          if (ii >= 0 && ii < ny && jj >= 0 && jj < nx) spacing = std::min(spacing, cv::norm(at(ii, jj) - at(i, j)));
        }
        CornerFitOptions o;
        o.radius_px = std::clamp(0.4 * spacing, 3.0, 12.0);
        o.max_shift_px = std::max(1.0, 0.15 * spacing);
        const CornerFit f = FitCorner(grey, at(i, j), {row.x, row.y}, {col.x, col.y}, o);
        const std::string id = render::BoardPointId(i * nx + j);
        if (!f.ok) {
          out.notes.push_back(id + ": " + f.why);
          continue;
        }
        out.points.push_back(id);
        out.uv.push_back(f.uv);
        out.sigma.push_back(std::sqrt(0.5 * (f.sigma_u * f.sigma_u + f.sigma_v * f.sigma_v)));
      }
    }
    return out;
  }

 private:
  // OpenCV returns the grid row by row from any of its corners. The board's order: seen from the
  // front the rows run to the right of the columns (no mirror), and the square enclosed by points 0,
  // 1, nx, nx + 1 is black (decidable when nx + ny is odd; otherwise the board looks the same turned
  // by 180 deg, and either order is a rigid turn of the same points).
  void ToBoardOrder(const cv::Mat& grey, std::vector<cv::Point2f>* c) const {
    const int nx = d_.corners_x, ny = d_.corners_y;
    auto p = [&](int i, int j) { return (*c)[static_cast<size_t>(i * nx + j)]; };
    const cv::Point2f a = p(0, 1) - p(0, 0), b = p(1, 0) - p(0, 0);
    if (a.x * b.y - a.y * b.x < 0) {  // mirrored: reverse each row
      for (int i = 0; i < ny; ++i) std::reverse(c->begin() + i * nx, c->begin() + (i + 1) * nx);
    }
    if ((nx + ny) % 2 == 1) {
      const double first = SquareGrey(grey, {p(0, 0), p(0, 1), p(1, 1), p(1, 0)});
      const double next = SquareGrey(grey, {p(0, 1), p(0, 2), p(1, 2), p(1, 1)});
      if (first > next) std::reverse(c->begin(), c->end());  // turned by 180 deg
    }
  }

  render::ChessboardDesign d_;
};

}  // namespace

std::unique_ptr<BoardDetector> MakeChessboardDetector(const render::Chessboard& board) {
  return std::make_unique<ChessboardDetector>(board);
}

}  // namespace cib::calibrate
