// Self-calibration results: the adjusted camera, and the sigma and correlations of the estimated
// camera parameters (the camera block is a reduced parameter block: its cofactors are in Q11).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "adjustment.h"

namespace cib::adjust {

CameraIntrinsics Adjustment::camera() const {
  CameraIntrinsics cam = project_.camera;
  CameraFromArray(intrinsics_.data(), &cam);
  return cam;
}

CameraEstimate Adjustment::CameraSolution() const {
  CameraEstimate est;
  est.camera = camera();
  if (project_.camera_estimate.empty()) return est;
  std::vector<int> locals;
  for (int k = 0; k < kCameraParameterCount; ++k)
    for (const std::string& name : project_.camera_estimate)
      if (name == CameraParameterNames()[k]) locals.push_back(k);
  const int n = static_cast<int>(locals.size());
  est.values.resize(n);
  for (int i = 0; i < n; ++i) {
    est.names.push_back(CameraParameterNames()[locals[i]]);
    est.values(i) = intrinsics_[locals[i]];
  }
  const int pi = ParamIndex(intrinsics_.data());
  if (!stats_.valid || pi < 0) return est;
  const ParamBlock& pb = params_[pi];
  est.sigma.resize(n);
  est.correlation.resize(n, n);
  for (int i = 0; i < n; ++i) {
    const int ci = pb.col[locals[i]];
    est.sigma(i) = stats_.sigma0 * std::sqrt(std::max(stats_.q_reduced(ci, ci), 0.0));
    for (int j = 0; j < n; ++j) {
      const int cj = pb.col[locals[j]];
      const double d = std::sqrt(stats_.q_reduced(ci, ci) * stats_.q_reduced(cj, cj));
      est.correlation(i, j) = i == j ? 1.0 : (d > 0.0 ? stats_.q_reduced(ci, cj) / d : 0.0);
    }
  }
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (std::abs(est.correlation(i, j)) > CameraEstimate::kHighCorrelation) {
        char line[160];
        std::snprintf(line, sizeof line, "camera: %s and %s are highly correlated (rho = %.3f)", est.names[i].c_str(),
                      est.names[j].c_str(), est.correlation(i, j));
        est.warnings.push_back(line);
      }
  return est;
}

}  // namespace cib::adjust
