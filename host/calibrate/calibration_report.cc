#include "calibrate/calibration_report.h"

#include "calibrate/plumb/plumb_report.h"  // DistortionFigure

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace cib::calibrate {

namespace {

// Every image point's reprojection residual over the frame (all views in one panel, magnified).
plot::Figure ResidualFigure(const CalibrationRun& run) {
  const auto& cam = run.solution.camera;
  double rmax = 1e-9;
  for (const auto& res : run.residuals)
    for (const auto& r : res) rmax = std::max(rmax, std::hypot(r.x, r.y));
  const double gain = 0.04 * cam.width / rmax;  // the largest residual is drawn 4 % of the width long
  char title[200];
  std::snprintf(title, sizeof title,
                "reprojection residuals (%s, %d points, RMS %.4f px; the longest, %.3f px, drawn 4 %% of the width)",
                run.kind.c_str(), run.observations, run.rms_px, rmax);
  const double aspect = static_cast<double>(cam.height) / std::max(1, cam.width);
  plot::Figure f(title, 1000, static_cast<int>(std::clamp(1000 * aspect + 90, 300.0, 4000.0)));
  plot::Axes& a = f.Add("", "u (px)", "v (px)");
  a.y_down = a.equal_aspect = true;
  a.x_range = plot::Range{0, static_cast<double>(std::max(1, cam.width))};
  a.y_range = plot::Range{0, static_cast<double>(std::max(1, cam.height))};
  plot::Series& v = a.Vectors("", {}, {}, {}, {});
  for (size_t k = 0; k < run.views.size() && k < run.residuals.size(); ++k)
    for (size_t i = 0; i < run.views[k].uv.size() && i < run.residuals[k].size(); ++i) {
      v.x.push_back(run.views[k].uv[i].x), v.y.push_back(run.views[k].uv[i].y);
      v.dx.push_back(run.residuals[k][i].x * gain), v.dy.push_back(run.residuals[k][i].y * gain);
    }
  return f;
}

plot::Figure CameraDistortionFigure(const CalibrationRun& run) {
  const auto& c = run.solution.camera;
  const double rmax = std::hypot(std::max(c.cx, c.width - 1 - c.cx), std::max(c.cy, c.height - 1 - c.cy));
  const CameraSolution& s = run.solution;
  return plumb::DistortionFigure("distortion against the radius, to the frame corner (" + run.kind + ")",
                                 plumb::MakeDistortionCurve(c, rmax, s.estimated, s.sigma, s.correlation));
}

}  // namespace

std::string CalibrationReportText(const CalibrationRun& run) {
  const CameraSolution& s = run.solution;
  std::ostringstream o;
  char line[256];
  std::snprintf(line, sizeof line, "camera calibration (%s): %zu images, %d image points, %d iterations\n",
                run.method.empty() ? run.kind.c_str() : run.method.c_str(), run.views.size(), run.observations,
                run.solve.iterations);
  o << line;
  if (run.datum == "inner" || run.datum == "inner+distances")
    o << "datum: free network, inner constraints over the targets' approximate coordinates ("
      << (run.datum == "inner" ? "7: the scale is theirs" : "6: the scale from the distances")
      << "); the camera does not depend on the datum\n";
  else if (run.datum == "control")
    o << "datum: control points\n";
  for (const std::string& a : run.alternation) o << "plumb-line alternation: " << a << "\n";
  std::snprintf(line, sizeof line, "sigma0 %.4f (a-priori image sigma %.4f px), redundancy %d, reprojection RMS %.4f px\n",
                s.sigma0, run.sigma_px, s.redundancy, run.rms_px);
  o << line;
  if (run.opencv) {
    std::snprintf(line, sizeof line, "OpenCV calibrateCamera (5 parameters) on the same points: RMS %.4f px\n", run.opencv->rms_px);
    o << line;
  }
  o << "\nparameter        value            sigma\n";
  for (const std::string& n : CameraParameterNames()) {
    const auto it = std::find(s.estimated.begin(), s.estimated.end(), n);
    if (it == s.estimated.end() && run.plumb.contains("sigma") && run.plumb["sigma"].contains(n)) {
      std::snprintf(line, sizeof line, "%-6s %18.10g   %.3g (plumb lines)\n", n.c_str(), CameraParameter(s.camera, n),
                    run.plumb["sigma"][n].get<double>());
    } else if (it == s.estimated.end()) {
      std::snprintf(line, sizeof line, "%-6s %18.10g   (held)\n", n.c_str(), CameraParameter(s.camera, n));
    } else {
      std::snprintf(line, sizeof line, "%-6s %18.10g   %.3g\n", n.c_str(), CameraParameter(s.camera, n), s.sigma[it - s.estimated.begin()]);
    }
    o << line;
  }
  o << "\ncorrelations of the estimated camera parameters\n      ";
  for (const std::string& n : s.estimated) {
    std::snprintf(line, sizeof line, "%7s", n.c_str());
    o << line;
  }
  o << "\n";
  for (size_t i = 0; i < s.estimated.size(); ++i) {
    std::snprintf(line, sizeof line, "%-6s", s.estimated[i].c_str());
    o << line;
    for (size_t j = 0; j < s.estimated.size(); ++j) {
      std::snprintf(line, sizeof line, "%7.3f", s.correlation(i, j));
      o << line;
    }
    o << "\n";
  }
  if (!s.warnings.empty() || !run.warnings.empty()) o << "\nwarnings\n";
  for (const std::string& w : run.warnings) o << "  " << w << "\n";
  for (const std::string& w : s.warnings) o << "  " << w << "\n";
  return o.str();
}

std::vector<std::string> WriteCalibrationReport(const CalibrationRun& run, const std::string& dir, unsigned plot_formats) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  std::vector<std::string> files;
  const std::string cam = (fs::path(dir) / "camera.json").string();
  std::ofstream(cam) << run.ToJson().dump(1) << "\n";
  files.push_back(cam);
  const std::string txt = (fs::path(dir) / "report.txt").string();
  std::ofstream(txt) << CalibrationReportText(run);
  files.push_back(txt);
  for (const std::string& w : plot::Write(ResidualFigure(run), (fs::path(dir) / "residuals").string(), plot_formats))
    files.push_back(w);
  for (const std::string& w :
       plot::Write(CameraDistortionFigure(run), (fs::path(dir) / "distortion").string(), plot_formats))
    files.push_back(w);
  return files;
}

}  // namespace cib::calibrate
