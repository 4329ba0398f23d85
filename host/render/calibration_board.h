// The printed calibration boards a user photographs (`cib calibrate board`), as one pattern
// interface: its design as JSON (the "board" object of calibration.json, "pattern" naming the kind),
// the points it defines (ids and board coordinates: what the calibration holds fixed), and what is
// printed where (the reflectance the calibration renderer paints). Detection lives beside the
// calibration (host/calibrate/board_detection.h), one detector per pattern.
//
// Patterns:
//   "charuco"  ChArUco (OpenCV 4.6 contrib, old aruco API): chessboard corners between ArUco
//              markers; {"squares_x", "squares_y", "square", "marker", "dictionary"}; the default
//              when "pattern" is absent.
//   "chessboard"  a plain chessboard; {"inner_corners": [nx, ny], "square"}: nx x ny inner corners
//              ((nx + 1) x (ny + 1) squares), the square enclosed by points 0, 1, nx, nx + 1 black,
//              origin at point 0 (OpenCV's object points for findChessboardCorners).
//   "circles", "asymmetric_circles"  black circles on white; {"grid": [cols, rows], "spacing",
//              "diameter"}: symmetric points (j s, i s), asymmetric ((2 j + i % 2) s, i s) (OpenCV's
//              object points for findCirclesGrid); the diameter (default half the spacing) is only
//              what is printed: the detector measures the circles' size itself.
//
// Board coordinates: OpenCV's (origin at the outer corner of the first square or the first point,
// x along the rows, y down the columns, metres); object coordinates X = x, Y = -y, Z = 0, so the
// board faces +Z and a camera on +Z with R = I sees it upright. Point ids "B000", "B001", ... in
// OpenCV's order of the pattern's points.
#ifndef CIB_RENDER_CALIBRATION_BOARD_H
#define CIB_RENDER_CALIBRATION_BOARD_H

#include <opencv2/aruco/charuco.hpp>

#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

namespace cib::render {

// A point of a board: its id and board coordinates (m).
struct BoardPoint {
  std::string id;
  double x = 0, y = 0;
  // Object coordinates (m): X = x, Y = -y, Z = 0.
  void Object(double xyz[3]) const;
};

// Point id of the index-th point of a board ("B017").
std::string BoardPointId(int index);

// A rectangle in board coordinates (m).
struct BoardRect {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
};

class CalibrationBoard {
 public:
  virtual ~CalibrationBoard() = default;
  virtual std::string pattern() const = 0;
  // The design as it is written into calibration.json ("pattern" included).
  virtual nlohmann::json ToJson() const = 0;
  // Every point the pattern defines, in OpenCV's order (index = the number in the id).
  virtual std::vector<BoardPoint> Points() const = 0;
  // The printed pattern (board coordinates) and the white margin around it (m).
  virtual BoardRect printed() const = 0;
  virtual double margin() const = 0;
  // Reflectance (0..1) at board coordinates (m); -1 outside the board and its margin.
  virtual float Reflectance(double x, double y) const = 0;
  // Whether the detector finds the board when only part of it is in the frame (ChArUco: its
  // markers say where each corner is) or needs all of it (chessboard, circle grids).
  virtual bool detectable_in_part() const { return false; }
};

// ChArUco board design.
struct CharucoDesign {
  int squares_x = 9, squares_y = 7;  // squares per row and per column
  double square_m = 0.03;            // chessboard square side (m)
  double marker_m = 0.022;           // marker side (m)
  int dictionary = cv::aruco::DICT_4X4_50;
};

class CharucoBoard : public CalibrationBoard {
 public:
  explicit CharucoBoard(const CharucoDesign& design);
  std::string pattern() const override { return "charuco"; }
  nlohmann::json ToJson() const override;
  std::vector<BoardPoint> Points() const override;
  BoardRect printed() const override { return {0, 0, d_.squares_x * d_.square_m, d_.squares_y * d_.square_m}; }
  double margin() const override { return d_.square_m; }
  float Reflectance(double x, double y) const override;
  bool detectable_in_part() const override { return true; }
  const CharucoDesign& design() const { return d_; }
  const cv::Ptr<cv::aruco::CharucoBoard>& opencv() const { return board_; }

 private:
  CharucoDesign d_;
  cv::Ptr<cv::aruco::CharucoBoard> board_;
  std::vector<int> marker_of_square_;
  std::vector<cv::Mat> bits_;
  int cells_ = 6;
};

// Plain chessboard.
struct ChessboardDesign {
  int corners_x = 9, corners_y = 6;  // inner corners per row and per column
  double square_m = 0.025;
};

class Chessboard : public CalibrationBoard {
 public:
  explicit Chessboard(const ChessboardDesign& design) : d_(design) {}
  std::string pattern() const override { return "chessboard"; }
  nlohmann::json ToJson() const override;
  std::vector<BoardPoint> Points() const override;
  BoardRect printed() const override;
  double margin() const override { return d_.square_m; }
  float Reflectance(double x, double y) const override;
  const ChessboardDesign& design() const { return d_; }

 private:
  ChessboardDesign d_;
};

// Grid of circles (symmetric or asymmetric, OpenCV's layouts).
struct CircleGridDesign {
  bool asymmetric = false;
  int cols = 7, rows = 5;     // circles per row, rows
  double spacing_m = 0.03;    // s
  double diameter_m = 0.015;  // printed circle diameter (< s)
};

class CircleGrid : public CalibrationBoard {
 public:
  explicit CircleGrid(const CircleGridDesign& design) : d_(design) {}
  std::string pattern() const override { return d_.asymmetric ? "asymmetric_circles" : "circles"; }
  nlohmann::json ToJson() const override;
  std::vector<BoardPoint> Points() const override;
  BoardRect printed() const override;
  double margin() const override { return d_.spacing_m; }
  float Reflectance(double x, double y) const override;
  const CircleGridDesign& design() const { return d_; }

 private:
  CircleGridDesign d_;
};

// The board of a calibration.json "board" object (an absent "pattern" is "charuco"). Throws
// SceneError naming the field ("board.marker") and the problem.
std::unique_ptr<CalibrationBoard> CalibrationBoardFromJson(const nlohmann::json& j);

}  // namespace cib::render

#endif
