// Image rays continued into the water for the initial intersection (see the header).
#include "refracted_intersection.h"

#include "snell.h"

namespace cib::adjust::refraction {

const char* WaterRayStatusPhrase(WaterRayStatus s) {
  switch (s) {
    case WaterRayStatus::kOk: return "ok";
    case WaterRayStatus::kCameraNotInAir: return "starts at a projection centre that is not above the water surface";
    case WaterRayStatus::kMissesSurface: return "misses the water surface";
    case WaterRayStatus::kTotalReflection: return "is totally reflected at the water surface";
  }
  return "unknown";
}

WaveSurface ImageWaveSurface(const InterfaceModel& model, const std::string& image_id) {
  WaveSurface w = model.wave;
  if (model.type == InterfaceType::kPlane) {
    w.normal = model.plane.normal;
    w.offset_m = model.plane.offset_m;
    w.n = model.plane.n;
    w.count = 0;
    return w;
  }
  if (model.per_image) {
    const std::vector<double> ab = InterfaceWaveBlock(model, image_id);
    for (int j = 0; j < w.count; ++j) w.waves[j].a_m = ab[j], w.waves[j].b_m = ab[w.count + j];
  }
  return w;
}

double HeightAboveSurface(const InterfaceModel& model, const std::string& image_id, const Eigen::Vector3d& x) {
  const WaveSurface w = ImageWaveSurface(model, image_id);
  return w.normal.dot(x) - w.offset_m - WaveHeight(w, w.direction.dot(x));
}

WaterRayStatus RefractIntoWater(const InterfaceModel& model, const std::string& image_id, Eigen::Vector3d* origin,
                                Eigen::Vector3d* direction) {
  const WaveSurface w = ImageWaveSurface(model, image_id);
  if (!(HeightAboveSurface(model, image_id, *origin) > 0.0)) return WaterRayStatus::kCameraNotInAir;
  if (!(-w.normal.dot(*direction) > 0.0)) return WaterRayStatus::kMissesSurface;
  Eigen::Vector3d s, t;
  if (w.count == 0) {
    // Plane (or a wave without harmonics): the crossing in closed form, the plane's own normal.
    s = *origin + *direction * ((w.normal.dot(*origin) - w.offset_m) / -w.normal.dot(*direction));
    if (!RefractDirection(*direction, w.normal, 1.0, w.n, &t)) return WaterRayStatus::kTotalReflection;
  } else {
    if (!IntersectWave(*origin, *direction, w, &s)) return WaterRayStatus::kMissesSurface;
    if (!RefractDirection(*direction, WaveNormal(w, s), 1.0, w.n, &t)) return WaterRayStatus::kTotalReflection;
  }
  *origin = s;
  *direction = t.normalized();
  return WaterRayStatus::kOk;
}

}  // namespace cib::adjust::refraction
