#include "calibrate/camera_solution.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace cib::calibrate {

using nlohmann::json;

const std::vector<std::string>& CameraParameterNames() {
  static const std::vector<std::string> names(adjust::CameraParameterNames(),
                                              adjust::CameraParameterNames() + adjust::kCameraParameterCount);
  return names;
}

double CameraParameter(const adjust::CameraIntrinsics& cam, const std::string& name) {
  const int k = adjust::CameraParameterIndex(name.c_str());
  if (k < 0) throw std::invalid_argument("unknown camera parameter " + name);
  double intr[adjust::kCameraParameterCount];
  adjust::CameraToArray(cam, intr);
  return intr[k];
}

CameraSolution ExtractCameraSolution(const adjust::Adjustment& adj, double max_abs_rho) {
  const adjust::CameraEstimate est = adj.CameraSolution();
  CameraSolution s;
  s.camera = est.camera;
  s.sigma0 = adj.statistics().sigma0;
  s.redundancy = adj.statistics().redundancy;
  s.estimated = est.names;
  const std::vector<std::string>& names = s.estimated;
  for (const std::string& n : CameraParameterNames())
    if (std::find(names.begin(), names.end(), n) == names.end()) s.fixed.push_back(n);
  const int m = static_cast<int>(names.size());
  s.sigma = est.sigma.size() == m ? est.sigma : Eigen::VectorXd::Zero(m);
  s.correlation = est.correlation.rows() == m ? est.correlation : Eigen::MatrixXd::Identity(m, m);
  s.covariance = s.sigma.asDiagonal() * s.correlation * s.sigma.asDiagonal();
  for (int i = 0; i < m; ++i)
    for (int j = i + 1; j < m; ++j)
      if (std::abs(s.correlation(i, j)) > max_abs_rho) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "%s and %s correlate at %+.3f: the data cannot separate them; hold %s with --fix %s, or add "
                      "views that decorrelate them (rolls, tilts, points near the frame's edges)",
                      names[i].c_str(), names[j].c_str(), s.correlation(i, j), names[j].c_str(), names[j].c_str());
        s.warnings.push_back(buf);
      }
  return s;
}

json CameraSolution::ToJson() const {
  json jcam = {{"width", camera.width}, {"height", camera.height}};
  for (const std::string& n : CameraParameterNames()) jcam[n] = CameraParameter(camera, n);
  json sig = json::object();
  json cov = json::array(), cor = json::array();
  for (size_t i = 0; i < estimated.size(); ++i) {
    sig[estimated[i]] = sigma[i];
    json rc = json::array(), rr = json::array();
    for (size_t j = 0; j < estimated.size(); ++j) {
      rc.push_back(covariance(i, j));
      rr.push_back(correlation(i, j));
    }
    cov.push_back(rc);
    cor.push_back(rr);
  }
  return {{"format", "cib-camera/1"}, {"camera", jcam},         {"estimated", estimated}, {"fixed", fixed},
          {"sigma", sig},             {"covariance", cov},      {"correlation", cor},     {"sigma0", sigma0},
          {"redundancy", redundancy}, {"warnings", warnings}};
}

}  // namespace cib::calibrate
