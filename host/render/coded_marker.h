// The coded target: an ArUco marker of OpenCV's DICT_4X4_1000 (4x4 data bits inside a one-cell
// black border, 6x6 cells) on a white board with a one-cell quiet zone, and a black circle of
// diameter kCircleCells cells at the marker centre. The circle sits on the junction of the four
// centre cells, so only markers whose four centre bits are white are usable: the circle then
// covers about a third of each centre cell's sampled area (ArUco ignores a 13 % margin per cell
// and thresholds at half), and the cells still read white. The dictionary has 62 such markers.
#ifndef CIB_RENDER_CODED_MARKER_H
#define CIB_RENDER_CODED_MARKER_H

#include <opencv2/aruco.hpp>

#include <vector>

namespace cib::render {

constexpr int kMarkerBits = 4;          // data bits per side
constexpr int kMarkerCells = 6;         // cells per side including the black border
constexpr int kBoardCells = 8;          // board side: marker plus a one-cell white quiet zone
constexpr double kCircleCells = 1.3;    // circle diameter in cells

// The dictionary every part uses (detector and renderer).
cv::Ptr<cv::aruco::Dictionary> CodedDictionary();

// ArUco ids usable as coded targets (ascending).
const std::vector<int>& UsableCodes();
bool IsUsableCode(int id);

// Bit matrix of a marker (kMarkerBits x kMarkerBits, CV_8U, 1 = white), row 0 at the top.
cv::Mat MarkerBits(int id);

}  // namespace cib::render

#endif
