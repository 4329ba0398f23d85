// The calibrated camera read out of a solved self-calibrating adjustment: the ten parameters of the
// spec's camera object, the covariance and correlations of the estimated ones, sigma0, and the
// warnings for parameters the data cannot determine (|rho| above a limit, e.g. p1 with cx, k2 with
// k3). Written as camera.json ("cib-camera/1", docs/calibration.md).
#ifndef CIB_CALIBRATE_CAMERA_SOLUTION_H
#define CIB_CALIBRATE_CAMERA_SOLUTION_H

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "adjust/adjustment.h"

namespace cib::calibrate {

// The camera parameters of the spec in the engine's order (adjust::CameraParameterNames()), and
// one of them by name (throws std::invalid_argument for an unknown name).
const std::vector<std::string>& CameraParameterNames();
double CameraParameter(const adjust::CameraIntrinsics& cam, const std::string& name);

struct CameraSolution {
  adjust::CameraIntrinsics camera;       // all ten (fixed ones at their initial values)
  std::vector<std::string> estimated;    // estimated parameter names, in CameraParameterNames() order
  std::vector<std::string> fixed;        // held
  Eigen::VectorXd sigma;                 // a-posteriori sigma of the estimated ones
  Eigen::MatrixXd covariance, correlation;
  double sigma0 = 0;
  int redundancy = 0;
  std::vector<std::string> warnings;     // poorly determined parameters and other remarks

  nlohmann::json ToJson() const;         // camera.json (without the run's extras)
};

// Reads the camera out of a solved adjustment (statistics computed: Adjustment::CameraSolution());
// correlations above max_abs_rho become warnings with the advice to fix one of the pair.
CameraSolution ExtractCameraSolution(const adjust::Adjustment& adj, double max_abs_rho = 0.9);

}  // namespace cib::calibrate

#endif
