#include "housing_costs.h"

#include "residuals.h"

namespace cib::adjust {

refraction::RefractionStatus CheckHousingObservation(const refraction::FlatPort& port, const Pose<double>& pose,
                                                     const double point[3]) {
  double pc[3];
  PointInCamera(pose, point, pc);
  refraction::FlatPortRefraction r;
  return refraction::RefractFlatPort(Eigen::Vector3d(pc[0], pc[1], pc[2]), port, &r, false);
}

ceres::CostFunction* MakeHousingObservationCost(const ImageObservationContext& ctx) {
  const CameraIntrinsics& cam = *ctx.camera;
  double xc, yc;
  CorrectedImageCoordinates(cam, ctx.u_px, ctx.v_px, &xc, &yc);
  const FlatPortRay ray{*ctx.housing};
  if (ctx.housing_block) {
    if (ctx.circular)
      return CircularObservationIfaceCost<FlatPortRay, kHousingBlockSize>::Create(xc, yc, cam.c, ctx.sigma_px,
                                                                                  ctx.order, ray);
    return FreeObservationIfaceCost<FlatPortRay, kHousingBlockSize>::Create(xc, yc, cam.c, ctx.sigma_px, ray);
  }
  if (ctx.circular) return CircularObservationCost<FlatPortRay>::Create(xc, yc, cam.c, ctx.sigma_px, ctx.order, ray);
  return FreeObservationCost<FlatPortRay>::Create(xc, yc, cam.c, ctx.sigma_px, ray);
}

}  // namespace cib::adjust
