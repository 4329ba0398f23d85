#include "render/calibration_board.h"

#include <cmath>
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

// ---- chessboard ---------------------------------------------------------------------------------

json Chessboard::ToJson() const {
  return {{"pattern", "chessboard"}, {"inner_corners", {d_.corners_x, d_.corners_y}}, {"square", d_.square_m}};
}

std::vector<BoardPoint> Chessboard::Points() const {
  std::vector<BoardPoint> out;
  for (int i = 0; i < d_.corners_y; ++i)
    for (int j = 0; j < d_.corners_x; ++j) out.push_back({BoardPointId(i * d_.corners_x + j), j * d_.square_m, i * d_.square_m});
  return out;
}

BoardRect Chessboard::printed() const {
  return {-d_.square_m, -d_.square_m, d_.corners_x * d_.square_m, d_.corners_y * d_.square_m};
}

float Chessboard::Reflectance(double x, double y) const {
  const BoardRect p = printed();
  const double m = margin();
  if (x < p.x0 - m || y < p.y0 - m || x > p.x1 + m || y > p.y1 + m) return -1.0f;
  if (x < p.x0 || y < p.y0 || x >= p.x1 || y >= p.y1) return kWhite;
  const int sx = static_cast<int>(std::floor(x / d_.square_m)) + 1, sy = static_cast<int>(std::floor(y / d_.square_m)) + 1;
  return (sx + sy) % 2 == 0 ? kBlack : kWhite;
}

// ---- circle grids -------------------------------------------------------------------------------

json CircleGrid::ToJson() const {
  return {{"pattern", pattern()}, {"grid", {d_.cols, d_.rows}}, {"spacing", d_.spacing_m}, {"diameter", d_.diameter_m}};
}

std::vector<BoardPoint> CircleGrid::Points() const {
  std::vector<BoardPoint> out;
  for (int i = 0; i < d_.rows; ++i)
    for (int j = 0; j < d_.cols; ++j) {
      const double x = (d_.asymmetric ? 2 * j + i % 2 : j) * d_.spacing_m;
      out.push_back({BoardPointId(i * d_.cols + j), x, i * d_.spacing_m});
    }
  return out;
}

BoardRect CircleGrid::printed() const {
  const double r = 0.5 * d_.diameter_m, s = d_.spacing_m;
  const double x_last = (d_.asymmetric ? 2 * (d_.cols - 1) + (d_.rows > 1 ? 1 : 0) : d_.cols - 1) * s;
  return {-r, -r, x_last + r, (d_.rows - 1) * s + r};
}

float CircleGrid::Reflectance(double x, double y) const {
  const BoardRect p = printed();
  const double m = margin(), s = d_.spacing_m, r = 0.5 * d_.diameter_m;
  if (x < p.x0 - m || y < p.y0 - m || x > p.x1 + m || y > p.y1 + m) return -1.0f;
  // The nearest circle: its row by rounding (r < s / 2), then its column in that row.
  const int i = static_cast<int>(std::lround(y / s));
  if (i < 0 || i >= d_.rows) return kWhite;
  const double offset = d_.asymmetric ? i % 2 : 0.0, step = d_.asymmetric ? 2.0 : 1.0;
  const int j = static_cast<int>(std::lround((x / s - offset) / step));
  if (j < 0 || j >= d_.cols) return kWhite;
  const double cx = (step * j + offset) * s, cy = i * s;
  return (x - cx) * (x - cx) + (y - cy) * (y - cy) < r * r ? kBlack : kWhite;
}

namespace {

std::string Text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// A number of the design (the default when absent); throws SceneError naming "board.KEY".
double Number(const json& j, const char* key, double fallback) {
  if (!j.contains(key)) return fallback;
  if (!j[key].is_number()) throw SceneError(std::string("board.") + key, "must be a number, got " + j[key].dump());
  return j[key].get<double>();
}
int Integer(const json& j, const char* key, int fallback) {
  const double v = Number(j, key, fallback);
  if (v != std::floor(v)) throw SceneError(std::string("board.") + key, "must be a whole number, got " + Text(v));
  return static_cast<int>(v);
}
// A pair of whole numbers ("inner_corners": [9, 6]); throws SceneError naming "board.KEY".
void Pair(const json& j, const char* key, int* a, int* b) {
  if (!j.contains(key)) return;
  const json& p = j[key];
  if (!p.is_array() || p.size() != 2 || !p[0].is_number_integer() || !p[1].is_number_integer())
    throw SceneError(std::string("board.") + key, "must be two whole numbers [columns, rows], got " + p.dump());
  *a = p[0].get<int>(), *b = p[1].get<int>();
}

CharucoDesign CharucoDesignFromJson(const json& j) {
  CharucoDesign d;
  d.squares_x = Integer(j, "squares_x", d.squares_x);
  d.squares_y = Integer(j, "squares_y", d.squares_y);
  d.square_m = Number(j, "square", d.square_m);
  d.marker_m = Number(j, "marker", d.marker_m);
  d.dictionary = Integer(j, "dictionary", d.dictionary);
  if (d.squares_x < 3 || d.squares_y < 3)
    throw SceneError("board.squares_x", "a ChArUco board needs at least 3 x 3 squares, got " + Text(d.squares_x) + " x " + Text(d.squares_y));
  if (!(d.square_m > 0) || !(d.marker_m > 0) || d.marker_m >= d.square_m)
    throw SceneError("board.marker", "need 0 < marker < square, got marker " + Text(d.marker_m) + ", square " + Text(d.square_m));
  if (d.dictionary < 0 || d.dictionary > cv::aruco::DICT_ARUCO_ORIGINAL)
    throw SceneError("board.dictionary", "must be one of OpenCV's predefined dictionaries (0..16), got " + Text(d.dictionary));
  return d;
}

ChessboardDesign ChessboardDesignFromJson(const json& j) {
  ChessboardDesign d;
  if (!j.contains("inner_corners")) throw SceneError("board.inner_corners", "missing: the inner corners [per row, per column], e.g. [9, 6]");
  Pair(j, "inner_corners", &d.corners_x, &d.corners_y);
  if (!j.contains("square")) throw SceneError("board.square", "missing: the side of a square (m)");
  d.square_m = Number(j, "square", d.square_m);
  if (d.corners_x < 3 || d.corners_y < 3)
    throw SceneError("board.inner_corners", "a chessboard needs at least 3 x 3 inner corners, got " + Text(d.corners_x) + " x " + Text(d.corners_y));
  if (!(d.square_m > 0)) throw SceneError("board.square", "must be positive (m), got " + Text(d.square_m));
  return d;
}

CircleGridDesign CircleGridDesignFromJson(const json& j, bool asymmetric) {
  CircleGridDesign d;
  d.asymmetric = asymmetric;
  if (!j.contains("grid")) throw SceneError("board.grid", "missing: the circles [per row, rows], e.g. [4, 11]");
  Pair(j, "grid", &d.cols, &d.rows);
  if (!j.contains("spacing")) throw SceneError("board.spacing", "missing: the distance of neighbouring circles (m)");
  d.spacing_m = Number(j, "spacing", d.spacing_m);
  d.diameter_m = Number(j, "diameter", 0.5 * d.spacing_m);
  if (d.cols < 3 || d.rows < 3)
    throw SceneError("board.grid", "a circle grid needs at least 3 x 3 circles, got " + Text(d.cols) + " x " + Text(d.rows));
  if (!(d.spacing_m > 0)) throw SceneError("board.spacing", "must be positive (m), got " + Text(d.spacing_m));
  if (!(d.diameter_m > 0) || d.diameter_m >= d.spacing_m)
    throw SceneError("board.diameter", "need 0 < diameter < spacing, got diameter " + Text(d.diameter_m) + ", spacing " + Text(d.spacing_m));
  return d;
}

}  // namespace

std::unique_ptr<CalibrationBoard> CalibrationBoardFromJson(const json& j) {
  if (!j.is_object()) throw SceneError("board", "must be an object");
  if (j.contains("pattern") && !j["pattern"].is_string()) throw SceneError("board.pattern", "must be a string");
  const std::string pattern = j.value("pattern", std::string("charuco"));
  if (pattern == "charuco") return std::make_unique<CharucoBoard>(CharucoDesignFromJson(j));
  if (pattern == "chessboard") return std::make_unique<Chessboard>(ChessboardDesignFromJson(j));
  if (pattern == "circles" || pattern == "asymmetric_circles")
    return std::make_unique<CircleGrid>(CircleGridDesignFromJson(j, pattern == "asymmetric_circles"));
  throw SceneError("board.pattern", "\"" + pattern + "\" is not one of charuco, chessboard, circles, asymmetric_circles");
}

}  // namespace cib::render
