// The one place where the cost function of an image observation is chosen. This is the seam for
// other ray models: a point's medium (and the project's interface) decide which Ray policy of
// residuals.h the functor uses. Today every ray is straight (StraightRay); the refraction module
// (host/adjust/refraction/) adds its policy and its interface parameter blocks here.
#ifndef CIB_ADJUST_OBSERVATION_COSTS_H
#define CIB_ADJUST_OBSERVATION_COSTS_H

#include <string>

#include <ceres/ceres.h>

#include "camera_model.h"

namespace cib::adjust {

struct ImageObservationContext {
  bool circular = true;        // circular block (block4, height1, image3, point3) or free (pose6, point3)
  bool self_calibrating = false;  // adds the intrinsics block (c, cx, cy, k1, k2) last
  double u_px = 0.0, v_px = 0.0;  // raw pixel observation
  double sigma_px = 1.0;
  const CameraIntrinsics* camera = nullptr;
  RotationOrder order = RotationOrder::kBlockThenImage;
  std::string medium = "air";  // the point's medium: "air" or "water"
};

// New cost function (caller/ceres::Problem owns it). Residuals: 2, whitened by sigma_px.
ceres::CostFunction* MakeImageObservationCost(const ImageObservationContext& ctx);

// The fixed-camera correction of an observation (eq. 17, 20): pixel (u, v) -> (x_corr, y_corr).
void CorrectedImageCoordinates(const CameraIntrinsics& camera, double u_px, double v_px, double* x_corr,
                               double* y_corr);

}  // namespace cib::adjust

#endif
