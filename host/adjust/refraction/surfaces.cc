// Validation of the surface parameters and the wave's height function.
#include "surfaces.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace cib::adjust::refraction {
namespace {

// Normalises v in place; throws naming `field` if it is not a usable direction.
void NormaliseOrThrow(Eigen::Vector3d* v, const char* field) {
  const double len = v->norm();
  if (!std::isfinite(len) || len < 1e-12) throw std::invalid_argument(std::string(field) + ": must be a non-zero vector");
  *v /= len;
}

void CheckIndex(double n, const char* field) {
  if (!std::isfinite(n) || n < 1.0)
    throw std::invalid_argument(std::string(field) + ": refractive index must be >= 1 (got " + std::to_string(n) + ")");
}

}  // namespace

void ValidatePlane(PlaneSurface* plane) {
  NormaliseOrThrow(&plane->normal, "interface.normal");
  if (!std::isfinite(plane->offset_m)) throw std::invalid_argument("interface.offset: must be finite");
  CheckIndex(plane->n, "interface.n");
}

void ValidateWave(WaveSurface* wave) {
  NormaliseOrThrow(&wave->normal, "interface.normal");
  NormaliseOrThrow(&wave->direction, "interface.direction");
  const double cos_angle = wave->normal.dot(wave->direction);
  if (std::abs(cos_angle) > 1e-6)
    throw std::invalid_argument("interface.direction: must be perpendicular to interface.normal (cos = " +
                                std::to_string(cos_angle) + ")");
  wave->direction -= cos_angle * wave->normal;  // exactly in the reference plane
  wave->direction.normalize();
  if (!std::isfinite(wave->offset_m)) throw std::invalid_argument("interface.offset: must be finite");
  CheckIndex(wave->n, "interface.n");
  if (wave->count < 0 || wave->count > kMaxWaves)
    throw std::invalid_argument("interface.waves: at most " + std::to_string(kMaxWaves) + " components");
  for (int j = 0; j < wave->count; ++j) {
    const WaveComponent& w = wave->waves[j];
    const std::string field = "interface.waves[" + std::to_string(j) + "]";
    if (!std::isfinite(w.k_rad_per_m) || w.k_rad_per_m <= 0.0) throw std::invalid_argument(field + ".k: must be > 0");
    if (!std::isfinite(w.a_m) || !std::isfinite(w.b_m)) throw std::invalid_argument(field + ".a/.b: must be finite");
  }
}

void ValidateFlatPort(FlatPort* port) {
  NormaliseOrThrow(&port->normal_cam, "housing.normal");
  if (!std::isfinite(port->distance_m) || port->distance_m <= 0.0)
    throw std::invalid_argument("housing.distance: must be > 0");
  if (!std::isfinite(port->glass_thickness_m) || port->glass_thickness_m < 0.0)
    throw std::invalid_argument("housing.thickness: must be >= 0");
  CheckIndex(port->n_glass, "housing.n_glass");
  CheckIndex(port->n_water, "housing.n_water");
}

double WaveHeight(const WaveSurface& wave, double q_m) {
  double h = 0.0;
  for (int j = 0; j < wave.count; ++j) {
    const WaveComponent& w = wave.waves[j];
    h += w.a_m * std::sin(w.k_rad_per_m * q_m) + w.b_m * std::cos(w.k_rad_per_m * q_m);
  }
  return h;
}

double WaveMaxSlope(const WaveSurface& wave) {
  double s = 0.0;
  for (int j = 0; j < wave.count; ++j) s += wave.waves[j].k_rad_per_m * std::hypot(wave.waves[j].a_m, wave.waves[j].b_m);
  return s;
}

double WaveMaxCurvature(const WaveSurface& wave) {
  double s = 0.0;
  for (int j = 0; j < wave.count; ++j) {
    const double k = wave.waves[j].k_rad_per_m;
    s += k * k * std::hypot(wave.waves[j].a_m, wave.waves[j].b_m);
  }
  return s;
}

}  // namespace cib::adjust::refraction
