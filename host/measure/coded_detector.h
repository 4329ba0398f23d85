// Coded targets in one frame: identity from the ArUco code (OpenCV 4.6 contrib, the old
// cv::aruco::detectMarkers API, dictionary DICT_4X4_1000), position from the sub-pixel centre of
// the marker's central circle (circle_fit.h) with the marker's homography as the guide.
//
// Large frames are searched for markers at a reduced scale (longest side <= detect_max_side px):
// the markers are tens of pixels wide, the code is read as reliably, and a 12 MP frame costs a
// tenth of the time. The circle is then fitted in the full-resolution frame.
#ifndef CIB_MEASURE_CODED_DETECTOR_H
#define CIB_MEASURE_CODED_DETECTOR_H

#include <opencv2/core.hpp>

#include <array>
#include <vector>

#include "measure/circle_fit.h"

namespace cib::measure {

struct CodedOptions {
  int detect_max_side = 1400;     // markers are searched at a scale with at most this longest side (px)
  double max_edge_rms_px = 0.35;  // circle fits with larger edge residuals are rejected (damaged, occluded)
  double min_contrast = 40;       // grey levels between circle and its white surround
};

struct CodedDetection {
  int code = -1;                          // ArUco id
  std::array<cv::Point2d, 4> corners;     // marker corners (px): TL, TR, BR, BL of the marker
  double marker_side_px = 0;
  CircleFit circle;                       // centre, sigma, blur of this target
};

struct CodedResult {
  std::vector<CodedDetection> found;      // codes read and circle fitted
  std::vector<CodedDetection> failed;     // codes read but the circle fit was rejected (circle.why)
};

CodedResult DetectCoded(const cv::Mat& grey, const CodedOptions& options = {});

}  // namespace cib::measure

#endif
