#include "render/render_budget.h"

#include <cmath>

#include "common/json_fields.h"
#include "render/scene.h"

namespace cib::render {
namespace {

double GaussTaps(double sigma) { return sigma > 0.05 ? 2.0 * (2.0 * std::round(4.0 * sigma) + 1.0) : 0.0; }
double BoxTaps(double length) { return length > 0.5 ? length + 2.0 : 0.0; }

std::string Duration(double s) {
  char buf[64];
  if (s < 120) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 7200) std::snprintf(buf, sizeof buf, "%.0f min", s / 60);
  else if (s < 172800) std::snprintf(buf, sizeof buf, "%.0f h", s / 3600);
  else std::snprintf(buf, sizeof buf, "%.0f days", s / 86400);
  return buf;
}

// Largest x in [0, hi] with f(x) <= budget (f increasing), by bisection.
template <typename F>
double Largest(F f, double budget, double hi) {
  double lo = 0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) <= budget ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

double EstimateRenderSeconds(const RenderWork& w) {
  const double ns_per_px = kBaseNsPerPx + kGaussNsPerTap * GaussTaps(w.blur_px) + kBoxNsPerTap * BoxTaps(w.motion_blur_px);
  return w.frames * w.pixels * ns_per_px * 1e-9;
}

void CheckRenderBudget(const RenderWork& w, const std::string& blur_field, const std::string& motion_field,
                       const std::string& size_field, double budget_s) {
  using json_fields::Describe;
  const double side = w.side_px > 0 ? w.side_px : std::sqrt(w.pixels);
  if (w.blur_px > side)
    throw SceneError(blur_field, Describe(w.blur_px) + " px is wider than the frame (" + Describe(side) +
                                     " px): the image would be a uniform grey");
  if (w.motion_blur_px > side)
    throw SceneError(motion_field, Describe(w.motion_blur_px) + " px is longer than the frame (" + Describe(side) +
                                       " px): the image would be a uniform grey");
  const double total = EstimateRenderSeconds(w);
  if (total <= budget_s) return;
  const double gauss = kGaussNsPerTap * GaussTaps(w.blur_px), box = kBoxNsPerTap * BoxTaps(w.motion_blur_px);
  const std::string estimate = "rendering would take about " + Duration(total) + " (budget " + Duration(budget_s) + ")";
  RenderWork plain = w;
  plain.blur_px = plain.motion_blur_px = 0;
  if (EstimateRenderSeconds(plain) > budget_s)
    throw SceneError(size_field, std::to_string(w.frames) + " frames of " + Describe(w.pixels / 1e6) +
                                     " Mpx are too many: " + estimate);
  if (gauss >= box) {
    RenderWork v = w;
    const double fit = Largest([&](double b) { v.blur_px = b; return EstimateRenderSeconds(v); }, budget_s, w.blur_px);
    throw SceneError(blur_field, Describe(w.blur_px) + " px is too large: " + estimate + "; at most " +
                                     Describe(std::floor(fit * 10) / 10) + " px for " + std::to_string(w.frames) +
                                     " frames of this size");
  }
  RenderWork v = w;
  const double fit = Largest([&](double b) { v.motion_blur_px = b; return EstimateRenderSeconds(v); }, budget_s, w.motion_blur_px);
  throw SceneError(motion_field, Describe(w.motion_blur_px) + " px is too large: " + estimate + "; at most " +
                                     Describe(std::floor(fit)) + " px for " + std::to_string(w.frames) + " frames of this size");
}

}  // namespace cib::render
