// How long a render will take, estimated before any work, and the budget it must fit in: a blur of
// 10^4 px or a frame of 10^10 px is refused at once with the number that is too large, instead of
// running for days (docs/errors.md).
//
// Model (one core, measured by tools/bench/render/budget.sh, docs/benchmarks.md):
//   seconds = frames * pixels * (kBaseNsPerPx + kGaussNsPerTap * gauss_taps + kBoxNsPerTap * box_taps) * 1e-9
// with OpenCV's Gaussian kernel of a float image, gauss_taps = 2 * (2 * round(4 sigma) + 1) (separable,
// both directions), and the motion blur's box of box_taps = length + 2 taps along the rows. The
// base cost covers painting the targets, noise, quantisation and the PNG file.
#ifndef CIB_RENDER_RENDER_BUDGET_H
#define CIB_RENDER_RENDER_BUDGET_H

#include <string>

namespace cib::render {

constexpr double kRenderBudgetSeconds = 300.0;  // a render must fit in 5 minutes
constexpr double kBaseNsPerPx = 100.0;
constexpr double kGaussNsPerTap = 0.36;
constexpr double kBoxNsPerTap = 0.6;

struct RenderWork {
  double pixels = 0;          // per frame
  double side_px = 0;         // the frame's longer side (0: sqrt(pixels))
  int frames = 0;
  double blur_px = 0;         // Gaussian defocus sigma
  double motion_blur_px = 0;  // motion blur length
};

// Estimated wall time of the render on one core (s).
double EstimateRenderSeconds(const RenderWork& work);

// Throws SceneError when a blur is wider than the frame (it leaves a uniform grey: nothing to
// measure) or when the estimate exceeds the budget, naming the largest contributor: the
// blur (blur_field), the motion blur (motion_field) or the frame size and count (size_field), its
// value, the estimate and the largest value that fits.
void CheckRenderBudget(const RenderWork& work, const std::string& blur_field, const std::string& motion_field,
                       const std::string& size_field, double budget_s = kRenderBudgetSeconds);

}  // namespace cib::render

#endif
