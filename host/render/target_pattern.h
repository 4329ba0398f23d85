// What a target looks like: its board in the target plane and the reflectance at a point of it.
// Target plane coordinates (s, t) in metres from the circle centre: s along e1 (to the right as
// seen from the front), t along e2 (up, the projection of Y onto the plane).
#ifndef CIB_RENDER_TARGET_PATTERN_H
#define CIB_RENDER_TARGET_PATTERN_H

#include "render/scene.h"

namespace cib::render {

// Reflectances (0..1) of the printed materials.
constexpr float kWhite = 0.90f;
constexpr float kBlack = 0.06f;
constexpr float kRetroBright = 0.97f;
constexpr float kPoleGrey = 0.22f;
constexpr float kBoardBack = 0.35f;  // the back of a board seen from behind

// In-plane axes of a target: e1 right, e2 up, both unit and orthogonal to the normal.
void TargetAxes(const Target& target, double e1[3], double e2[3]);

class TargetPattern {
 public:
  explicit TargetPattern(const Target& target);
  // Half side of the square board (m).
  double half_extent_m() const { return half_; }
  // Reflectance at (s, t) (m) of the front side; -1 outside the board.
  float Reflectance(double s, double t) const;

 private:
  TargetKind kind_;
  double radius_;       // circle radius (m)
  double dot_radius_;   // white centre dot of the uncoded target (m)
  double cell_;         // marker cell (m), coded only
  double half_;         // half side of the board (m)
  unsigned char bits_[4][4] = {};  // marker data bits, row 0 at the top, 1 = white
};

}  // namespace cib::render

#endif
