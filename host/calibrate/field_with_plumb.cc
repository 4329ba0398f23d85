// The field calibration alternated with plumb lines: see field_with_plumb.h.
#include "calibrate/field_with_plumb.h"

#include <algorithm>
#include <cstdio>

#include "calibrate/plumb/plumb_io.h"

namespace cib::calibrate {

CalibrationRun CalibrateFieldWithPlumbLines(const CalibrationFolder& folder, const std::string& plumb_dir,
                                            const FieldPlumbOptions& options) {
  if (folder.kind != "field") throw CalibrationError("--plumb: only the field method alternates with plumb lines");
  const std::vector<ImagePoints> views = DetectViews(folder);
  std::vector<plumb::MeasuredLine> lines;
  try {
    const std::vector<plumb::ImageLines> images = plumb::MeasurePlumbFolder(plumb_dir, options.measure);
    for (const plumb::ImageLines& im : images)
      if (im.width != folder.nominal.width || im.height != folder.nominal.height)
        throw CalibrationError("--plumb: " + im.image + " is " + std::to_string(im.width) + " x " +
                               std::to_string(im.height) + " px, the field's camera " +
                               std::to_string(folder.nominal.width) + " x " + std::to_string(folder.nominal.height) +
                               ": photograph the plumb lines with the same camera and setting");
    lines = plumb::AllLines(images);
  } catch (const CalibrationError&) {
    throw;
  } catch (const std::exception& e) {
    throw CalibrationError(std::string("--plumb: ") + e.what());
  }

  // Starting camera: the field alone.
  const CalibrationRun first = CalibrateViews(folder, views, options.field);
  CalibrateOptions held = options.field;
  for (const char* n : {"k1", "k2", "k3", "p1", "p2"})
    if (std::find(held.fix.begin(), held.fix.end(), n) == held.fix.end()) held.fix.push_back(n);
  CalibrationRun last;
  const plumb::FieldCalibration field = [&](const adjust::CameraIntrinsics& camera) {
    held.initial_camera = camera;
    last = CalibrateViews(folder, views, held);
    plumb::FieldStep step;
    step.camera = last.solution.camera;
    for (size_t i = 0; i < last.solution.estimated.size(); ++i)
      step.sigma[last.solution.estimated[i]] = last.solution.sigma[i];
    return step;
  };
  plumb::AlternationResult res;
  try {
    res = plumb::AlternatePlumbAndField(first.solution.camera, lines, field, options.alternation);
  } catch (const plumb::PlumbDataError& e) {
    throw CalibrationError(std::string("--plumb: ") + e.what());
  }
  last.method = "field+plumb";
  char buf[200];
  std::snprintf(buf, sizeof buf, "round 0: the field alone (all parameters but --fix), sigma0 %.3f", first.solution.sigma0);
  last.alternation.push_back(buf);
  for (const std::string& h : res.history) last.alternation.push_back(h);
  last.plumb = plumb::PlumbSolutionToJson(res.plumb);
  last.plumb.erase("camera");  // the camera is the run's
  for (const std::string& w : res.plumb.warnings) last.warnings.push_back("plumb lines: " + w);
  if (!res.converged)
    throw NotConvergedError("the plumb-line / field alternation did not converge in " + std::to_string(res.rounds) +
                            " rounds (" + res.history.back() + ")");
  return last;
}

}  // namespace cib::calibrate
