// Plumb lines alternated with a field calibration: see plumb_alternate.h.
#include "calibrate/plumb/plumb_alternate.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace cib::calibrate::plumb {

using adjust::CameraIntrinsics;

namespace {

double Value(const CameraIntrinsics& c, const std::string& name) {
  if (name == "c") return c.c;
  if (name == "cx") return c.cx;
  if (name == "cy") return c.cy;
  if (name == "a") return c.a;
  if (name == "b") return c.b;
  if (name == "k1") return c.k1;
  if (name == "k2") return c.k2;
  if (name == "k3") return c.k3;
  if (name == "p1") return c.p1;
  if (name == "p2") return c.p2;
  throw std::invalid_argument("field calibration: unknown parameter \"" + name + "\"");
}

}  // namespace

AlternationResult AlternatePlumbAndField(const CameraIntrinsics& initial, const std::vector<MeasuredLine>& lines,
                                         const FieldCalibration& field, const AlternationOptions& options) {
  if (!field) throw std::invalid_argument("field calibration: no callback");
  if (!(options.tolerance > 0.0)) throw std::invalid_argument("tolerance: must be > 0");
  AlternationResult res;
  CameraIntrinsics cam = initial;
  for (res.rounds = 1; res.rounds <= options.max_rounds; ++res.rounds) {
    const CameraIntrinsics before = cam;
    res.plumb = AdjustPlumbLines(cam, lines, options.plumb);
    CameraIntrinsics with_distortion = cam;  // the field's parameters as they are, the new distortion
    with_distortion.k1 = res.plumb.camera.k1;
    with_distortion.k2 = res.plumb.camera.k2;
    with_distortion.k3 = res.plumb.camera.k3;
    with_distortion.p1 = res.plumb.camera.p1;
    with_distortion.p2 = res.plumb.camera.p2;
    res.field = field(with_distortion);
    cam = res.field.camera;
    // The field keeps the distortion fixed: take it from the plumb lines whatever it returned.
    cam.k1 = with_distortion.k1;
    cam.k2 = with_distortion.k2;
    cam.k3 = with_distortion.k3;
    cam.p1 = with_distortion.p1;
    cam.p2 = with_distortion.p2;
    // Largest change of any parameter relative to its sigma.
    double worst = 0;
    std::string worst_name;
    auto consider = [&](const std::string& name, double sigma) {
      if (!(sigma > 0)) return;
      const double ratio = std::abs(Value(cam, name) - Value(before, name)) / sigma;
      if (ratio >= worst) {
        worst = ratio;
        worst_name = name;
      }
    };
    for (const auto& [name, s] : res.plumb.sigma) consider(name, s);
    for (const auto& [name, s] : res.field.sigma) consider(name, s);
    char buf[160];
    std::snprintf(buf, sizeof buf, "round %d: largest change %s by %.3g sigma", res.rounds, worst_name.c_str(), worst);
    res.history.push_back(buf);
    if (worst < options.tolerance) {
      res.converged = true;
      break;
    }
  }
  if (res.rounds > options.max_rounds) res.rounds = options.max_rounds;
  res.camera = cam;
  return res;
}

}  // namespace cib::calibrate::plumb
