// Is the calibration data able to determine the camera? Checks made before the adjustment, each
// failing with a message that says what to photograph differently (docs/calibration.md):
//  * too few photographs, or too few of them with enough points (the board too small in the frame,
//    out of focus, the field's targets not seen);
//  * all views parallel to the board (or all from one direction at the field): c and the distance
//    of the camera cannot be separated;
//  * no rolls: every view has the same turn about the optical axis, so the principal point (and the
//    decentring) cannot be separated from the exterior orientation.
#ifndef CIB_CALIBRATE_DATA_CHECK_H
#define CIB_CALIBRATE_DATA_CHECK_H

#include <string>
#include <vector>

#include "adjust/camera_model.h"
#include "calibrate/calibration_folder.h"

namespace cib::calibrate {

struct DataLimits {
  int min_images = 4;            // usable photographs
  int min_points_board = 12;     // corners per usable board photograph
  int min_points_field = 8;      // targets per usable field photograph
  double min_tilt_deg = 10.0;    // the largest tilt must exceed this
  double min_roll_spread_deg = 30.0;  // some view must be turned by more than this from the first
};

// Drops views with too few points (a warning each) and throws if too few remain.
std::vector<ImagePoints> UsableViews(const std::string& kind, const std::vector<ImagePoints>& views, int images_in_folder,
                                     const DataLimits& limits, std::vector<std::string>* warnings);

// Tilt of a view: angle between the optical axis and the object Z axis (the board's normal) (deg).
double ViewTiltDeg(const adjust::Pose<double>& pose);
// Roll of a view: the angle at which the object Y axis appears in the image (deg, 0: upright).
double ViewRollDeg(const adjust::Pose<double>& pose);
// Geometry of the views at their initial poses; throws for parallel views or no rolls.
void CheckViewGeometry(const std::string& kind, const std::vector<adjust::Pose<double>>& poses, const DataLimits& limits);

}  // namespace cib::calibrate

#endif
