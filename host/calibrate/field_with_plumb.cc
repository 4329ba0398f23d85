// The field calibration alternated with plumb lines: see field_with_plumb.h.
#include "calibrate/field_with_plumb.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "calibrate/plumb/plumb_io.h"

namespace cib::calibrate {

namespace {

double Get(const adjust::CameraIntrinsics& cam, const std::string& name) { return CameraParameter(cam, name); }
void Set(adjust::CameraIntrinsics* cam, const std::string& name, double v) {
  double intr[adjust::kCameraParameterCount];
  adjust::CameraToArray(*cam, intr);
  intr[adjust::CameraParameterIndex(name.c_str())] = v;
  adjust::CameraFromArray(intr, cam);
}

// The sigma of the alternation's fixed point. Each step's sigma holds the other's parameters
// exact; but the field's c, cx, cy move with the distortion it holds (cx with p1: the thesis's
// correlation) and the lines' distortion with the principal point they hold. Linearised at the
// fixed point, f = A d + e_f and d = B f + e_p (A, B by re-solving each side with the other's
// parameters moved by one sigma; e_f, e_p the two solutions' own errors, independent):
//   f = M (e_f + A e_p),  d = B M e_f + (B M A + I) e_p,  M = (I - A B)^-1.
// The run's covariance of the field's parameters and the lines' "sigma" become these; the
// one-sided ones stay as "sigma_field_only" (camera.json) and "sigma_lines_only" (plumb).
void PropagateBothWays(const CalibrationFolder& folder, const std::vector<ImagePoints>& views,
                       const CalibrateOptions& held, const std::vector<plumb::MeasuredLine>& lines,
                       const plumb::PlumbAdjustOptions& plumb_options, const plumb::AlternationResult& res,
                       CalibrationRun* last) {
  const std::vector<std::string> fn = last->solution.estimated, pn = res.plumb.estimated;
  const int nf = static_cast<int>(fn.size()), np = static_cast<int>(pn.size());
  if (nf == 0 || np == 0) return;
  const adjust::CameraIntrinsics cam = last->solution.camera;  // the fixed point
  Eigen::VectorXd sp(np);
  for (int j = 0; j < np; ++j) sp(j) = res.plumb.sigma.at(pn[j]);
  const Eigen::MatrixXd cov_p = sp.asDiagonal() * res.plumb.correlation * sp.asDiagonal();
  const Eigen::MatrixXd cov_f = last->solution.covariance;
  Eigen::MatrixXd a(nf, np), b(np, nf);
  CalibrateOptions o = held;
  for (int j = 0; j < np; ++j) {
    adjust::CameraIntrinsics moved = cam;
    Set(&moved, pn[j], Get(cam, pn[j]) + sp(j));
    o.initial_camera = moved;
    const CameraSolution f = CalibrateViews(folder, views, o).solution;
    for (int i = 0; i < nf; ++i) a(i, j) = (Get(f.camera, fn[i]) - Get(cam, fn[i])) / sp(j);
  }
  const plumb::PlumbSolution base = plumb::AdjustPlumbLines(cam, lines, plumb_options);
  for (int i = 0; i < nf; ++i) {
    adjust::CameraIntrinsics moved = cam;
    const double h = last->solution.sigma(i);
    Set(&moved, fn[i], Get(cam, fn[i]) + h);
    const plumb::PlumbSolution d = plumb::AdjustPlumbLines(moved, lines, plumb_options);
    for (int j = 0; j < np; ++j) b(j, i) = (Get(d.camera, pn[j]) - Get(base.camera, pn[j])) / h;
  }
  const Eigen::MatrixXd m = (Eigen::MatrixXd::Identity(nf, nf) - a * b).inverse();
  const Eigen::MatrixXd f_total = m * (cov_f + a * cov_p * a.transpose()) * m.transpose();
  const Eigen::MatrixXd bm = b * m, g = bm * a + Eigen::MatrixXd::Identity(np, np);
  const Eigen::MatrixXd p_total = bm * cov_f * bm.transpose() + g * cov_p * g.transpose();
  CameraSolution& s = last->solution;
  nlohmann::json field_only = nlohmann::json::object();
  for (int i = 0; i < nf; ++i) field_only[fn[i]] = s.sigma(i);
  last->field_only_sigma = field_only;
  s.covariance = f_total;
  s.sigma = f_total.diagonal().cwiseMax(0.0).cwiseSqrt();
  s.correlation = s.sigma.cwiseInverse().asDiagonal() * f_total * s.sigma.cwiseInverse().asDiagonal();
  last->plumb["sigma_lines_only"] = last->plumb["sigma"];
  for (int j = 0; j < np; ++j) last->plumb["sigma"][pn[j]] = std::sqrt(std::max(p_total(j, j), 0.0));
}

}  // namespace

CalibrationRun CalibrateFieldWithPlumbLines(const CalibrationFolder& folder, const std::string& plumb_dir,
                                            const FieldPlumbOptions& options) {
  if (folder.kind != "field") throw CalibrationError("--plumb: only the field method alternates with plumb lines");
  const std::vector<ImagePoints> views = DetectViews(folder);
  std::vector<plumb::MeasuredLine> lines;
  try {
    const std::vector<plumb::ImageLines> images = plumb::MeasurePlumbFolder(plumb_dir, options.measure);
    for (const plumb::ImageLines& im : images)
      if (im.width != folder.nominal.width || im.height != folder.nominal.height)
        throw CalibrationError("--plumb: " + im.image + " is " + std::to_string(im.width) + " x " +
                               std::to_string(im.height) + " px, the field's camera " +
                               std::to_string(folder.nominal.width) + " x " + std::to_string(folder.nominal.height) +
                               ": photograph the plumb lines with the same camera and setting");
    lines = plumb::AllLines(images);
  } catch (const CalibrationError&) {
    throw;
  } catch (const std::exception& e) {
    throw CalibrationError(std::string("--plumb: ") + e.what());
  }

  // Starting camera: the field alone.
  const CalibrationRun first = CalibrateViews(folder, views, options.field);
  CalibrateOptions held = options.field;
  for (const char* n : {"k1", "k2", "k3", "p1", "p2"})
    if (std::find(held.fix.begin(), held.fix.end(), n) == held.fix.end()) held.fix.push_back(n);
  CalibrationRun last;
  const plumb::FieldCalibration field = [&](const adjust::CameraIntrinsics& camera) {
    held.initial_camera = camera;
    last = CalibrateViews(folder, views, held);
    plumb::FieldStep step;
    step.camera = last.solution.camera;
    for (size_t i = 0; i < last.solution.estimated.size(); ++i)
      step.sigma[last.solution.estimated[i]] = last.solution.sigma[i];
    return step;
  };
  plumb::AlternationResult res;
  try {
    res = plumb::AlternatePlumbAndField(first.solution.camera, lines, field, options.alternation);
  } catch (const plumb::PlumbDataError& e) {
    throw CalibrationError(std::string("--plumb: ") + e.what());
  }
  last.method = "field+plumb";
  char buf[200];
  std::snprintf(buf, sizeof buf, "round 0: the field alone (all parameters but --fix), sigma0 %.3f", first.solution.sigma0);
  last.alternation.push_back(buf);
  for (const std::string& h : res.history) last.alternation.push_back(h);
  last.plumb = plumb::PlumbSolutionToJson(res.plumb);
  last.plumb.erase("camera");  // the camera is the run's
  if (res.converged) {
    PropagateBothWays(folder, views, held, lines, options.alternation.plumb, res, &last);
    last.alternation.push_back("sigma of both sides propagated through the alternation (field and lines)");
  }
  for (const std::string& w : res.plumb.warnings) last.warnings.push_back("plumb lines: " + w);
  if (!res.converged)
    throw NotConvergedError("the plumb-line / field alternation did not converge in " + std::to_string(res.rounds) +
                            " rounds (" + res.history.back() + ")");
  return last;
}

}  // namespace cib::calibrate
