#include "render/calibration_board.h"

#include <cstdio>

#include "render/scene.h"
#include "render/target_pattern.h"

namespace cib::render {

using nlohmann::json;

void BoardPoint::Object(double xyz[3]) const {
  xyz[0] = x;
  xyz[1] = -y;
  xyz[2] = 0.0;
}

std::string BoardPointId(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "B%03d", index);
  return buf;
}

// ---- ChArUco ------------------------------------------------------------------------------------

CharucoBoard::CharucoBoard(const CharucoDesign& d)
    : d_(d),
      board_(cv::aruco::CharucoBoard::create(d.squares_x, d.squares_y, static_cast<float>(d.square_m),
                                             static_cast<float>(d.marker_m),
                                             cv::aruco::getPredefinedDictionary(d.dictionary))) {
  marker_of_square_.assign(d.squares_x * d.squares_y, -1);
  const auto& dict = board_->dictionary;
  for (size_t m = 0; m < board_->objPoints.size(); ++m) {
    const cv::Point3f c0 = board_->objPoints[m][0];
    const int sx = static_cast<int>(c0.x / d.square_m), sy = static_cast<int>(c0.y / d.square_m);
    marker_of_square_[sy * d.squares_x + sx] = static_cast<int>(m);
    bits_.push_back(cv::aruco::Dictionary::getBitsFromByteList(dict->bytesList.rowRange(board_->ids[m], board_->ids[m] + 1),
                                                               dict->markerSize));
  }
  cells_ = dict->markerSize + 2;
}

json CharucoBoard::ToJson() const {
  return {{"pattern", "charuco"}, {"squares_x", d_.squares_x}, {"squares_y", d_.squares_y},
          {"square", d_.square_m}, {"marker", d_.marker_m},     {"dictionary", d_.dictionary}};
}

std::vector<BoardPoint> CharucoBoard::Points() const {
  std::vector<BoardPoint> out;
  for (size_t i = 0; i < board_->chessboardCorners.size(); ++i) {
    const cv::Point3f& p = board_->chessboardCorners[i];
    out.push_back({BoardPointId(static_cast<int>(i)), p.x, p.y});
  }
  return out;
}

// Black squares, markers (black border, data bits) in the white squares, a white margin of one
// square around.
float CharucoBoard::Reflectance(double x, double y) const {
  const double margin = d_.square_m, width = d_.squares_x * d_.square_m, height = d_.squares_y * d_.square_m;
  if (x < -margin || y < -margin || x > width + margin || y > height + margin) return -1.0f;
  if (x < 0 || y < 0 || x >= width || y >= height) return kWhite;
  const int sx = static_cast<int>(x / d_.square_m), sy = static_cast<int>(y / d_.square_m);
  const int m = marker_of_square_[sy * d_.squares_x + sx];
  if (m < 0) return kBlack;
  const cv::Point3f c0 = board_->objPoints[m][0];
  const double side = d_.marker_m;
  const double mx = (x - c0.x) / side, my = (y - c0.y) / side;  // 0..1 across the marker
  if (mx < 0 || my < 0 || mx >= 1 || my >= 1) return kWhite;
  const int col = static_cast<int>(mx * cells_), row = static_cast<int>(my * cells_);
  if (col == 0 || row == 0 || col == cells_ - 1 || row == cells_ - 1) return kBlack;  // marker border
  return bits_[m].at<unsigned char>(row - 1, col - 1) ? kWhite : kBlack;
}

namespace {

CharucoDesign CharucoDesignFromJson(const json& j) {
  CharucoDesign d;
  d.squares_x = j.value("squares_x", d.squares_x);
  d.squares_y = j.value("squares_y", d.squares_y);
  d.square_m = j.value("square", d.square_m);
  d.marker_m = j.value("marker", d.marker_m);
  d.dictionary = j.value("dictionary", d.dictionary);
  if (d.squares_x < 3 || d.squares_y < 3) throw SceneError("board.squares_x", "a ChArUco board needs at least 3 x 3 squares");
  if (!(d.square_m > 0) || !(d.marker_m > 0) || d.marker_m >= d.square_m)
    throw SceneError("board.marker", "need 0 < marker < square");
  return d;
}

}  // namespace

std::unique_ptr<CalibrationBoard> CalibrationBoardFromJson(const json& j) {
  if (!j.is_object()) throw SceneError("board", "must be an object");
  const std::string pattern = j.value("pattern", std::string("charuco"));
  if (pattern == "charuco") return std::make_unique<CharucoBoard>(CharucoDesignFromJson(j));
  throw SceneError("board.pattern", "\"" + pattern + "\" is not a known pattern (charuco)");
}

}  // namespace cib::render
