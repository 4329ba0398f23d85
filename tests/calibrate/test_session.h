// Small rendered calibration sessions shared by the tests (a temporary folder per session).
#ifndef CIB_TESTS_CALIBRATE_TEST_SESSION_H
#define CIB_TESTS_CALIBRATE_TEST_SESSION_H

#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "render/calibration_scenes.h"

namespace cib::calibrate::testing {

// Renders the plan into a fresh folder under the test temp dir and returns it.
inline std::string RenderSession(const render::CalibrationPlan& plan, const std::string& name) {
  // One folder per process: ctest runs the tests of a file in parallel, several with the same plan.
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / ("cib_calib_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  render::WriteCalibrationSession(plan, dir.string());
  return dir.string();
}

inline nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// A board plan small enough for a test: the default 800 x 600 camera, few poses.
inline render::CalibrationPlan SmallBoardPlan(int poses = 8) {
  render::CalibrationPlan plan;
  plan.kind = render::CalibrationPlan::Kind::kBoard;
  plan.camera = render::DefaultCalibrationCamera();
  plan.images = poses;
  plan.noise_grey = 1.0;
  plan.seed = 7;
  return plan;
}

}  // namespace cib::calibrate::testing

#endif
