// Plumb-line renderer: see plumb_render.h.
#include "calibrate/plumb/plumb_render.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "calibrate/plumb/plumb_io.h"

namespace cib::calibrate::plumb {

using adjust::CameraIntrinsics;

std::string PlumbRenderOptions::Check() const {
  if (rolls_deg.empty()) return "rolls: at least one image is needed";
  if (lines_per_image < 1) return "lines: must be >= 1";
  if (!(extent > 0.0 && extent <= 1.0)) return "extent: must be in (0, 1]";
  if (!(length > 0.0 && length <= 1.0)) return "length: must be in (0, 1]";
  if (!(width_px > 0.0)) return "width: must be > 0";
  if (!(noise_grey >= 0.0)) return "noise: must be >= 0";
  if (!(blur_px >= 0.0)) return "blur: must be >= 0";
  return "";
}

std::vector<PlumbLineTruth> PlumbLinesForRoll(const CameraIntrinsics& camera, const PlumbRenderOptions& options,
                                              double roll_deg) {
  // The hanging lines are vertical in the camera frame at roll 0 (normal along +x); a roll turns
  // them about the principal point. The small tilt alternates in sign from line to line.
  const double roll = adjust::DegToRad(roll_deg);
  const double n = options.lines_per_image;
  std::vector<PlumbLineTruth> lines;
  for (int j = 0; j < options.lines_per_image; ++j) {
    PlumbLineTruth l;
    l.id = j;
    l.alpha_rad = roll + adjust::DegToRad(options.tilt_deg) * (j % 2 == 0 ? 1.0 : -0.6);
    const double ca = std::abs(std::cos(l.alpha_rad)), sa = std::abs(std::sin(l.alpha_rad));
    const double half_across = 0.5 * (ca * camera.width + sa * camera.height);  // frame half-size across
    const double half_along = 0.5 * (sa * camera.width + ca * camera.height);   // and along the line
    // Evenly spread, shifted by a fifth of the spacing so that a 180 deg roll puts lines elsewhere.
    const double spacing = 2.0 * half_across * options.extent / n;
    l.d_px = -half_across * options.extent + spacing * (j + 0.5) + 0.2 * spacing;
    if (options.length < 1.0) {
      l.s_min_px = -half_along * options.length;
      l.s_max_px = half_along * options.length;
    }
    l.s_half_px = half_along * options.length;
    if (j == options.bent_line) l.sag_px = options.bent_sag_px;
    lines.push_back(l);
  }
  return lines;
}

namespace {

// Signed distance (px, corrected image) of a point from a line, and its coordinate along it.
void LineCoordinates(const PlumbLineTruth& l, double xc, double yc, double* t, double* s) {
  const double ca = std::cos(l.alpha_rad), sa = std::sin(l.alpha_rad);
  *s = -xc * sa + yc * ca;
  double sag = 0.0;
  if (l.sag_px != 0.0) {
    const double q = *s / l.s_half_px;
    sag = l.sag_px * (1.0 - q * q);
  }
  *t = xc * ca + yc * sa - l.d_px - sag;
}

}  // namespace

cv::Mat RenderPlumbImage(const CameraIntrinsics& camera, const std::vector<PlumbLineTruth>& lines,
                         const PlumbRenderOptions& options, uint64_t seed) {
  double dist[7];
  adjust::DistortionArray(camera, dist);
  const double half_w = 0.5 * options.width_px;
  // Coverage of each pixel by the lines: exact test at the pixel centre decides whether the pixel
  // is near a line (within 2 px in the ideal image); near ones are integrated on 4x4 samples.
  cv::Mat coverage(camera.height, camera.width, CV_32F, cv::Scalar(0));
  constexpr int kSub = 4;
  for (int v = 0; v < camera.height; ++v) {
    float* row = coverage.ptr<float>(v);
    for (int u = 0; u < camera.width; ++u) {
      double xc, yc;
      adjust::CorrectObservation(dist, u - camera.cx, camera.cy - v, &xc, &yc);
      bool near = false;
      for (const auto& l : lines) {
        double t, s;
        LineCoordinates(l, xc, yc, &t, &s);
        if (std::abs(t) < half_w + 2.0 && s > l.s_min_px - 2.0 && s < l.s_max_px + 2.0) near = true;
      }
      if (!near) continue;
      // Each sub-sample stands for a square of 1/kSub px: its share of the band is a linear ramp
      // across the band's edge (exact for an edge parallel to a side of the square), which keeps
      // the discretisation error of a line's centre far below the centroid noise.
      double cover = 0.0;
      for (int i = 0; i < kSub; ++i)
        for (int k = 0; k < kSub; ++k) {
          const double us = u - 0.5 + (k + 0.5) / kSub, vs = v - 0.5 + (i + 0.5) / kSub;
          adjust::CorrectObservation(dist, us - camera.cx, camera.cy - vs, &xc, &yc);
          double best = 0.0;
          for (const auto& l : lines) {
            double t, s;
            LineCoordinates(l, xc, yc, &t, &s);
            if (s < l.s_min_px || s > l.s_max_px) continue;
            best = std::max(best, std::clamp(0.5 + (half_w - std::abs(t)) * kSub, 0.0, 1.0));
          }
          cover += best;
        }
      row[u] = static_cast<float>(cover / (kSub * kSub));
    }
  }
  const double bg = options.dark_lines ? options.background_grey : options.line_grey;
  const double fg = options.dark_lines ? options.line_grey : options.background_grey;
  cv::Mat grey = bg + (fg - bg) * coverage;
  if (options.blur_px > 0.0) cv::GaussianBlur(grey, grey, cv::Size(0, 0), options.blur_px);
  if (options.noise_grey > 0.0) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> noise(0.0f, static_cast<float>(options.noise_grey));
    for (int v = 0; v < grey.rows; ++v) {
      float* row = grey.ptr<float>(v);
      for (int u = 0; u < grey.cols; ++u) row[u] += noise(rng);
    }
  }
  cv::Mat out;
  grey.convertTo(out, CV_8U);  // rounds and saturates
  return out;
}

std::vector<PlumbImageTruth> RenderPlumbSession(const CameraIntrinsics& camera, const PlumbRenderOptions& options,
                                                const std::string& out_dir) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw std::invalid_argument(problem);
  std::filesystem::create_directories(out_dir);
  std::vector<PlumbImageTruth> images;
  for (size_t i = 0; i < options.rolls_deg.size(); ++i) {
    PlumbImageTruth im;
    char name[32];
    std::snprintf(name, sizeof name, "plumb-%02zu.png", i);
    im.file = name;
    im.roll_deg = options.single_direction ? options.rolls_deg[0] : options.rolls_deg[i];
    im.lines = PlumbLinesForRoll(camera, options, im.roll_deg);
    const cv::Mat img = RenderPlumbImage(camera, im.lines, options, options.seed * 1000 + i);
    if (!cv::imwrite((std::filesystem::path(out_dir) / im.file).string(), img))
      throw std::runtime_error(out_dir + ": cannot write " + im.file);
    images.push_back(im);
  }
  WritePlumbTruth(camera, options, images, (std::filesystem::path(out_dir) / "plumb_truth.json").string());
  return images;
}

}  // namespace cib::calibrate::plumb
