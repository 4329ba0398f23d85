#include "observation_costs.h"

#include "circular_analytic_cost.h"
#include "residuals.h"

namespace cib::adjust {

void CorrectedImageCoordinates(const CameraIntrinsics& camera, double u_px, double v_px, double* x_corr,
                               double* y_corr) {
  double x, y, dist[7];
  PixelToImage(camera, u_px, v_px, &x, &y);
  DistortionArray(camera, dist);
  CorrectObservation(dist, x, y, x_corr, y_corr);
}

ceres::CostFunction* MakeImageObservationCost(const ImageObservationContext& ctx) {
  const CameraIntrinsics& cam = *ctx.camera;
  // Ray model choice: only straight rays exist so far (a "water" point is treated as in air; the
  // parser warns when an interface is given).
  using Ray = StraightRay;
  if (ctx.self_calibrating) {
    const SelfCalibration cal{ctx.u_px, ctx.v_px, cam.a, cam.b, cam.k3, cam.p1, cam.p2};
    if (ctx.circular) return CircularObservationSelfCalCost<Ray>::Create(cal, ctx.sigma_px, ctx.order);
    return FreeObservationSelfCalCost<Ray>::Create(cal, ctx.sigma_px);
  }
  double xc, yc;
  CorrectedImageCoordinates(cam, ctx.u_px, ctx.v_px, &xc, &yc);
  // Straight rays, fixed camera: the analytic Jacobian (same values as the autodiff functor, faster).
  if (ctx.circular) return new CircularObservationAnalyticCost(xc, yc, cam.c, ctx.sigma_px, ctx.order);
  return FreeObservationCost<Ray>::Create(xc, yc, cam.c, ctx.sigma_px);
}

}  // namespace cib::adjust
