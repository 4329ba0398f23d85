#include "render/target_pattern.h"

#include <cmath>

#include "render/coded_marker.h"

namespace cib::render {

void TargetAxes(const Target& target, double e1[3], double e2[3]) {
  const double* n = target.normal;
  // Up = Y projected onto the plane; for a horizontal target use -Z as "up".
  double up[3] = {0, 1, 0};
  if (std::abs(n[1]) > 0.99) {
    up[0] = 0, up[1] = 0, up[2] = -1;
  }
  const double d = up[0] * n[0] + up[1] * n[1] + up[2] * n[2];
  double len = 0;
  for (int i = 0; i < 3; ++i) {
    e2[i] = up[i] - d * n[i];
    len += e2[i] * e2[i];
  }
  len = std::sqrt(len);
  for (int i = 0; i < 3; ++i) e2[i] /= len;
  // e1 = e2 x n: for n = +Z (facing a viewer on +Z) and e2 = Y this is +X, the viewer's right.
  e1[0] = e2[1] * n[2] - e2[2] * n[1];
  e1[1] = e2[2] * n[0] - e2[0] * n[2];
  e1[2] = e2[0] * n[1] - e2[1] * n[0];
}

TargetPattern::TargetPattern(const Target& target) : kind_(target.kind) {
  radius_ = 0.5 * target.diameter_m;
  dot_radius_ = 0.1 * target.diameter_m;
  cell_ = target.diameter_m / kCircleCells;
  switch (kind_) {
    case TargetKind::kCoded: {
      half_ = 0.5 * kBoardCells * cell_;
      const cv::Mat b = MarkerBits(target.code);
      for (int r = 0; r < kMarkerBits; ++r)
        for (int c = 0; c < kMarkerBits; ++c) bits_[r][c] = b.at<uchar>(r, c);
      break;
    }
    case TargetKind::kUncoded: half_ = target.diameter_m; break;       // board side 2 D
    case TargetKind::kRetro: half_ = 1.25 * target.diameter_m; break;  // black board side 2.5 D
  }
}

float TargetPattern::Reflectance(double s, double t) const {
  if (std::abs(s) > half_ || std::abs(t) > half_) return -1.0f;
  const double r2 = s * s + t * t;
  switch (kind_) {
    case TargetKind::kCoded: {
      if (r2 < radius_ * radius_) return kBlack;
      const double m = 0.5 * kMarkerCells * cell_;  // half side of the marker
      if (std::abs(s) > m) return kWhite;           // quiet zone
      if (std::abs(t) > m) return kWhite;
      const double inner = m - cell_;
      if (std::abs(s) > inner || std::abs(t) > inner) return kBlack;  // marker border
      int col = static_cast<int>((s + inner) / cell_);
      int row = static_cast<int>((inner - t) / cell_);
      col = col < 0 ? 0 : (col > 3 ? 3 : col);
      row = row < 0 ? 0 : (row > 3 ? 3 : row);
      return bits_[row][col] ? kWhite : kBlack;
    }
    case TargetKind::kUncoded:
      if (r2 < dot_radius_ * dot_radius_) return kWhite;
      return r2 < radius_ * radius_ ? kBlack : kWhite;
    case TargetKind::kRetro:
      return r2 < radius_ * radius_ ? kRetroBright : kBlack;
  }
  return -1.0f;
}

}  // namespace cib::render
