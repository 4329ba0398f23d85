// Image observations through a flat-port housing (housing.h): the ray policy for the functors of
// residuals.h and the cost factory the observation-cost seam (observation_costs.cc) calls when the
// project has a housing. Every observation of every image goes through the port.
#ifndef CIB_ADJUST_HOUSING_COSTS_H
#define CIB_ADJUST_HOUSING_COSTS_H

#include <ceres/ceres.h>

#include "camera_model.h"
#include "housing.h"
#include "observation_costs.h"
#include "refraction_jet.h"

namespace cib::adjust {

// Ray policy: camera coordinates of the point, the port's inner-glass crossing S1 (Newton on the
// ray invariant, IFT derivatives: refraction/flat_port.h), collinearity of S1. The first call
// holds the port fixed; the second takes the housing block [distance, thickness, n_glass, n_water]
// (estimate) after the point, as CircularObservationIfaceCost / FreeObservationIfaceCost pass it.
struct FlatPortRay {
  refraction::FlatPort port;

  template <typename T>
  bool operator()(const Pose<T>& pose, const T* point, const T& c, T* x, T* y) const {
    refraction::RefractionStatus st;
    return refraction::ProjectThroughFlatPort(pose, point, T(port.distance_m), T(port.glass_thickness_m),
                                              T(port.n_glass), T(port.n_water), port.normal_cam, c, x, y, &st);
  }
  template <typename T>
  bool operator()(const Pose<T>& pose, const T* point, const T* housing, const T& c, T* x, T* y) const {
    refraction::RefractionStatus st;
    return refraction::ProjectThroughFlatPort(pose, point, housing[0], housing[1], housing[2], housing[3],
                                              port.normal_cam, c, x, y, &st);
  }
};

// Status of the ray from the image at `pose` to the point (object frame) through the port: kOk, or
// kPointBehindPort / kNoConvergence.
refraction::RefractionStatus CheckHousingObservation(const refraction::FlatPort& port, const Pose<double>& pose,
                                                     const double point[3]);

// Cost of an observation with ctx.housing set, camera fixed (the self-calibrating wrapper of
// observation_costs.cc calls this for its unit camera). Blocks as the straight-ray cost, plus the
// housing block after the point when ctx.housing_block.
ceres::CostFunction* MakeHousingObservationCost(const ImageObservationContext& ctx);

}  // namespace cib::adjust

#endif  // CIB_ADJUST_HOUSING_COSTS_H
