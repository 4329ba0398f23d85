// Renders one frame of the synthetic camera and its exact ground truth.
//
// Every target board and pole is a planar patch; patches are painted far to near (painter's
// algorithm on the horizontal distance from the projection centre), so nearer patches hide those
// behind them. A patch is rendered only inside its bounding box: for each pixel the observed image
// coordinates are corrected (eq. 17, 20: CorrectObservation of camera_model.h, the exact inverse of
// what ProjectToPixel does), and the ray is intersected with the patch plane, i.e. the plane-to-
// image homography is applied in reverse. The pixel value is the area integral of the reflectance
// over the pixel square: a 5x5 sample grid over the pixel square (boundary included) decides whether the pixel is uniform; if not, 16x16
// samples (the plane mapping linearised across the pixel) give the coverage to 1/256 of a pixel,
// which keeps the centre of a 15 px circle unbiased to well below 0.01 px (tests/render).
// Then the camera (imaging_effects.h): vignetting, exposure gain, defocus (Gaussian) and motion
// (box along a direction) blur, read and photon noise, clipping and 8-bit quantisation, JPEG.
#ifndef CIB_RENDER_FRAME_RENDERER_H
#define CIB_RENDER_FRAME_RENDERER_H

#include <opencv2/core.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "render/imaging_effects.h"
#include "render/scene.h"
#include "render/target_pattern.h"

namespace cib::render {

// Conditions of one exposure.
struct FrameConditions {
  double gain = 1.0;            // exposure relative to nominal
  double noise_grey = 2.0;      // sensor noise sigma (grey levels)
  double blur_px = 0.5;         // Gaussian defocus sigma (px)
  double motion_blur_px = 0.0;  // motion blur length (px)
  double motion_blur_angle_deg = 0.0;  // its direction in the image (0: along the rows, 90: down)
  ImagingEffects effects;       // exposure, vignetting, photon noise, JPEG (imaging_effects.h)
  uint64_t seed = 1;            // noise seed
};

// Ground truth of one target in one frame.
struct TargetTruth {
  int target = -1;          // index into Scene::targets
  double u = 0, v = 0;      // true image centre: projection of the 3D circle centre (pixel coordinates)
  double diameter_px = 0;   // largest image extent of the circle (px)
  bool visible = false;     // in front, facing the camera, fully inside the image, unoccluded
  std::string why_not;      // reason when not visible ("behind", "outside", "occluded", "oblique", "small")
};

struct RenderedFrame {
  cv::Mat image;                    // CV_8UC1
  std::vector<TargetTruth> truth;   // one entry per scene target whose centre projects into the image
};

class FrameRenderer {
 public:
  explicit FrameRenderer(const Scene& scene);
  RenderedFrame Render(const adjust::Pose<double>& pose, const FrameConditions& conditions) const;
  // The noise-free reflectance image (before gain, blur, noise), for tests.
  cv::Mat RenderReflectance(const adjust::Pose<double>& pose) const;
  std::vector<TargetTruth> Truth(const adjust::Pose<double>& pose) const;

  struct Patch {
    double origin[3], e1[3], e2[3], normal[3];  // plane frame (m), unit axes
    double half_w = 0, half_h = 0;              // half extents along e1, e2 (m)
    int target = -1;                            // index of the target, -1 for a pole
    float uniform = 0;                          // reflectance of a pole
  };

 private:
  std::vector<Patch> Patches(const adjust::Pose<double>& pose) const;
  void Paint(const Patch& patch, const adjust::Pose<double>& pose, cv::Mat& reflectance) const;
  bool Occluded(const std::vector<Patch>& patches, int self, const double from[3], const double to[3]) const;

  Scene scene_;
  std::vector<TargetPattern> patterns_;
};

// Paints one planar patch into a reflectance image (CV_32F) with the area integration described
// above; value(s, t) is the reflectance at plane coordinates (m) along e1, e2, or -1 where the patch
// is absent (outside it, a hole). Shared by the station scenes and the calibration scenes.
void PaintPlanarPatch(const adjust::CameraIntrinsics& cam, const adjust::Pose<double>& pose,
                      const FrameRenderer::Patch& patch, const std::function<float(double, double)>& value,
                      cv::Mat& reflectance);

// The conditions of a block image at the bar's angle alpha (deg) from the scene's imaging: noise,
// blur, the effects, and the motion blur (the scene's motion_blur_px along the rows, or with
// effects.motion_blur_deg the median image motion of the targets in the frame while the bar turns
// by that much about alpha). The caller sets the gain and the seed.
FrameConditions BlockFrameConditions(const Scene& scene, const BlockPlan& block, double alpha_deg);

// Reflectance image -> 8-bit frame: vignetting, exposure gain (white_grey at reflectance 1), defocus
// and motion blur, sensor noise, quantisation, JPEG (imaging_effects.h).
cv::Mat FinishFrame(cv::Mat reflectance, double white_grey, const FrameConditions& conditions);

}  // namespace cib::render

#endif
