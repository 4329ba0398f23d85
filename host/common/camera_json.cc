#include "common/camera_json.h"

#include <algorithm>
#include <cmath>

namespace cib::json_fields {

double CornerCorrectionPx(const adjust::CameraIntrinsics& cam) {
  double dist[7];
  adjust::DistortionArray(cam, dist);
  double worst = 0.0;
  for (double u : {0.0, cam.width - 1.0})
    for (double v : {0.0, cam.height - 1.0}) {
      double x, y, xc, yc;
      adjust::PixelToImage(cam, u, v, &x, &y);
      adjust::CorrectObservation(dist, x, y, &xc, &yc);
      const double d = std::hypot(xc - x, yc - y);
      worst = std::isfinite(d) ? std::max(worst, d) : HUGE_VAL;
    }
  return worst;
}

std::vector<std::string> CameraWarnings(const adjust::CameraIntrinsics& c, const std::string& path) {
  std::vector<std::string> w;
  const std::string p = path.empty() ? "" : path + ".";
  if (c.cx < 0 || c.cx > c.width - 1)
    w.push_back(p + "cx: " + Describe(c.cx) + " px is outside the frame (0 .. " + std::to_string(c.width - 1) + ")");
  if (c.cy < 0 || c.cy > c.height - 1)
    w.push_back(p + "cy: " + Describe(c.cy) + " px is outside the frame (0 .. " + std::to_string(c.height - 1) + ")");
  if (std::abs(c.a - 1.0) > 0.1)
    w.push_back(p + "a: affinity " + Describe(c.a) + " is far from 1 (a real sensor is within a few thousandths)");
  if (std::abs(c.b) > 0.1) w.push_back(p + "b: skew " + Describe(c.b) + " is far from 0");
  const double corner = CornerCorrectionPx(c);
  const double frame = std::max(c.width, c.height);
  if (!(corner <= frame))
    w.push_back(p + "k1..p2: the distortion moves a corner of the frame by " + Describe(corner) +
                " px, more than the frame (" + Describe(frame) + " px): are k1 in px^-2, k2 in px^-4, p1 in px^-1?");
  return w;
}

}  // namespace cib::json_fields
