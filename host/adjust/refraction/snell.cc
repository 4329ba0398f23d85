// Vector Snell's law (Okamoto eq. 15) and ray tracing through the surfaces.
#include "snell.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace cib::adjust::refraction {

bool RefractDirection(const Eigen::Vector3d& d_in, const Eigen::Vector3d& normal, double n_from, double n_to,
                      Eigen::Vector3d* t) {
  const Eigen::Vector3d d = d_in.normalized();
  Eigen::Vector3d m = normal.normalized();
  double cos_i = d.dot(m);
  if (cos_i < 0.0) {  // orient the normal along the travel, as eq. 15 requires (see header)
    m = -m;
    cos_i = -cos_i;
  }
  const double ratio = n_to / n_from;  // N of eq. 15
  const double radicand = ratio * ratio - 1.0 + cos_i * cos_i;
  if (radicand < 0.0) return false;  // total internal reflection
  *t = (d - m * (cos_i - std::sqrt(radicand))) / ratio;
  return true;
}

bool TraceThroughPlane(const Eigen::Vector3d& center, const Eigen::Vector3d& dir, const PlaneSurface& plane,
                       double depth_m, Eigen::Vector3d* point, Eigen::Vector3d* surface_point) {
  const double height = plane.normal.dot(center) - plane.offset_m;
  const double down = -plane.normal.dot(dir);
  if (!(height > 0.0) || !(down > 0.0)) return false;
  const Eigen::Vector3d s = center + dir * (height / down);
  Eigen::Vector3d t;
  if (!RefractDirection(dir, plane.normal, 1.0, plane.n, &t)) return false;
  *point = s + t * (depth_m / (-plane.normal.dot(t)));
  if (surface_point) *surface_point = s;
  return true;
}

namespace {

// Height of X above the wave surface along the normal (m): > 0 in the air.
double AboveWave(const WaveSurface& wave, const Eigen::Vector3d& x) {
  return wave.normal.dot(x) - wave.offset_m - WaveHeight(wave, wave.direction.dot(x));
}

double WaveSlope(const WaveSurface& wave, double q) {
  double s = 0.0;
  for (int j = 0; j < wave.count; ++j) {
    const WaveComponent& w = wave.waves[j];
    s += w.k_rad_per_m * (w.a_m * std::cos(w.k_rad_per_m * q) - w.b_m * std::sin(w.k_rad_per_m * q));
  }
  return s;
}

}  // namespace

Eigen::Vector3d WaveNormal(const WaveSurface& wave, const Eigen::Vector3d& surface_point) {
  // eq. 14: (h cos k~, h sin k~, 1)/sqrt(h^2+1) with h = -dh/dq; here for any reference plane.
  return (wave.normal - WaveSlope(wave, wave.direction.dot(surface_point)) * wave.direction).normalized();
}

bool IntersectWave(const Eigen::Vector3d& center, const Eigen::Vector3d& dir_in, const WaveSurface& wave,
                   Eigen::Vector3d* surface_point) {
  const Eigen::Vector3d dir = dir_in.normalized();
  double f0 = AboveWave(wave, center);
  if (!(f0 > 0.0) || !(-wave.normal.dot(dir) > 0.0)) return false;
  // March along the ray in steps of at most 1/16 of the shortest wavelength (projected along the
  // propagation direction), so no crest is jumped; the ray meets the reference plane +- max height.
  double k_max = 0.0, amp = 0.0;
  for (int j = 0; j < wave.count; ++j) {
    k_max = std::max(k_max, wave.waves[j].k_rad_per_m);
    amp += std::hypot(wave.waves[j].a_m, wave.waves[j].b_m);
  }
  const double down = -wave.normal.dot(dir);
  const double above_reference = wave.normal.dot(center) - wave.offset_m;
  const double s_first = std::max(0.0, (above_reference - amp) / down);  // above every crest before
  const double s_last = (above_reference + amp) / down * (1.0 + 1e-12) + 1e-12;  // below every trough after
  const double along = std::abs(wave.direction.dot(dir));
  double step = s_last - s_first;
  if (k_max > 0.0 && along > 0.0) step = std::min(step, (2.0 * M_PI / k_max) / 16.0 / along);
  step = std::max(step, 1e-9);
  double s_lo = s_first, f_lo = AboveWave(wave, center + s_lo * dir);
  if (f_lo <= 0.0) s_lo = 0.0, f_lo = f0;
  for (double s_hi = s_lo + step;; s_hi += step) {
    if (s_hi > s_last) s_hi = s_last;
    const double f_hi = AboveWave(wave, center + s_hi * dir);
    if (f_hi <= 0.0) {
      // Bisection (the bracket is short), 200 halvings bound the work; stops at double resolution.
      double a = s_lo, b = s_hi;
      for (int it = 0; it < 200 && b - a > 1e-15 * (1.0 + b); ++it) {
        const double mid = 0.5 * (a + b);
        (AboveWave(wave, center + mid * dir) > 0.0 ? a : b) = mid;
      }
      *surface_point = center + 0.5 * (a + b) * dir;
      return true;
    }
    if (s_hi >= s_last) return false;
    s_lo = s_hi;
  }
}

bool TraceThroughWave(const Eigen::Vector3d& center, const Eigen::Vector3d& dir, const WaveSurface& wave,
                      double water_path_m, Eigen::Vector3d* point, Eigen::Vector3d* surface_point) {
  Eigen::Vector3d s;
  if (!IntersectWave(center, dir, wave, &s)) return false;
  Eigen::Vector3d t;
  if (!RefractDirection(dir, WaveNormal(wave, s), 1.0, wave.n, &t)) return false;
  *point = s + water_path_m * t;
  if (surface_point) *surface_point = s;
  return true;
}

bool TraceThroughFlatPort(const Eigen::Vector3d& dir_cam, const FlatPort& port, double water_path_m,
                          Eigen::Vector3d* point_cam, Eigen::Vector3d* inner_point) {
  const Eigen::Vector3d& m = port.normal_cam;
  const Eigen::Vector3d d = dir_cam.normalized();
  const double toward = d.dot(m);
  if (!(toward > 0.0)) return false;
  const Eigen::Vector3d s1 = d * (port.distance_m / toward);
  Eigen::Vector3d tg, tw;
  if (!RefractDirection(d, m, 1.0, port.n_glass, &tg)) return false;
  const Eigen::Vector3d s2 = s1 + tg * (port.glass_thickness_m / tg.dot(m));
  if (!RefractDirection(tg, m, port.n_glass, port.n_water, &tw)) return false;
  *point_cam = s2 + tw * water_path_m;
  if (inner_point) *inner_point = s1;
  return true;
}

}  // namespace cib::adjust::refraction
