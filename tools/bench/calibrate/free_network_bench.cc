// Field calibration with each datum and with the plumb-line alternation (docs/benchmarks.md, issue
// 8): a rendered field session (default calibration camera, every parameter present) calibrated
// with the control-point datum and as a free network with inner constraints; the camera against
// the truth and the two against each other in units of sigma; then the same field alternated with
// plumb lines of the same camera (thesis 5.4), its rounds and the final camera against the truth.
//   free_network_bench OUTDIR [IMAGES] [SEED]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "calibrate/calibrate.h"
#include "calibrate/field_with_plumb.h"
#include "calibrate/plumb/plumb_render.h"
#include "render/calibration_scenes.h"

using namespace cib;
using calibrate::CameraParameter;

namespace {

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void Summary(const char* name, const calibrate::CalibrationRun& r, double s) {
  std::printf("%s: datum %s, sigma0 %.4f, redundancy %d, RMS %.4f px, %.1f s\n", name, r.datum.c_str(), r.solution.sigma0,
              r.solution.redundancy, r.rms_px, s);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: free_network_bench OUTDIR [IMAGES] [SEED]\n");
    return 2;
  }
  const std::string out = argv[1];
  render::CalibrationPlan plan;
  plan.kind = render::CalibrationPlan::Kind::kField;
  plan.camera = render::DefaultCalibrationCamera();
  plan.images = argc > 2 ? std::atoi(argv[2]) : 20;
  plan.seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1;
  std::filesystem::remove_all(out);
  render::WriteCalibrationSession(plan, out + "/field");
  calibrate::plumb::PlumbRenderOptions lines;
  lines.rolls_deg = {0.0, 90.0, 180.0, 270.0};
  lines.seed = plan.seed;
  calibrate::plumb::RenderPlumbSession(plan.camera, lines, out + "/plumb");

  const calibrate::CalibrationFolder folder = calibrate::ReadCalibrationFolder(out + "/field");
  const std::vector<calibrate::ImagePoints> views = calibrate::DetectViews(folder);
  calibrate::CalibrateOptions control, inner;
  control.datum = calibrate::FieldDatum::kControl;
  inner.datum = calibrate::FieldDatum::kInner;
  auto t0 = std::chrono::steady_clock::now();
  const calibrate::CalibrationRun rc = calibrate::CalibrateViews(folder, views, control);
  Summary("control", rc, Seconds(t0));
  t0 = std::chrono::steady_clock::now();
  const calibrate::CalibrationRun ri = calibrate::CalibrateViews(folder, views, inner);
  Summary("inner", ri, Seconds(t0));
  std::printf("\n| parameter | truth | control: estimate ± σ | err/σ | inner: estimate ± σ | err/σ | (inner − control)/σ | σ inner / σ control |\n");
  std::printf("|---|---|---|---:|---|---:|---:|---:|\n");
  for (size_t i = 0; i < rc.solution.estimated.size(); ++i) {
    const std::string& n = rc.solution.estimated[i];
    const double t = CameraParameter(plan.camera, n), vc = CameraParameter(rc.solution.camera, n),
                 vi = CameraParameter(ri.solution.camera, n), sc = rc.solution.sigma[i], si = ri.solution.sigma[i];
    std::printf("| %s | %.6g | %.6g ± %.2g | %+.2f | %.6g ± %.2g | %+.2f | %+.3f | %.3f |\n", n.c_str(), t, vc, sc,
                (vc - t) / sc, vi, si, (vi - t) / si, (vi - vc) / si, si / sc);
  }

  // The lines solve k1, k2, p1, p2 (the thesis's choice, k3 held at round 0's value), then also k3.
  for (const std::vector<std::string>& solve :
       {std::vector<std::string>{"k1", "k2", "p1", "p2"}, std::vector<std::string>{"k1", "k2", "k3", "p1", "p2"}}) {
    calibrate::FieldPlumbOptions fp;
    fp.field.datum = calibrate::FieldDatum::kInner;
    fp.alternation.plumb.estimate = solve;
    std::string list;
    for (const std::string& n : solve) list += (list.empty() ? "" : ",") + n;
    t0 = std::chrono::steady_clock::now();
    const calibrate::CalibrationRun ra = calibrate::CalibrateFieldWithPlumbLines(folder, out + "/plumb", fp);
    std::printf("\n");
    Summary(("inner, alternated with plumb lines solving " + list).c_str(), ra, Seconds(t0));
    for (const std::string& line : ra.alternation) std::printf("    %s\n", line.c_str());
    std::printf("\n| parameter | truth | alternated: estimate ± σ | err/σ | σ from |\n|---|---|---|---:|---|\n");
    for (const std::string& n : calibrate::CameraParameterNames()) {
      const double t = CameraParameter(plan.camera, n), v = CameraParameter(ra.solution.camera, n);
      double s = 0;
      const char* from = "field";
      for (size_t i = 0; i < ra.solution.estimated.size(); ++i)
        if (ra.solution.estimated[i] == n) s = ra.solution.sigma[i];
      if (s == 0 && ra.plumb["sigma"].contains(n)) s = ra.plumb["sigma"][n].get<double>(), from = "plumb lines";
      if (s == 0) {
        std::printf("| %s | %.6g | %.6g (round 0's value) | | |\n", n.c_str(), t, v);
        continue;
      }
      std::printf("| %s | %.6g | %.6g ± %.2g | %+.2f | %s |\n", n.c_str(), t, v, s, (v - t) / s, from);
    }
  }
  return 0;
}
