// Alternation of the plumb-line solution with a field calibration (thesis 5.4): "new values were
// applied in the calibration model and a new estimation of other calibration parameters were
// computed, while lens distortion parameters were set fixed with observations made on images of a
// three-dimensional calibration field. This was repeated until no corrections were required for
// any calibration parameters."
//
// Round: plumb lines solve the distortion with c, cx, cy, a, b held at the current values; the field
// callback solves c, cx, cy (and a, b) with the distortion held at the plumb values. It stops when
// no parameter changed by more than `tolerance` times its sigma in a round.
#ifndef CIB_CALIBRATE_PLUMB_PLUMB_ALTERNATE_H
#define CIB_CALIBRATE_PLUMB_PLUMB_ALTERNATE_H

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "adjust/camera_model.h"
#include "calibrate/plumb/plumb_adjust.h"

namespace cib::calibrate::plumb {

// What a field calibration returns: the camera (its distortion as given) and the sigma of the
// parameters it solved (names among c, cx, cy, a, b).
struct FieldStep {
  adjust::CameraIntrinsics camera;
  std::map<std::string, double> sigma;
};
// A field calibration with the distortion of `camera` held fixed.
using FieldCalibration = std::function<FieldStep(const adjust::CameraIntrinsics& camera)>;

struct AlternationOptions {
  PlumbAdjustOptions plumb;  // options of every plumb-line solution
  double tolerance = 0.1;    // stop when every change is below this fraction of its sigma
  int max_rounds = 20;
};

struct AlternationResult {
  adjust::CameraIntrinsics camera;    // the final camera: distortion from the plumb lines, the rest from the field
  PlumbSolution plumb;                // the last plumb-line solution
  FieldStep field;                    // the last field solution
  int rounds = 0;
  bool converged = false;
  std::vector<std::string> history;   // one line per round: the largest change in sigma units
};

// Alternates from `initial` until no parameter changes (see above).
AlternationResult AlternatePlumbAndField(const adjust::CameraIntrinsics& initial, const std::vector<MeasuredLine>& lines,
                                         const FieldCalibration& field, const AlternationOptions& options);

}  // namespace cib::calibrate::plumb

#endif
