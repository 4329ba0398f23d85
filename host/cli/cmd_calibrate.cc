// `cib calibrate METHOD DIR [--out DIR] [--fix k3,p1,...] [--control FILE] [--sigma-px S]`: camera
// calibration in the adjustment's own camera model (docs/calibration.md). METHOD:
//   board   a ChArUco board photographed from several poses (its corners are fixed control points)
//   field   a 3D test field of coded targets (free points, datum from control points)
//   plumb   straight lines (the plumb-line method: wired in by its own part, see kMethods below)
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
#include "commands.h"

namespace {

struct CalibrateArgs {
  std::string method, dir, out, fix, control;
  double sigma_px = 0.05;
  bool quiet = false;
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
  if (!(opt.sigma_px > 0)) throw CalibrationError("--sigma-px: must be positive");
  const CalibrationRun run = Calibrate(folder, opt);
  const std::string out = args.out.empty() ? args.dir + "/calibration" : args.out;
  WriteCalibrationReport(run, out);
  if (!args.quiet) {
    std::cout << CalibrationReportText(run);
    std::cout << "written " << out << "/camera.json, report.txt, residuals.png, distortion.png\n";
  }
  return cib::cli::kExitOk;
}

// The calibration methods by name. PLUMB-LINE HOOK: the plumb-line part adds its entry here, e.g.
//   {"plumb", [](const CalibrateArgs& a) { return RunPlumb(a); }},
// with RunPlumb (in this file) calling its host/calibrate/plumb_*.h entry point on a.dir with
// a.fix / a.out / a.sigma_px, writing the same camera.json / report files, and throwing
// cib::calibrate::CalibrationError for bad data (e.g. lines that are not straight).
const std::map<std::string, std::function<int(const CalibrateArgs&)>>& Methods() {
  static const std::map<std::string, std::function<int(const CalibrateArgs&)>> kMethods = {
      {"board", RunBoardOrField},
      {"field", RunBoardOrField},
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
  cmd->add_option("--sigma-px", args->sigma_px, "a-priori sigma of an image point (px, default 0.05)");
  cmd->add_flag("--quiet", args->quiet, "print nothing but errors");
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
