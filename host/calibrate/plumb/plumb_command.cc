// Entry points of the plumb-line commands: see plumb_command.h.
#include "calibrate/plumb/plumb_command.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "adjust/project.h"
#include "calibrate/plumb/plumb_adjust.h"
#include "calibrate/plumb/plumb_io.h"
#include "calibrate/plumb/plumb_report.h"

namespace cib::calibrate::plumb {

namespace {
constexpr int kOk = 0, kNotConverged = 1, kInvalid = 2;  // host/cli/commands.h exit codes
}

adjust::CameraIntrinsics DefaultPlumbCamera() {
  adjust::CameraIntrinsics c;
  c.width = 1280;
  c.height = 1024;
  c.c = 1400.0;
  c.cx = 641.3;
  c.cy = 509.8;
  c.k1 = -2.2e-8;  // px^-2: -11.7 px at the half-diagonal (820 px)
  c.k2 = 4.0e-15;  // px^-4: +1.5 px there
  c.p1 = 6.0e-7;   // px^-1
  c.p2 = -4.0e-7;
  return c;
}

int RunRenderPlumb(const std::string& out_dir, const std::string& camera_path, const PlumbRenderOptions& options,
                   std::ostream& out, std::ostream& err) {
  if (out_dir.empty()) {
    err << "cib render: --out: an output folder is required\n";
    return kInvalid;
  }
  const std::string problem = options.Check();
  if (!problem.empty()) {
    err << "cib render: " << problem << "\n";
    return kInvalid;
  }
  try {
    const adjust::CameraIntrinsics cam = camera_path.empty() ? DefaultPlumbCamera() : ReadCameraFile(camera_path);
    const auto images = RenderPlumbSession(cam, options, out_dir);
    out << "rendered " << images.size() << " plumb-line images of " << options.lines_per_image << " lines into "
        << out_dir << " (truth: plumb_truth.json)\n";
    return kOk;
  } catch (const std::exception& e) {
    err << "cib render: " << e.what() << "\n";
    return kInvalid;
  }
}

int RunCalibratePlumb(const CalibratePlumbArgs& args, std::ostream& out, std::ostream& err) {
  namespace fs = std::filesystem;
  if (args.dir.empty()) {
    err << "cib calibrate plumb: DIR: a folder of plumb-line images is required\n";
    return kInvalid;
  }
  if (args.camera_path.empty()) {
    err << "cib calibrate plumb: --camera: a camera file is required (cib-project/1 or JSON with \"camera\"): plumb "
           "lines cannot determine c, cx, cy, which are held at its values\n";
    return kInvalid;
  }
  PlumbAdjustOptions opt;
  if (!args.estimate.empty()) opt.estimate = args.estimate;
  for (const auto& f : args.fix) {
    if (std::find(PlumbParameterNames().begin(), PlumbParameterNames().end(), f) == PlumbParameterNames().end()) {
      err << "cib calibrate plumb: --fix: \"" << f << "\" is not one of k1, k2, k3, p1, p2\n";
      return kInvalid;
    }
    opt.estimate.erase(std::remove(opt.estimate.begin(), opt.estimate.end(), f), opt.estimate.end());
  }
  opt.drop_bent_lines = !args.keep_bent;
  for (const std::string& problem : {opt.Check(), args.measure.Check()})
    if (!problem.empty()) {
      err << "cib calibrate plumb: " << problem << "\n";
      return kInvalid;
    }
  try {
    adjust::CameraIntrinsics cam = ReadCameraFile(args.camera_path);
    if (args.from_zero) cam.k1 = cam.k2 = cam.k3 = cam.p1 = cam.p2 = 0.0;
    const std::vector<ImageLines> images = MeasurePlumbFolder(args.dir, args.measure);
    for (const auto& im : images) {
      if (im.width != cam.width || im.height != cam.height) {
        err << "cib calibrate plumb: " << im.image << ": " << im.width << " x " << im.height
            << " px, but the camera is " << cam.width << " x " << cam.height << "\n";
        return kInvalid;
      }
      size_t points = 0;
      for (const auto& l : im.lines) points += l.points.size();
      out << im.image << ": " << im.lines.size() << " lines (" << im.polarity << "), " << points
          << " centroids, image noise " << im.noise_grey << " grey\n";
      for (const auto& w : im.warnings) err << "cib calibrate plumb: " << w << "\n";
    }
    const std::vector<MeasuredLine> lines = AllLines(images);
    const PlumbSolution sol = AdjustPlumbLines(cam, lines, opt);
    const std::string out_dir = args.out_dir.empty() ? (fs::path(args.dir) / "calibration").string() : args.out_dir;
    fs::create_directories(out_dir);
    const std::string out_path = (fs::path(out_dir) / "camera.json").string();
    std::ofstream(out_path) << PlumbSolutionToJson(sol).dump(1) << "\n";
    WritePlumbReport(sol, lines, out_dir);
    for (const auto& name : sol.estimated) {
      double v = 0;
      if (name == "k1") v = sol.camera.k1;
      if (name == "k2") v = sol.camera.k2;
      if (name == "k3") v = sol.camera.k3;
      if (name == "p1") v = sol.camera.p1;
      if (name == "p2") v = sol.camera.p2;
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s = %.6e +- %.2e\n", name.c_str(), v, sol.sigma.at(name));
      out << buf;
    }
    char buf[160];
    std::snprintf(buf, sizeof buf, "sigma0 %.3f, %d centroids on %zu lines, redundancy %d; c, cx, cy, a, b held fixed\n",
                  sol.sigma0, sol.observations, lines.size(), sol.redundancy);
    out << buf;
    for (const auto& w : sol.warnings) err << "cib calibrate plumb: warning: " << w << "\n";
    out << "wrote " << out_path << " and the report in " << out_dir << "\n";
    return sol.converged ? kOk : kNotConverged;
  } catch (const PlumbDataError& e) {
    err << "cib calibrate plumb: " << e.what() << "\n";
    return kInvalid;
  } catch (const adjust::InputError& e) {
    err << "cib calibrate plumb: " << args.camera_path << ": " << e.what() << "\n";
    return kInvalid;
  } catch (const std::exception& e) {
    err << "cib calibrate plumb: " << e.what() << "\n";
    return kInvalid;
  }
}

}  // namespace cib::calibrate::plumb
