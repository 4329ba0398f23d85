// The one place where the cost function of an image observation is chosen. This is the seam for
// other ray models: a point's medium (and the project's interface) decide which Ray policy of
// residuals.h the functor uses: straight rays (StraightRay) in air, and for a point in water with an
// `interface` the refracted ray of host/adjust/refraction/ (PlaneRay, WaveRay) carrying the surface.
#ifndef CIB_ADJUST_OBSERVATION_COSTS_H
#define CIB_ADJUST_OBSERVATION_COSTS_H

#include <memory>
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include "camera_model.h"
#include "interface_io.h"
#include "refraction_status.h"

namespace cib::adjust {

struct ImageObservationContext {
  bool circular = true;        // circular block (block4, height1, image3, point3) or free (pose6, point3)
  bool self_calibrating = false;  // adds the camera block intr[10] (camera_model.h) last
  double u_px = 0.0, v_px = 0.0;  // raw pixel observation
  double sigma_px = 1.0;
  const CameraIntrinsics* camera = nullptr;
  RotationOrder order = RotationOrder::kBlockThenImage;
  std::string medium = "air";  // the point's medium: "air" or "water"
  // The project's interface (null or kNone: none). Rays to "water" points are refracted through it.
  const refraction::InterfaceModel* interface = nullptr;
  // The interface parameters are a parameter block (estimate): a refracted observation then takes
  // it after the point (interface_io.h layout); with self-calibration the camera block comes last.
  bool interface_block = false;
  // per_image (wave): the observation takes the common [H, n] block and its image's wave block
  // [a..., b...] after the point (iface_pair_costs.h); image_ab holds that image's values.
  bool per_image = false;
  const double* image_ab = nullptr;
  // Plane with its tilt estimated: [H, n] and the two tilt angles (TiltedPlaneRay) after the point.
  bool tilt = false;
  // A flat-port housing (housing.h): when set, this observation (like every observation of the
  // project) is seen through the port instead of the straight ray; with housing_block the housing
  // parameters [distance, thickness, n_glass, n_water] are a block after the point (housing_costs.h).
  const refraction::FlatPort* housing = nullptr;
  bool housing_block = false;
  // A circular block of a set-up with a pose (docs/adjust.md "Set-ups"): the cost takes the point in
  // the project frame and the set-up's pose last (setup_frame_cost.h).
  bool setup_frame = false;
};

// True when the observation's ray is refracted (point in water and an interface present).
bool IsRefracted(const ImageObservationContext& ctx);

// Status of the refracted ray from the projection centre to the point (object frame, m) at these
// values; kOk for a straight ray. The builder rejects observations whose status is not kOk.
refraction::RefractionStatus CheckImageObservation(const ImageObservationContext& ctx, const double center[3],
                                                   const double point[3]);

// New cost function (caller/ceres::Problem owns it). Residuals: 2, whitened by sigma_px.
ceres::CostFunction* MakeImageObservationCost(const ImageObservationContext& ctx);

// The values an image observation's cost may take as parameter blocks (null: not used).
struct ObservationBlocks {
  double* block = nullptr;        // circular: omega0, phi0, kappa0, r
  double* height = nullptr;       // circular: h
  double* image = nullptr;        // (alpha, theta, nu) or the six free parameters
  double* point = nullptr;        // X, Y, Z
  double* interface = nullptr;    // interface block (ctx.interface_block)
  double* image_waves = nullptr;  // the image's per-image waves (ctx.per_image)
  double* tilt = nullptr;         // the plane's tilt (ctx.tilt)
  double* housing = nullptr;      // housing block (ctx.housing_block)
  double* camera = nullptr;       // camera block intr[10] (ctx.self_calibrating)
  double* setup = nullptr;        // the set-up's pose (ctx.setup_frame)
};

// A cost with the parameter blocks it takes, in its order.
struct CostTerm {
  std::unique_ptr<ceres::CostFunction> cost;
  std::vector<double*> blocks;
};

// The cost of an image observation (MakeImageObservationCost) and its parameter blocks, so that the
// two cannot disagree: [block, height,] image, point, then as ctx says the interface (a refracted
// ray with interface_block), image waves, tilt, housing, the camera block, and the set-up's pose last.
CostTerm MakeImageObservationTerm(const ImageObservationContext& ctx, const ObservationBlocks& b);

// The fixed-camera correction of an observation (eq. 17, 20): pixel (u, v) -> (x_corr, y_corr).
void CorrectedImageCoordinates(const CameraIntrinsics& camera, double u_px, double v_px, double* x_corr,
                               double* y_corr);

}  // namespace cib::adjust

#endif
