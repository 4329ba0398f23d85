#include "observation_costs.h"

#include "circular_analytic_cost.h"
#include "free_analytic_cost.h"
#include "housing_costs.h"
#include "iface_pair_costs.h"
#include "refracted_ray.h"
#include "residuals.h"
#include "self_calibrated_cost.h"
#include "setup_frame_cost.h"

namespace cib::adjust {

void CorrectedImageCoordinates(const CameraIntrinsics& camera, double u_px, double v_px, double* x_corr,
                               double* y_corr) {
  double x, y, dist[7];
  PixelToImage(camera, u_px, v_px, &x, &y);
  DistortionArray(camera, dist);
  CorrectObservation(dist, x, y, x_corr, y_corr);
}

namespace {

// Autodiff functors of residuals.h with the given ray policy.
template <typename Ray>
ceres::CostFunction* MakeAutoDiffCost(const ImageObservationContext& ctx, const Ray& ray) {
  const CameraIntrinsics& cam = *ctx.camera;
  double xc, yc;
  CorrectedImageCoordinates(cam, ctx.u_px, ctx.v_px, &xc, &yc);
  if (ctx.circular) return CircularObservationCost<Ray>::Create(xc, yc, cam.c, ctx.sigma_px, ctx.order, ray);
  return FreeObservationCost<Ray>::Create(xc, yc, cam.c, ctx.sigma_px, ray);
}

template <typename Ray, int kIface>
ceres::CostFunction* MakeIfaceCost(const ImageObservationContext& ctx, const Ray& ray) {
  const CameraIntrinsics& cam = *ctx.camera;
  double xc, yc;
  CorrectedImageCoordinates(cam, ctx.u_px, ctx.v_px, &xc, &yc);
  if (ctx.circular)
    return CircularObservationIfaceCost<Ray, kIface>::Create(xc, yc, cam.c, ctx.sigma_px, ctx.order, ray);
  return FreeObservationIfaceCost<Ray, kIface>::Create(xc, yc, cam.c, ctx.sigma_px, ray);
}

// A wave of m harmonics has a block of 2 + 2m entries (m <= kMaxWaves = 8).
template <int M>
ceres::CostFunction* MakeWaveIfaceCost(const ImageObservationContext& ctx, const refraction::WaveRay& ray) {
  if constexpr (M > refraction::kMaxWaves) {
    return nullptr;
  } else {
    if (ray.wave.count == M) return MakeIfaceCost<refraction::WaveRay, 2 + 2 * M>(ctx, ray);
    return MakeWaveIfaceCost<M + 1>(ctx, ray);
  }
}

// Per-image waves: [H, n] and a wave block of 2m entries.
template <int M>
ceres::CostFunction* MakeWaveImageCost(const ImageObservationContext& ctx, const refraction::WaveRay& ray) {
  if constexpr (M > refraction::kMaxWaves) {
    return nullptr;
  } else {
    if (ray.wave.count != M) return MakeWaveImageCost<M + 1>(ctx, ray);
    const CameraIntrinsics& cam = *ctx.camera;
    double xc, yc;
    CorrectedImageCoordinates(cam, ctx.u_px, ctx.v_px, &xc, &yc);
    if (ctx.circular)
      return CircularObservationIfacePairCost<refraction::WaveRay, 2 * M>::Create(xc, yc, cam.c, ctx.sigma_px, ctx.order,
                                                                                 ray);
    return FreeObservationIfacePairCost<refraction::WaveRay, 2 * M>::Create(xc, yc, cam.c, ctx.sigma_px, ray);
  }
}

}  // namespace

bool IsRefracted(const ImageObservationContext& ctx) {
  return ctx.medium == "water" && ctx.interface && ctx.interface->type != refraction::InterfaceType::kNone;
}

refraction::RefractionStatus CheckImageObservation(const ImageObservationContext& ctx, const double center[3],
                                                   const double point[3]) {
  if (!IsRefracted(ctx)) return refraction::RefractionStatus::kOk;
  if (ctx.interface->type == refraction::InterfaceType::kPlane)
    return refraction::CheckPlaneObservation(ctx.interface->plane, center, point);
  refraction::WaveSurface wave = ctx.interface->wave;
  if (ctx.image_ab)
    for (int j = 0; j < wave.count; ++j) wave.waves[j].a_m = ctx.image_ab[j], wave.waves[j].b_m = ctx.image_ab[wave.count + j];
  return refraction::CheckWaveObservation(wave, center, point);
}

ceres::CostFunction* MakeImageObservationCost(const ImageObservationContext& ctx) {
  const CameraIntrinsics& cam = *ctx.camera;
  if (ctx.self_calibrating) {
    // Camera estimated: the same observation cost for a unit camera (c = 1, no distortion, zero
    // observation, sigma 1), wrapped by the analytic camera model (self_calibrated_cost.h). Every
    // ray model is linear in c (it ends in the collinearity of eq. 15).
    static const CameraIntrinsics kUnitCamera = [] {
      CameraIntrinsics u;
      u.c = 1.0;
      return u;
    }();
    ImageObservationContext unit = ctx;
    unit.self_calibrating = false;
    unit.camera = &kUnitCamera;
    unit.u_px = unit.v_px = 0.0;
    unit.sigma_px = 1.0;
    return new SelfCalibratedObservationCost(MakeImageObservationCost(unit), ctx.u_px, ctx.v_px, ctx.sigma_px);
  }
  if (ctx.housing) return MakeHousingObservationCost(ctx);  // camera in a flat-port housing: every ray
  // Ray model choice: a point in water with an interface sees the camera through the surface (the
  // policy holds the fixed surface); everything else is a straight ray.
  if (IsRefracted(ctx)) {
    if (ctx.interface->type == refraction::InterfaceType::kPlane) {
      if (ctx.tilt) {
        refraction::TiltedPlaneRay ray;
        ray.plane = ctx.interface->plane;
        refraction::TiltBasis(ray.plane.normal, &ray.e1, &ray.e2);
        double xc, yc;
        CorrectedImageCoordinates(cam, ctx.u_px, ctx.v_px, &xc, &yc);
        if (ctx.circular)
          return CircularObservationIfacePairCost<refraction::TiltedPlaneRay, 2>::Create(xc, yc, cam.c, ctx.sigma_px,
                                                                                        ctx.order, ray);
        return FreeObservationIfacePairCost<refraction::TiltedPlaneRay, 2>::Create(xc, yc, cam.c, ctx.sigma_px, ray);
      }
      refraction::PlaneRay ray;
      ray.plane = ctx.interface->plane;
      if (ctx.interface_block) return MakeIfaceCost<refraction::PlaneRay, 2>(ctx, ray);
      return MakeAutoDiffCost(ctx, ray);
    }
    refraction::WaveRay ray;
    ray.wave = ctx.interface->wave;
    // During the iterations a ray with several refraction points follows the principal one (least
    // optical path); the engine rejects such rays at the initial values and at the solution.
    ray.options.policy = refraction::MultipleRootPolicy::kLeastOpticalPath;
    if (ctx.per_image) return MakeWaveImageCost<1>(ctx, ray);
    if (ctx.interface_block) return MakeWaveIfaceCost<1>(ctx, ray);
    return MakeAutoDiffCost(ctx, ray);
  }
  double xc, yc;
  CorrectedImageCoordinates(cam, ctx.u_px, ctx.v_px, &xc, &yc);
  // Straight rays, fixed camera: the analytic Jacobian (same values as the autodiff functor, faster).
  if (ctx.circular) return new CircularObservationAnalyticCost(xc, yc, cam.c, ctx.sigma_px, ctx.order);
  return new FreeObservationAnalyticCost(xc, yc, cam.c, ctx.sigma_px);
}

CostTerm MakeImageObservationTerm(const ImageObservationContext& ctx, const ObservationBlocks& b) {
  CostTerm t;
  t.cost.reset(MakeImageObservationCost(ctx));
  if (ctx.circular) t.blocks = {b.block, b.height};
  t.blocks.push_back(b.image);
  t.blocks.push_back(b.point);
  if (ctx.interface_block && IsRefracted(ctx)) t.blocks.push_back(b.interface);
  if (ctx.per_image) t.blocks.push_back(b.image_waves);
  if (ctx.tilt) t.blocks.push_back(b.tilt);
  if (ctx.housing_block) t.blocks.push_back(b.housing);
  if (ctx.self_calibrating) t.blocks.push_back(b.camera);
  if (ctx.setup_frame) {
    const int point_block = ctx.circular ? 3 : 1;  // [block, height,] image, point
    t.cost.reset(new SetupFrameCost(t.cost.release(), point_block));
    t.blocks.push_back(b.setup);
  }
  return t;
}

}  // namespace cib::adjust
