#include "calibrate/camera_solution.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace cib::calibrate {

using nlohmann::json;

const std::vector<std::string>& CameraParameterNames() {
  static const std::vector<std::string> kNames = {"c", "cx", "cy", "a", "b", "k1", "k2", "k3", "p1", "p2"};
  return kNames;
}

double& CameraParameter(adjust::CameraIntrinsics& cam, const std::string& n) {
  if (n == "c") return cam.c;
  if (n == "cx") return cam.cx;
  if (n == "cy") return cam.cy;
  if (n == "a") return cam.a;
  if (n == "b") return cam.b;
  if (n == "k1") return cam.k1;
  if (n == "k2") return cam.k2;
  if (n == "k3") return cam.k3;
  if (n == "p1") return cam.p1;
  if (n == "p2") return cam.p2;
  throw std::invalid_argument("unknown camera parameter " + n);
}

double CameraParameter(const adjust::CameraIntrinsics& cam, const std::string& n) {
  return CameraParameter(const_cast<adjust::CameraIntrinsics&>(cam), n);
}

const std::vector<std::string>& EngineCameraParameters() {
  static const std::vector<std::string> supported = [] {
    std::vector<std::string> out;
    for (const std::string& n : CameraParameterNames()) {
      const json doc = {{"format", "cib-project/1"},
                        {"camera", {{"width", 10}, {"height", 10}, {"c", 10.0}, {"estimate", {n}}}},
                        {"blocks", json::array()},
                        {"points", json::array()},
                        {"observations", json::array()}};
      try {
        adjust::ParseProject(doc.dump());
        out.push_back(n);
      } catch (const adjust::InputError& e) {
        if (e.field().rfind("camera.estimate", 0) != 0) out.push_back(n);  // failed later: the name was accepted
      }
    }
    return out;
  }();
  return supported;
}

CameraSolution ExtractCameraSolution(const adjust::Adjustment& adj, const adjust::CameraIntrinsics& initial,
                                     double max_abs_rho) {
  CameraSolution s;
  s.camera = initial;
  s.sigma0 = adj.statistics().sigma0;
  s.redundancy = adj.statistics().redundancy;
  const adjust::ParamBlock* cam = nullptr;
  for (const adjust::ParamBlock& pb : adj.params())
    if (pb.name == "camera") cam = &pb;
  std::vector<std::pair<const double*, int>> coords;
  std::vector<std::string> names;
  if (cam) {
    for (int k = 0; k < cam->size; ++k) CameraParameter(s.camera, cam->coord_names[k]) = cam->data[k];
    for (const std::string& n : CameraParameterNames())
      for (int k : cam->free_local)
        if (cam->coord_names[k] == n) {
          coords.emplace_back(cam->data, k);
          names.push_back(n);
        }
  }
  s.estimated = names;
  for (const std::string& n : CameraParameterNames())
    if (std::find(names.begin(), names.end(), n) == names.end()) s.fixed.push_back(n);
  const int m = static_cast<int>(names.size());
  s.covariance = m ? adj.ReducedCovariance(coords) : Eigen::MatrixXd();
  s.sigma = s.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  s.correlation = Eigen::MatrixXd::Identity(m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      if (i != j && s.sigma[i] > 0 && s.sigma[j] > 0) s.correlation(i, j) = s.covariance(i, j) / (s.sigma[i] * s.sigma[j]);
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
