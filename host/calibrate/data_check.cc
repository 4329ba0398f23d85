#include "calibrate/data_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cib::calibrate {

std::vector<ImagePoints> UsableViews(const std::string& kind, const std::vector<ImagePoints>& views, int images_in_folder,
                                     const DataLimits& limits, std::vector<std::string>* warnings) {
  const bool board = kind == "board";
  const int min_points = board ? limits.min_points_board : limits.min_points_field;
  const char* what = board ? "corners" : "targets";
  if (images_in_folder < limits.min_images)
    throw CalibrationError("too few photographs (" + std::to_string(images_in_folder) + "): photograph the " +
                           (board ? "board from at least 6 poses (tilted 20-45 deg in different directions, some turned 90 deg about the lens axis)"
                                  : "field from at least 4 stations, each with the camera turned 0, 90, 180 and 270 deg about its axis"));
  std::vector<ImagePoints> out;
  std::vector<int> counts;
  for (const ImagePoints& v : views) {
    counts.push_back(static_cast<int>(v.points.size()));
    if (warnings && !v.notes.empty()) {
      std::string list;
      for (size_t i = 0; i < v.notes.size() && i < 4; ++i) list += (i ? "; " : "") + v.notes[i];
      if (v.notes.size() > 4) list += "; ...";
      warnings->push_back(v.image + ": " + std::to_string(v.notes.size()) + " " + what + " found but not measured (" + list + ")");
    }
    if (static_cast<int>(v.points.size()) >= min_points) {
      out.push_back(v);
    } else if (warnings && !v.failure.empty()) {
      warnings->push_back(v.image + ": " + v.failure + ": not used");
    } else if (warnings) {
      warnings->push_back(v.image + ": only " + std::to_string(v.points.size()) + " " + what + " found (need " +
                          std::to_string(min_points) + "): not used");
    }
  }
  if (static_cast<int>(out.size()) < limits.min_images) {
    std::sort(counts.begin(), counts.end());
    const int median = counts.empty() ? 0 : counts[counts.size() / 2];
    throw CalibrationError("too few " + std::string(what) + " per image: only " + std::to_string(out.size()) + " of " +
                           std::to_string(views.size()) + " photographs show at least " + std::to_string(min_points) + " " +
                           what + " (median " + std::to_string(median) + "): " +
                           (board ? "let the board fill most of the frame, keep it sharp and evenly lit"
                                  : "photograph the field so that most of its targets are in the frame and sharp"));
  }
  return out;
}

double ViewTiltDeg(const adjust::Pose<double>& pose) {
  // Row 3 of R is the camera z axis in object coordinates.
  return adjust::RadToDeg(std::acos(std::min(1.0, std::abs(pose.cam_from_object.m[2][2]))));
}

double ViewRollDeg(const adjust::Pose<double>& pose) {
  // Object Y in camera coordinates: (r12, r22, r32); its image direction is (r12, r22).
  return adjust::RadToDeg(std::atan2(pose.cam_from_object.m[0][1], pose.cam_from_object.m[1][1]));
}

void CheckViewGeometry(const std::string& kind, const std::vector<adjust::Pose<double>>& poses, const DataLimits& limits) {
  const bool board = kind == "board";
  double max_tilt = 0, max_roll = 0;
  const double roll0 = poses.empty() ? 0.0 : ViewRollDeg(poses[0]);
  for (const auto& p : poses) {
    max_tilt = std::max(max_tilt, ViewTiltDeg(p));
    max_roll = std::max(max_roll, std::abs(std::remainder(ViewRollDeg(p) - roll0, 360.0)));
  }
  char buf[64];
  if (max_tilt < limits.min_tilt_deg) {
    std::snprintf(buf, sizeof buf, "%.1f", max_tilt);
    throw CalibrationError(std::string("all images are nearly parallel to the ") + (board ? "board" : "field") +
                           " (largest tilt " + buf + " deg): the camera constant and the distance cannot be separated; " +
                           (board ? "photograph the board tilted by 20-45 deg in several directions"
                                  : "photograph the field from stations to the left, right, above and below as well"));
  }
  if (max_roll < limits.min_roll_spread_deg) {
    std::snprintf(buf, sizeof buf, "%.1f", max_roll);
    throw CalibrationError(std::string("no rolls: every image has the camera turned the same way about its axis (spread ") +
                           buf + " deg), so the principal point cannot be separated from the camera's orientation; " +
                           "take some images with the camera turned 90 deg (and 180, 270 deg) about its axis");
  }
}

}  // namespace cib::calibrate
