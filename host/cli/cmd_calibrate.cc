// `cib calibrate METHOD DIR [--out DIR] [--fix k3,p1,...] [--control FILE] [--sigma-px S]`: camera
// calibration in the adjustment's own camera model (docs/calibration.md). METHOD:
//   board   a ChArUco board photographed from several poses (its corners are fixed control points)
//   field   a 3D test field of coded targets (free points; datum from control points, or a free
//           network with inner constraints: --datum auto|control|inner); with --plumb PLUMBDIR
//           alternated with the plumb lines of PLUMBDIR until nothing changes (thesis 5.4)
//   plumb   straight lines: the distortion only, c, cx, cy, a, b held at --camera's values
//           (host/calibrate/plumb/plumb_command.h)
// Writes DIR/calibration (or --out): camera.json, report.txt, residuals.png, distortion.png.
// Exit 0 calibrated, 1 not converged, 2 bad data or input (one line saying what to photograph or
// fix differently).
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "calibrate/calibrate.h"
#include "calibrate/calibration_report.h"
#include "calibrate/field_with_plumb.h"
#include "calibrate/plumb/plumb_command.h"
#include "commands.h"

namespace {

struct CalibrateArgs {
  std::string method, dir, out, fix, control;
  std::string datum = "auto", plumb_dir;  // field only
  double sigma_px = 0.05;
  bool sigma_given = false;
  bool quiet = false;
  // plumb only
  std::string camera_path, estimate;
  bool from_zero = false, keep_bent = false;
  cib::calibrate::plumb::PlumbMeasureOptions measure;
};

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// board and field: detection, checks, the self-calibrating adjustment, the report.
int RunBoardOrField(const CalibrateArgs& args) {
  using namespace cib::calibrate;
  const CalibrationFolder folder = ReadCalibrationFolder(args.dir);
  if (folder.kind != args.method)
    throw CalibrationError(args.dir + "/calibration.json: kind is \"" + folder.kind + "\", not \"" + args.method + "\"");
  CalibrateOptions opt;
  opt.fix = SplitList(args.fix);
  opt.control_path = args.control;
  opt.sigma_px = args.sigma_px;
  opt.detector_sigma = !args.sigma_given;  // --sigma-px: one sigma for every point
  opt.datum = ParseFieldDatum(args.datum);
  if (!(opt.sigma_px > 0)) throw CalibrationError("--sigma-px: must be positive");
  if (folder.kind != "field" && (args.datum != "auto" || !args.plumb_dir.empty()))
    throw CalibrationError(std::string(args.datum != "auto" ? "--datum" : "--plumb") + ": only for the field method");
  CalibrationRun run;
  if (args.plumb_dir.empty()) {
    run = Calibrate(folder, opt);
  } else {
    FieldPlumbOptions fp;
    fp.field = opt;
    fp.measure = args.measure;
    if (!args.estimate.empty()) fp.alternation.plumb.estimate = SplitList(args.estimate);
    fp.alternation.plumb.drop_bent_lines = !args.keep_bent;
    for (const std::string& problem : {fp.alternation.plumb.Check(), fp.measure.Check()})
      if (!problem.empty()) throw CalibrationError(problem);
    run = CalibrateFieldWithPlumbLines(folder, args.plumb_dir, fp);
  }
  const std::string out = args.out.empty() ? args.dir + "/calibration" : args.out;
  WriteCalibrationReport(run, out);
  if (!args.quiet) {
    std::cout << CalibrationReportText(run);
    std::cout << "written " << out << "/camera.json, report.txt, residuals.png, distortion.png\n";
  }
  return cib::cli::kExitOk;
}

// plumb: the lines measured and adjusted for the distortion (host/calibrate/plumb/), written like
// board and field into DIR/calibration (or --out).
int RunPlumb(const CalibrateArgs& args) {
  cib::calibrate::plumb::CalibratePlumbArgs p;
  p.dir = args.dir;
  p.camera_path = args.camera_path;
  p.out_dir = args.out;
  p.estimate = SplitList(args.estimate);
  p.fix = SplitList(args.fix);
  p.from_zero = args.from_zero;
  p.keep_bent = args.keep_bent;
  p.measure = args.measure;
  std::ostringstream quiet;
  return cib::calibrate::plumb::RunCalibratePlumb(p, args.quiet ? static_cast<std::ostream&>(quiet) : std::cout, std::cerr);
}

// The calibration methods by name.
const std::map<std::string, std::function<int(const CalibrateArgs&)>>& Methods() {
  static const std::map<std::string, std::function<int(const CalibrateArgs&)>> kMethods = {
      {"board", RunBoardOrField},
      {"field", RunBoardOrField},
      {"plumb", RunPlumb},
  };
  return kMethods;
}

cib::cli::CommandRegistrar reg("calibrate", [](CLI::App& app) -> cib::cli::RunFn {
  auto args = std::make_shared<CalibrateArgs>();
  auto* cmd = app.add_subcommand("calibrate", "calibrate the camera from board, field (or plumb-line) photographs");
  cmd->add_option("method", args->method, "board, field or plumb")->required();
  cmd->add_option("dir", args->dir, "folder with calibration.json and the photographs")->required();
  cmd->add_option("--out", args->out, "output folder (default DIR/calibration)");
  cmd->add_option("--fix", args->fix, "camera parameters to hold at their initial values, e.g. k3,p1");
  cmd->add_option("--control", args->control, "field: control points (JSON list of id, X, Y, Z, sigma)");
  cmd->add_option("--sigma-px", args->sigma_px,
                  "a-priori sigma of every image point (px); default: the detector's own sigma of each point "
                  "(chessboard, circle grids), 0.05 for the others")
      ->each([args](const std::string&) { args->sigma_given = true; });
  cmd->add_option("--datum", args->datum,
                  "field: control (>= 3 control points), inner (free network, inner constraints) or auto (default: "
                  "inner with fewer than 3 control points)");
  cmd->add_option("--plumb", args->plumb_dir,
                  "field: folder of plumb-line images of the same camera; alternate the distortion from them with "
                  "the field's c, cx, cy, a, b until nothing changes (thesis 5.4)");
  cmd->add_flag("--quiet", args->quiet, "print nothing but errors");
  cmd->add_option("--camera", args->camera_path, "plumb: camera whose c, cx, cy, a, b are held fixed (required)");
  cmd->add_option("--estimate", args->estimate, "plumb, field --plumb: distortion parameters the lines solve (default k1,k2,p1,p2)");
  cmd->add_flag("--from-zero", args->from_zero, "plumb: start from zero distortion instead of the camera's");
  cmd->add_flag("--keep-bent", args->keep_bent, "plumb: keep lines that are not straight (only warn)");
  cmd->add_option("--polarity", args->measure.polarity, "plumb: dark, bright or auto");
  cmd->add_option("--step", args->measure.step_px, "plumb: spacing of the centroids along a line (px)");
  cmd->add_option("--max-width", args->measure.max_width_px, "plumb: widest line expected (px)");
  return [args]() -> int {
    const auto it = Methods().find(args->method);
    if (it == Methods().end()) {
      std::cerr << "cib calibrate: method: \"" << args->method << "\" is not available (";
      for (auto m = Methods().begin(); m != Methods().end(); ++m) std::cerr << (m == Methods().begin() ? "" : ", ") << m->first;
      std::cerr << ")\n";
      return cib::cli::kExitInvalidInput;
    }
    try {
      return it->second(*args);
    } catch (const cib::calibrate::NotConvergedError& e) {
      std::cerr << "cib calibrate: " << e.what() << "\n";
      return cib::cli::kExitNotConverged;
    } catch (const cib::calibrate::CalibrationError& e) {
      std::cerr << "cib calibrate: " << e.what() << "\n";
      return cib::cli::kExitInvalidInput;
    } catch (const std::exception& e) {  // adjust::InputError (e.g. no datum), render::SceneError (board design)
      std::cerr << "cib calibrate: " << e.what() << "\n";
      return cib::cli::kExitInvalidInput;
    }
  };
});

}  // namespace
