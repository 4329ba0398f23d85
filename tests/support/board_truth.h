// Board points detected in a rendered calibration session against its truth.json (the exact image
// of every board point): how many of the points in the frame were found, how many carry a wrong
// identity, the centre error and how it compares with the detector's own sigma. Shared by the
// calibration tests and the board benchmark (tools/bench/calibrate/board_bench.cc).
#ifndef CIB_TESTS_SUPPORT_BOARD_TRUTH_H
#define CIB_TESTS_SUPPORT_BOARD_TRUTH_H

#include <string>
#include <vector>

#include "calibrate/calibration_folder.h"

namespace cib::testing {

struct BoardAcceptance {
  int in_frame = 0;        // board points the truth has inside the frames
  int found = 0;           // detected within 1 px of their own truth
  int wrong = 0;           // detected, but not within 1 px of the truth of their id
  int views = 0, views_detected = 0;
  double rms_px = 0;       // RMS per coordinate of the found points about the truth
  double rms_ratio = 0;    // RMS of (error / the detector's sigma) per coordinate; 0 without sigmas
  double max_px = 0;       // largest error of a found point
  double coverage() const { return in_frame ? static_cast<double>(found) / in_frame : 0.0; }
};

// `symmetric`: the board looks the same turned by 180 deg (circle grids; chessboards with nx + ny
// even), so a view's ids may all be those of the turned board (index k <-> n - 1 - k): each view is
// compared in the labelling that fits it best.
BoardAcceptance CompareWithTruth(const std::string& truth_json, const std::vector<calibrate::ImagePoints>& views,
                                 bool symmetric, int board_points);

}  // namespace cib::testing

#endif
