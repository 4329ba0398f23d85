// Symmetric and asymmetric circle grids (board_detection.h): the grid found and ordered by OpenCV's
// findCirclesGrid (blob centres), put into the board's own order, every centre then measured by the
// ellipse fit of the station's targets (measure/circle_fit.h: edge points on radial profiles, the
// perspective bias of the ellipse centre removed, its sigma from the edge residuals).
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>

#include <algorithm>
#include <cmath>

#include "calibrate/board_detection.h"
#include "measure/circle_fit.h"

namespace cib::calibrate {

namespace {

constexpr double kEdgeFloorPx = 0.007;

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Pixels per metre of the homography at board point (x, y): the square root of its local area scale.
double LocalScale(const cv::Matx33d& h, double x, double y) {
  const double w = h(2, 0) * x + h(2, 1) * y + h(2, 2);
  const double u = (h(0, 0) * x + h(0, 1) * y + h(0, 2)) / w, v = (h(1, 0) * x + h(1, 1) * y + h(1, 2)) / w;
  const double ux = (h(0, 0) - u * h(2, 0)) / w, uy = (h(0, 1) - u * h(2, 1)) / w;
  const double vx = (h(1, 0) - v * h(2, 0)) / w, vy = (h(1, 1) - v * h(2, 1)) / w;
  return std::sqrt(std::abs(ux * vy - uy * vx));
}

class CircleGridDetector : public BoardDetector {
 public:
  explicit CircleGridDetector(const render::CircleGrid& board) : d_(board.design()), points_(board.Points()) {}

  ImagePoints Detect(const cv::Mat& grey, const std::string& image_id) const override {
    ImagePoints out;
    out.image = image_id;
    cv::SimpleBlobDetector::Params bp;
    bp.minArea = 12;
    bp.maxArea = 0.02f * static_cast<float>(grey.total());
    const cv::Ptr<cv::SimpleBlobDetector> blobs = cv::SimpleBlobDetector::create(bp);
    std::vector<cv::Point2f> c;
    const cv::Size size(d_.cols, d_.rows);
    const int kind = d_.asymmetric ? cv::CALIB_CB_ASYMMETRIC_GRID : cv::CALIB_CB_SYMMETRIC_GRID;
    bool found = cv::findCirclesGrid(grey, size, c, kind, blobs);
    if (!found) found = cv::findCirclesGrid(grey, size, c, kind | cv::CALIB_CB_CLUSTERING, blobs);
    if (!found || c.size() != points_.size()) {
      out.failure = "the " + std::to_string(d_.cols) + " x " + std::to_string(d_.rows) + " " +
                    (d_.asymmetric ? "asymmetric " : "") +
                    "circle grid was not found (all of it must be in the frame, sharp, on its white margin)";
      return out;
    }
    if (!ToBoardOrder(&c)) {
      out.failure = "the circle grid was found mirrored (is the board seen from behind, through the paper?)";
      return out;
    }
    std::vector<cv::Point2f> board_xy;
    for (const render::BoardPoint& p : points_) board_xy.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
    const cv::Matx33d global = cv::findHomography(board_xy, c, 0);
    const double radius_m = CircleRadius(grey, blobs, c, global);
    for (size_t k = 0; k < points_.size(); ++k) {
      const render::BoardPoint& p = points_[k];
      const cv::Matx33d h = LocalHomography(board_xy, c, k, global);
      measure::CircleGuide guide;
      // Plane units of one radius, the origin at the circle's centre.
      guide.plane_to_image = h * cv::Matx33d(radius_m, 0, p.x, 0, radius_m, p.y, 0, 0, 1);
      guide.radius = 1.0;
      const measure::CircleFit f = measure::FitCircle(grey, guide);
      if (!f.ok) {
        out.notes.push_back(p.id + ": " + f.why);
        continue;
      }
      if (std::hypot(f.u - c[k].x, f.v - c[k].y) > 0.5 * radius_m * LocalScale(h, p.x, p.y)) {
        out.notes.push_back(p.id + ": the fitted centre left the blob");
        continue;
      }
      out.points.push_back(p.id);
      out.uv.emplace_back(f.u, f.v);
      // The fit's own sigma and, in quadrature, the floor of its edge profiles (0.007 px: they
      // lock slightly to the pixel grid, docs/measure.md known limits; measured on rendered grids).
      out.sigma.push_back(std::sqrt(0.5 * (f.sigma_u * f.sigma_u + f.sigma_v * f.sigma_v) + kEdgeFloorPx * kEdgeFloorPx));
    }
    return out;
  }

 private:
  // The board's order seen from the front: the rows run to the right of the columns. A mirrored
  // grid is turned into the board's order by reversing the rows (symmetric: each row's points;
  // asymmetric with an odd number of rows: the order of the rows); false if that cannot be done.
  // A symmetric grid looks the same turned by 180 deg: either order is a rigid turn of the same points.
  bool ToBoardOrder(std::vector<cv::Point2f>* c) const {
    const int n = d_.cols;
    const cv::Point2f a = (*c)[1] - (*c)[0], b = (*c)[static_cast<size_t>(n)] - (*c)[0];
    if (a.x * b.y - a.y * b.x > 0) return true;
    if (!d_.asymmetric) {
      for (int i = 0; i < d_.rows; ++i) std::reverse(c->begin() + i * n, c->begin() + (i + 1) * n);
      return true;
    }
    if (d_.rows % 2 == 0) return false;
    std::vector<cv::Point2f> turned;
    for (int i = d_.rows - 1; i >= 0; --i) turned.insert(turned.end(), c->begin() + i * n, c->begin() + (i + 1) * n);
    *c = turned;
    return true;
  }

  // The circles' radius on the board (m): the median blob diameter over the local scale.
  double CircleRadius(const cv::Mat& grey, const cv::Ptr<cv::SimpleBlobDetector>& blobs, const std::vector<cv::Point2f>& c,
                      const cv::Matx33d& h) const {
    std::vector<cv::KeyPoint> kps;
    blobs->detect(grey, kps);
    std::vector<double> r;
    for (size_t k = 0; k < c.size(); ++k) {
      double best = 1e30, size = 0;
      for (const cv::KeyPoint& kp : kps) {
        const double d = cv::norm(kp.pt - c[k]);
        if (d < best) best = d, size = kp.size;
      }
      if (best < 2.0) r.push_back(0.5 * size / LocalScale(h, points_[k].x, points_[k].y));
    }
    const double printed = 0.5 * d_.diameter_m;
    return r.empty() ? printed : Median(r);
  }

  // The homography of the circle's neighbourhood (its 8 nearest: within 1.6 spacings, 2.1 in the
  // asymmetric grid; the lens's distortion bends the global one by pixels), or the global one with
  // too few neighbours.
  cv::Matx33d LocalHomography(const std::vector<cv::Point2f>& board_xy, const std::vector<cv::Point2f>& c, size_t k,
                              const cv::Matx33d& global) const {
    std::vector<cv::Point2f> from, to;
    const double reach = (d_.asymmetric ? 2.1 : 1.6) * d_.spacing_m;
    for (size_t i = 0; i < c.size(); ++i)
      if (cv::norm(board_xy[i] - board_xy[k]) < reach) from.push_back(board_xy[i]), to.push_back(c[i]);
    if (from.size() < 6) return global;
    const cv::Mat h = cv::findHomography(from, to, 0);
    return h.empty() ? global : cv::Matx33d(h);
  }

  render::CircleGridDesign d_;
  std::vector<render::BoardPoint> points_;
};

}  // namespace

std::unique_ptr<BoardDetector> MakeCircleGridDetector(const render::CircleGrid& board) {
  return std::make_unique<CircleGridDetector>(board);
}

}  // namespace cib::calibrate
