// Entry points of the plumb-line commands, with plain arguments so that any command line can wire
// them (`cib render --calibration plumb` in host/cli/cmd_render.cc, `cib calibrate plumb DIR` in
// host/cli/cmd_calibrate.cc). They print a
// summary on `out`, one-line messages on `err`, and return the process exit status: 0 done, 1 the
// adjustment did not converge (result still written), 2 invalid input or data that cannot
// determine the distortion (the message says what to photograph differently).
#ifndef CIB_CALIBRATE_PLUMB_PLUMB_COMMAND_H
#define CIB_CALIBRATE_PLUMB_PLUMB_COMMAND_H

#include <ostream>
#include <string>
#include <vector>

#include "adjust/camera_model.h"
#include "calibrate/plumb/plumb_measure.h"
#include "calibrate/plumb/plumb_render.h"

namespace cib::calibrate::plumb {

// The camera rendered without --camera: 1280 x 1024 px, c = 1400 px (the thesis's simulated
// camera), barrel distortion (-11 px at the half-diagonal) and decentring.
adjust::CameraIntrinsics DefaultPlumbCamera();

// Renders a plumb-line session into out_dir with the camera of camera_path (empty: the default).
int RunRenderPlumb(const std::string& out_dir, const std::string& camera_path, const PlumbRenderOptions& options,
                   std::ostream& out, std::ostream& err);

struct CalibratePlumbArgs {
  std::string dir;                   // folder of plumb-line images
  std::string camera_path;           // cib-project/1 or any JSON with "camera": c, cx, cy, a, b held fixed
  std::string out_dir;               // camera.json (cib-camera/1) and the report; empty: DIR/calibration
  std::vector<std::string> estimate; // empty: k1, k2, p1, p2
  std::vector<std::string> fix;      // removed from estimate
  bool from_zero = false;            // start from zero distortion instead of the camera file's
  bool keep_bent = false;            // keep lines that are not straight (only warn)
  PlumbMeasureOptions measure;
};
// Measures the lines of args.dir, adjusts them and writes the result and the report.
int RunCalibratePlumb(const CalibratePlumbArgs& args, std::ostream& out, std::ostream& err);

}  // namespace cib::calibrate::plumb

#endif
