// Initial values of a point in the water that has no coordinates: the engine intersects the rays of
// its observations (host/adjust/problem_builder.cc, least squares). A ray from the camera through
// the water surface bends there, so the straight rays would meet at the apparent depth (about
// depth / n, too high); here every ray is traced from the projection centre to the surface,
// refracted by the vector Snell law (snell.h) and continued in the water, and the engine intersects
// those continuations instead. Tracing an image ray is exact (the surface point and the refracted
// direction follow from the pose and the pixel alone), for a plane and for a wave, so no iteration
// is needed; the intersection's only errors are those of the initial poses and the image noise.
#ifndef CIB_ADJUST_REFRACTION_REFRACTED_INTERSECTION_H
#define CIB_ADJUST_REFRACTION_REFRACTED_INTERSECTION_H

#include <Eigen/Core>

#include <string>

#include "interface_io.h"

namespace cib::adjust::refraction {

enum class WaterRayStatus {
  kOk = 0,
  kCameraNotInAir,    // the projection centre is on or below the surface
  kMissesSurface,     // the ray does not go down to the surface
  kTotalReflection,   // the ray cannot enter the water (n < 1, refused by ValidatePlane/Wave; a model built in code)
};

// Short phrase for messages ("misses the water surface").
const char* WaterRayStatusPhrase(WaterRayStatus s);

// The surface one image sees at the initial values: the plane, or the wave with that image's own
// coefficients when the waves are per image (InterfaceWaveBlock(model, image_id)).
WaveSurface ImageWaveSurface(const InterfaceModel& model, const std::string& image_id);

// Replaces the ray (origin = projection centre C, direction d, object frame) by its continuation in
// the water: origin = the refraction point on the surface, direction = the unit refracted direction.
// The interface must not be kNone. Leaves the ray untouched unless kOk.
WaterRayStatus RefractIntoWater(const InterfaceModel& model, const std::string& image_id, Eigen::Vector3d* origin,
                                Eigen::Vector3d* direction);

// Height of x above the surface the image sees (m, along the normal; < 0 in the water). For a wave
// the height above the wave at x's position along the propagation direction.
double HeightAboveSurface(const InterfaceModel& model, const std::string& image_id, const Eigen::Vector3d& x);

}  // namespace cib::adjust::refraction

#endif
