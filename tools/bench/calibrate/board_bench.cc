// Rendered boards with known truth (issue 12, docs/benchmarks.md): the chessboard and the two
// circle grids, each photographed clean and like a real camera (JPEG, vignetting, over-exposure,
// photon noise: imaging_effects.h); the measurement against the truth (points found, wrong
// identities, centre error, error / the detector's sigma) and the calibration (sigma0, the extra
// image error, reprojection RMS against OpenCV's calibrateCamera on the same points, camera
// parameters within 3 sigma of the truth).
//   board_bench OUTDIR [--poses N] [--seed S]
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>

#include "support/board_truth.h"
#include "calibrate/calibrate.h"
#include "render/calibration_board.h"
#include "render/calibration_scenes.h"

using namespace cib;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: board_bench OUTDIR [--poses N] [--seed S]\n";
    return 2;
  }
  const std::string out = argv[1];
  int poses = 12;
  uint64_t seed = 1;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--poses")) poses = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--seed")) seed = std::strtoull(argv[i + 1], nullptr, 10);
  }
  struct Board {
    const char* name;
    const char* json;
    bool symmetric;
  };
  const Board boards[] = {
      {"chessboard 9x6", R"({"pattern": "chessboard", "inner_corners": [9, 6], "square": 0.03})", false},
      {"circles 7x5", R"({"pattern": "circles", "grid": [7, 5], "spacing": 0.04, "diameter": 0.02})", true},
      {"asymmetric circles 4x11", R"({"pattern": "asymmetric_circles", "grid": [4, 11], "spacing": 0.02, "diameter": 0.012})", false}};
  render::ImagingEffects real;
  real.jpeg_quality = 85, real.vignetting = 0.35, real.exposure = 1.3, real.shot_noise = 0.3;
  std::printf("| board | frames | points found | wrong identities | centre error RMS (px) | error / sigma | sigma0 (detector's sigmas alone) | extra image error (px) | RMS ours (px) | RMS OpenCV, same points (px) | parameters within 3 sigma of the truth |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
  int failures = 0;
  for (const Board& b : boards) {
    for (const bool realistic : {false, true}) {
      render::CalibrationPlan plan;
      plan.camera = render::DefaultCalibrationCamera(true);
      plan.images = poses;
      plan.seed = seed;
      plan.board = nlohmann::json::parse(b.json);
      if (realistic) plan.effects = real;
      const std::string dir = out + "/" + std::string(b.name).substr(0, std::string(b.name).find(' ')) +
                              (plan.board["pattern"] == "asymmetric_circles" ? "-asym" : "") + (realistic ? "-real" : "-clean");
      render::WriteCalibrationSession(plan, dir);
      const calibrate::CalibrationFolder folder = calibrate::ReadCalibrationFolder(dir);
      const std::vector<calibrate::ImagePoints> views = calibrate::DetectViews(folder);
      const int n = static_cast<int>(render::CalibrationBoardFromJson(plan.board)->Points().size());
      const cib::testing::BoardAcceptance a = cib::testing::CompareWithTruth(dir + "/truth.json", views, b.symmetric, n);
      const calibrate::CalibrationRun run = calibrate::CalibrateViews(folder, views, calibrate::CalibrateOptions{});
      const calibrate::CameraSolution& s = run.solution;
      int within = 0;
      for (size_t i = 0; i < s.estimated.size(); ++i)
        within += std::abs(calibrate::CameraParameter(s.camera, s.estimated[i]) - calibrate::CameraParameter(plan.camera, s.estimated[i])) <=
                  3.0 * s.sigma[i];
      failures += within < static_cast<int>(s.estimated.size()) || a.wrong > 0;
      std::printf("| %s | %s | %d/%d (%.1f %%) | %d | %.4f | %.2f | %.3f (%.3f) | %.4f | %.4f | %.4f | %d of %zu |\n", b.name,
                  realistic ? "JPEG 85, vignetting 0.35, exposure 1.3, shot noise 0.3" : "clean (noise 1, blur 0.5)", a.found,
                  a.in_frame, 100.0 * a.coverage(), a.wrong, a.rms_px, a.rms_ratio, s.sigma0, run.sigma0_detector,
                  run.extra_sigma_px, run.rms_px, run.opencv ? run.opencv->rms_px : 0.0, within, s.estimated.size());
    }
  }
  return failures ? 1 : 0;
}
