// `cib calibrate field DIR --plumb PLUMBDIR`: the field calibration alternated with the plumb-line
// solution of the distortion (thesis 5.4, plumb/plumb_alternate.h): the plumb lines give k1, k2
// (k3), p1, p2 with c, cx, cy, a, b held; the field gives c, cx, cy, a, b with that distortion held;
// repeated until no parameter changes by more than 0.1 of its sigma. The first field solution (all
// parameters but --fix free) gives the starting camera. The field's image points are detected and
// the lines measured once.
#ifndef CIB_CALIBRATE_FIELD_WITH_PLUMB_H
#define CIB_CALIBRATE_FIELD_WITH_PLUMB_H

#include <string>

#include "calibrate/calibrate.h"
#include "calibrate/plumb/plumb_alternate.h"
#include "calibrate/plumb/plumb_measure.h"

namespace cib::calibrate {

struct FieldPlumbOptions {
  CalibrateOptions field;                  // every field solution (the distortion is added to its fix list)
  plumb::PlumbMeasureOptions measure;      // the lines of PLUMBDIR
  plumb::AlternationOptions alternation;   // plumb-line options, tolerance (0.1 sigma), rounds
};

// The last field solution with the final camera (distortion from the plumb lines, whose sigma,
// lines and sigma0 are in CalibrationRun::plumb), method "field+plumb", one line per round in
// CalibrationRun::alternation. Throws NotConvergedError when the rounds run out, CalibrationError
// for bad data (the plumb lines' PlumbDataError message included).
CalibrationRun CalibrateFieldWithPlumbLines(const CalibrationFolder& folder, const std::string& plumb_dir,
                                            const FieldPlumbOptions& options);

}  // namespace cib::calibrate

#endif
