#include "measure/coded_detector.h"

#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "render/coded_marker.h"

namespace cib::measure {

CodedResult DetectCoded(const cv::Mat& grey, const CodedOptions& opt) {
  CV_Assert(grey.type() == CV_8UC1);
  CodedResult out;
  // Search at reduced scale for big frames.
  const int side = std::max(grey.cols, grey.rows);
  const int factor = side > opt.detect_max_side ? static_cast<int>(std::ceil(static_cast<double>(side) / opt.detect_max_side)) : 1;
  cv::Mat small;
  if (factor > 1)
    cv::resize(grey, small, cv::Size(grey.cols / factor, grey.rows / factor), 0, 0, cv::INTER_AREA);
  else
    small = grey;
  const double sx = static_cast<double>(grey.cols) / small.cols, sy = static_cast<double>(grey.rows) / small.rows;

  static const cv::Ptr<cv::aruco::DetectorParameters> params = [] {
    auto p = cv::aruco::DetectorParameters::create();
    p->cornerRefinementMethod = cv::aruco::CORNER_REFINE_NONE;  // the circle gives the position
    return p;
  }();
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(small, render::CodedDictionary(), corners, ids, params);

  for (size_t m = 0; m < ids.size(); ++m) {
    CodedDetection det;
    det.code = ids[m];
    std::vector<cv::Point2f> img(4);
    for (int k = 0; k < 4; ++k) {
      // Pixel centres: full = (small + 0.5) * scale - 0.5.
      det.corners[k] = {(corners[m][k].x + 0.5) * sx - 0.5, (corners[m][k].y + 0.5) * sy - 0.5};
      img[k] = cv::Point2f(static_cast<float>(det.corners[k].x), static_cast<float>(det.corners[k].y));
    }
    det.marker_side_px = 0.25 * (cv::norm(det.corners[0] - det.corners[1]) + cv::norm(det.corners[1] - det.corners[2]) +
                                 cv::norm(det.corners[2] - det.corners[3]) + cv::norm(det.corners[3] - det.corners[0]));
    // Marker plane in cells, x right, y down, origin at the centre: corners at +-3 cells.
    const double h = 0.5 * render::kMarkerCells;
    const std::vector<cv::Point2f> plane = {{static_cast<float>(-h), static_cast<float>(-h)},
                                            {static_cast<float>(h), static_cast<float>(-h)},
                                            {static_cast<float>(h), static_cast<float>(h)},
                                            {static_cast<float>(-h), static_cast<float>(h)}};
    const cv::Mat hm = cv::getPerspectiveTransform(plane, img);
    CircleGuide g;
    g.plane_to_image = cv::Matx33d(hm);
    g.radius = 0.5 * render::kCircleCells;
    g.r_inner = 0.35;
    g.r_outer = 0.93;
    g.r_outer_level = 0.82;
    const double cell_px = det.marker_side_px / render::kMarkerCells;
    g.rays = std::clamp(static_cast<int>(std::lround(2 * M_PI * g.radius * cell_px)), 24, 160);
    det.circle = FitCircle(grey, g);
    if (det.circle.ok) {
      const double expected = g.radius * cell_px;
      if (det.circle.outer_grey - det.circle.inner_grey < opt.min_contrast) {
        det.circle.ok = false, det.circle.why = "low contrast";
      } else if (det.circle.edge_rms_px > opt.max_edge_rms_px) {
        det.circle.ok = false, det.circle.why = "ragged edge";
      } else if (det.circle.semi_major_px > 1.35 * expected || det.circle.semi_minor_px < 0.65 * expected) {
        det.circle.ok = false, det.circle.why = "circle size does not fit the marker";
      }
    }
    (det.circle.ok ? out.found : out.failed).push_back(det);
  }
  return out;
}

}  // namespace cib::measure
