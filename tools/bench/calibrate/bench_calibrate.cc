// Acceptance figures of issue 8 on rendered sessions with a known camera (every parameter of the
// model present): for board and field, barrel and pincushion, each recovered parameter against the
// truth in units of its sigma, sigma0 against the detector's actual image error, and (board) the
// reprojection RMS of ours against OpenCV's calibrateCamera (standard 5-parameter model) on the same
// points.
//   cib_calibrate_bench OUTDIR [--camera FILE] [--board-poses N] [--field-images N] [--noise G] [--seed S]
// Each session and its calibration stay in OUTDIR/<method>-<lens>/ (camera.json, report).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "calibrate/calibrate.h"
#include "calibrate/calibration_report.h"
#include "render/calibration_scenes.h"
#include "render/scene_io.h"

using namespace cib;

namespace {

double DetectionRms(const std::string& dir, const calibrate::CalibrationRun& run) {
  std::ifstream in(dir + "/truth.json");
  const nlohmann::json truth = nlohmann::json::parse(in);
  std::map<std::pair<std::string, std::string>, cv::Point2d> exact;
  for (const auto& o : truth["observations"]) exact[{o["image"], o["point"]}] = {o["u"].get<double>(), o["v"].get<double>()};
  double ss = 0;
  int n = 0;
  for (const auto& v : run.views)
    for (size_t i = 0; i < v.points.size(); ++i) {
      const auto it = exact.find({v.image, v.points[i]});
      if (it == exact.end()) continue;  // found although the truth calls it hidden (e.g. > 70 deg oblique)
      const cv::Point2d d = v.uv[i] - it->second;
      ss += d.dot(d);
      n += 2;
    }
  return std::sqrt(ss / n);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: cib_calibrate_bench OUTDIR [--camera FILE] [--board-poses N] [--field-images N] [--noise G] [--seed S]\n";
    return 2;
  }
  const std::string out = argv[1];
  std::string camera_file;
  int board_poses = 16, field_images = 20;
  double noise = 1.0;
  uint64_t seed = 1;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--camera")) camera_file = argv[i + 1];
    else if (!std::strcmp(argv[i], "--board-poses")) board_poses = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--field-images")) field_images = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--noise")) noise = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--seed")) seed = std::strtoull(argv[i + 1], nullptr, 10);
  }
  int failures = 0;
  std::printf("| session | images | points | sigma0 | sigma0 x sigma_px (px) | actual detector error (px) | RMS ours (px) | RMS OpenCV (px) | parameters within 3 sigma | worst |err|/sigma |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---|---:|\n");
  std::string tables;
  for (const char* method : {"board", "field"}) {
    for (const bool barrel : {true, false}) {
      render::CalibrationPlan plan;
      plan.kind = std::string(method) == "board" ? render::CalibrationPlan::Kind::kBoard : render::CalibrationPlan::Kind::kField;
      plan.camera = render::DefaultCalibrationCamera(barrel);
      if (!camera_file.empty()) {
        std::ifstream in(camera_file);
        nlohmann::json j = nlohmann::json::parse(in);
        if (j.contains("camera")) j = j["camera"];
        plan.camera = render::CameraFromJson(j, "camera");
        if (!barrel) plan.camera.k1 = -plan.camera.k1, plan.camera.k2 = -plan.camera.k2, plan.camera.k3 = -plan.camera.k3;
      }
      plan.images = plan.kind == render::CalibrationPlan::Kind::kBoard ? board_poses : field_images;
      plan.noise_grey = noise;
      plan.seed = seed;
      const std::string name = std::string(method) + "-" + (barrel ? "barrel" : "pincushion");
      const std::string dir = out + "/" + name;
      std::filesystem::remove_all(dir);
      render::WriteCalibrationSession(plan, dir);
      calibrate::CalibrateOptions opt;
      const calibrate::CalibrationRun run = calibrate::Calibrate(calibrate::ReadCalibrationFolder(dir), opt);
      calibrate::WriteCalibrationReport(run, dir + "/calibration");
      const calibrate::CameraSolution& s = run.solution;
      int within = 0;
      double worst = 0;
      char line[512];
      tables += "\n" + name + ":\n\n| parameter | truth | estimate | sigma | error / sigma |\n|---|---:|---:|---:|---:|\n";
      for (size_t i = 0; i < s.estimated.size(); ++i) {
        const std::string& n = s.estimated[i];
        const double t = calibrate::CameraParameter(plan.camera, n), e = calibrate::CameraParameter(s.camera, n);
        const double z = (e - t) / s.sigma[i];
        within += std::abs(z) <= 3.0;
        worst = std::max(worst, std::abs(z));
        std::snprintf(line, sizeof line, "| %s | %.6g | %.6g | %.3g | %+.2f |\n", n.c_str(), t, e, s.sigma[i], z);
        tables += line;
      }
      for (const std::string& n : s.fixed) {
        std::snprintf(line, sizeof line, "| %s | %.6g | %.6g (held) | | |\n", n.c_str(), calibrate::CameraParameter(plan.camera, n),
                      calibrate::CameraParameter(s.camera, n));
        tables += line;
      }
      if (within != static_cast<int>(s.estimated.size())) ++failures;
      const double actual = DetectionRms(dir, run);
      std::printf("| %s | %zu | %d | %.3f | %.4f | %.4f | %.4f | %s | %d of %zu | %.2f |\n", name.c_str(), run.views.size(),
                  run.observations, s.sigma0, s.sigma0 * opt.sigma_px, actual, run.rms_px,
                  run.opencv ? std::to_string(run.opencv->rms_px).substr(0, 6).c_str() : "-", within, s.estimated.size(), worst);
      std::fflush(stdout);
    }
  }
  std::printf("%s", tables.c_str());
  return failures ? 1 : 0;
}
