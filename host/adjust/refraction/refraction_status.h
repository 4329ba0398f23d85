// The one list of reasons why a ray model has no answer for an observation. The engine reports the
// reason with the rejected observation; the CLI prints RefractionStatusName(). Conditions of the
// observation (a point above the water, a ray that meets the surface twice) are a status, never an
// exception: invalid interface parameters themselves throw (see surfaces.h, Validate*).
#ifndef CIB_ADJUST_REFRACTION_REFRACTION_STATUS_H
#define CIB_ADJUST_REFRACTION_REFRACTION_STATUS_H

namespace cib::adjust::refraction {

enum class RefractionStatus {
  kOk = 0,
  kCameraNotInAir,            // the projection centre is on or below the water surface
  kPointNotInWater,           // the point is on or above the surface (give it medium "air")
  kNoConvergence,             // the root find did not reach its tolerance
  kMultipleRefractionPoints,  // several rays join C and P (short wave against depth): ambiguous
  kRayOccluded,               // the ray in air or in water crosses the surface a second time
  kPointBehindPort,           // flat port: the point is not beyond the outer glass surface
};

// Short name of a status for messages and the result file ("multiple-refraction-points").
inline const char* RefractionStatusName(RefractionStatus s) {
  switch (s) {
    case RefractionStatus::kOk: return "ok";
    case RefractionStatus::kCameraNotInAir: return "camera-not-in-air";
    case RefractionStatus::kPointNotInWater: return "point-not-in-water";
    case RefractionStatus::kNoConvergence: return "no-convergence";
    case RefractionStatus::kMultipleRefractionPoints: return "multiple-refraction-points";
    case RefractionStatus::kRayOccluded: return "ray-occluded";
    case RefractionStatus::kPointBehindPort: return "point-behind-port";
  }
  return "unknown";
}

}  // namespace cib::adjust::refraction

#endif
