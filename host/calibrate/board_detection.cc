#include "calibrate/board_detection.h"

namespace cib::calibrate {

std::unique_ptr<BoardDetector> MakeBoardDetector(const render::CalibrationBoard& board) {
  if (const auto* charuco = dynamic_cast<const render::CharucoBoard*>(&board)) return MakeCharucoDetector(*charuco);
  if (const auto* chess = dynamic_cast<const render::Chessboard*>(&board)) return MakeChessboardDetector(*chess);
  if (const auto* circles = dynamic_cast<const render::CircleGrid*>(&board)) return MakeCircleGridDetector(*circles);
  throw CalibrationError("board.pattern: no detector for \"" + board.pattern() + "\"");
}

}  // namespace cib::calibrate
