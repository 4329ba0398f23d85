// Uncoded targets (black circles with a white centre dot, retro-targets): blob detection in every
// frame and the guided procedure of thesis 5.2.1 for their identity, done automatically where the
// thesis had an operator point at each target once:
//   1. blobs: dark (or bright) compact components outside the coded markers, centre by the ellipse
//      fit of circle_fit.h;
//   2. block I / block II correspondence: a blob of an image of block I is paired with the blobs of
//      the block II image that looks the same way (camera turned 180 deg, opposite side of the
//      circle: a stereo pair with a base of ~2 r across the line of sight), each pair intersected
//      with the station's nominal geometry ("first triangulation");
//   3. the intersected point is back-projected into every other image of both blocks; blobs found
//      near the prediction support the pair, and the best-supported pair becomes a point;
//   3b. the ellipse centres are corrected for perspective bias with the plane of the target taken
//      facing the station's axis (option), through the nominal pose and the first triangulation;
//   4. images where the point is predicted but no blob was found: NCC search (eq. 38) in a window
//      around the back-projection with the template from the previous image of the sequence;
//      below the correlation threshold the point is taken as not visible; above it LSQ matching
//      (eq. 39-41) gives the position and its sigma.
// Points get ids "N001", ... in the order they are found.
#ifndef CIB_MEASURE_GUIDED_MATCHER_H
#define CIB_MEASURE_GUIDED_MATCHER_H

#include <nlohmann/json.hpp>

#include <opencv2/core.hpp>

#include <array>
#include <string>
#include <vector>

#include "measure/circle_fit.h"
#include "measure/session_meta.h"

namespace cib::measure {

struct Blob {
  cv::Point2d centre;   // ellipse-fit centre (px)
  double radius_px = 0;
  bool bright = false;  // retro-target (bright disc) or uncoded (dark circle)
  double sigma_px = 0;  // precision of the centre
};

// Blobs of a frame; `markers` are the coded markers' corners (their insides are skipped).
std::vector<Blob> DetectBlobs(const cv::Mat& grey, const std::vector<std::array<cv::Point2d, 4>>& markers);

struct GuidedFrame {
  std::string image;
  int block = 0, index = 0;  // block and image index in the metadata
  cv::Mat grey;
  std::vector<Blob> blobs;
};

struct GuidedOptions {
  double tolerance_px = 30;   // back-projection window (nominal geometry is good to about 1 deg)
  double min_intersection_deg = 1.0;
  int min_support = 2;        // images besides the pair that must show a blob at the prediction
  double min_rho = 0.8;       // NCC visibility threshold
  // Perspective bias of the ellipse centres: corrected assuming the targets face the rotation
  // axis (as in the thesis's experiments, "all targets were faced to centre"), from the first
  // triangulation and the nominal poses. Off: no correction.
  bool targets_face_centre = true;
};

struct GuidedObservation {
  std::string image, point;
  double u = 0, v = 0, sigma_px = 0;
  std::string method;  // "ellipse" or "lsq"
};

// The guided procedure over a whole session (both blocks); appends a report (points, pairs, NCC
// decisions) to `report`.
std::vector<GuidedObservation> GuidedMeasure(const SessionMeta& meta, const std::vector<GuidedFrame>& frames,
                                             const GuidedOptions& options, nlohmann::json* report);

}  // namespace cib::measure

#endif
