#include "render/imaging_effects.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "render/scene.h"

namespace cib::render {

using nlohmann::json;

namespace {

struct Range {
  const char* key;
  double lo, hi;
  bool lo_open;  // lo itself not allowed
  const char* meaning;
};
// One table for the reader and the check: field, range, what it means.
const Range kRanges[] = {
    {"exposure", 0.0, 10.0, true, "relative exposure (1 = nominal, above 1 the whites clip)"},
    {"vignetting", 0.0, 0.95, false, "light lost at the frame's corner (0..0.95)"},
    {"shot_noise", 0.0, 10.0, false, "grey levels per photo-electron (0..10)"},
    {"motion_blur_deg", 0.0, 10.0, false, "the bar's turn during the exposure (0..10 deg)"},
    {"jpeg_quality", 0.0, 100.0, false, "JPEG quality 1..100 (0: none)"},
};

double* Slot(ImagingEffects* e, const std::string& key) {
  if (key == "exposure") return &e->exposure;
  if (key == "vignetting") return &e->vignetting;
  if (key == "shot_noise") return &e->shot_noise;
  if (key == "motion_blur_deg") return &e->motion_blur_deg;
  return nullptr;
}

void CheckValue(const Range& r, double v, const std::string& field) {
  const bool ok = std::isfinite(v) && (r.lo_open ? v > r.lo : v >= r.lo) && v <= r.hi;
  if (ok) return;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  throw SceneError(field + "." + r.key, std::string(buf) + " is out of range: " + r.meaning);
}

}  // namespace

void ReadImagingEffects(const json& im, const std::string& field, ImagingEffects* e) {
  if (!im.is_object()) throw SceneError(field, "must be an object");
  for (const Range& r : kRanges) {
    if (!im.contains(r.key)) continue;
    const json& v = im[r.key];
    if (!v.is_number()) throw SceneError(field + "." + r.key, std::string("must be a number: ") + r.meaning);
    const double x = v.get<double>();
    CheckValue(r, x, field);
    if (std::string(r.key) == "jpeg_quality") {
      if (x != std::floor(x)) throw SceneError(field + ".jpeg_quality", "must be a whole number 1..100 (0: none)");
      e->jpeg_quality = static_cast<int>(x);
    } else {
      *Slot(e, r.key) = x;
    }
  }
}

void WriteImagingEffects(const ImagingEffects& e, json* im) {
  (*im)["exposure"] = e.exposure;
  (*im)["vignetting"] = e.vignetting;
  (*im)["shot_noise"] = e.shot_noise;
  (*im)["motion_blur_deg"] = e.motion_blur_deg;
  (*im)["jpeg_quality"] = e.jpeg_quality;
}

void CheckImagingEffects(const ImagingEffects& e, const std::string& field) {
  ImagingEffects copy = e;
  for (const Range& r : kRanges) {
    const double* slot = Slot(&copy, r.key);
    CheckValue(r, slot ? *slot : static_cast<double>(e.jpeg_quality), field);
  }
}

void ApplyVignetting(double vignetting, cv::Mat& img) {
  if (vignetting <= 0) return;
  // cos^4 of the field angle, with the focal length in pixels chosen so that the corner gets
  // 1 - vignetting: cos^4(atan(r_c / f)) = 1 - v  =>  f = r_c / tan(acos((1 - v)^(1/4))).
  const double cu = 0.5 * (img.cols - 1), cv_ = 0.5 * (img.rows - 1), rc = std::hypot(cu, cv_);
  const double f = rc / std::tan(std::acos(std::pow(1.0 - vignetting, 0.25)));
  for (int v = 0; v < img.rows; ++v) {
    float* row = img.ptr<float>(v);
    for (int u = 0; u < img.cols; ++u) {
      const double r2 = ((u - cu) * (u - cu) + (v - cv_) * (v - cv_)) / (f * f);
      const double c2 = 1.0 / (1.0 + r2);  // cos^2 of the field angle
      row[u] = static_cast<float>(row[u] * c2 * c2);
    }
  }
}

void ApplyMotionBlur(double length_px, double angle_deg, cv::Mat& img) {
  if (length_px <= 0.5) return;
  // The kernel: a segment of the given length along the direction, sampled every 1/20 px and each
  // sample splatted bilinearly onto the taps, normalised.
  const int half = static_cast<int>(std::ceil(0.5 * length_px)) + 1;
  cv::Mat k(2 * half + 1, 2 * half + 1, CV_32F, cv::Scalar(0));
  const double a = angle_deg * M_PI / 180.0, du = std::cos(a), dv = std::sin(a);
  const int samples = static_cast<int>(std::ceil(length_px * 20));
  for (int i = 0; i < samples; ++i) {
    const double t = ((i + 0.5) / samples - 0.5) * length_px;
    const double x = t * du + half, y = t * dv + half;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const double fx = x - x0, fy = y - y0;
    k.at<float>(y0, x0) += static_cast<float>((1 - fx) * (1 - fy));
    k.at<float>(y0, x0 + 1) += static_cast<float>(fx * (1 - fy));
    k.at<float>(y0 + 1, x0) += static_cast<float>((1 - fx) * fy);
    k.at<float>(y0 + 1, x0 + 1) += static_cast<float>(fx * fy);
  }
  k /= cv::sum(k)[0];
  cv::filter2D(img, img, -1, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
}

void AddSensorNoise(double noise_grey, double shot_noise, uint64_t seed, cv::Mat& img) {
  if (noise_grey <= 0 && shot_noise <= 0) return;
  cv::RNG rng(seed);
  if (shot_noise <= 0) {
    cv::Mat noise(img.size(), CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_grey);
    img += noise;
    return;
  }
  cv::Mat z(img.size(), CV_32F);
  rng.fill(z, cv::RNG::NORMAL, 0.0, 1.0);
  const double read2 = noise_grey * noise_grey;
  for (int v = 0; v < img.rows; ++v) {
    float* row = img.ptr<float>(v);
    const float* n = z.ptr<float>(v);
    for (int u = 0; u < img.cols; ++u)
      row[u] += static_cast<float>(n[u] * std::sqrt(read2 + shot_noise * std::max(0.0f, row[u])));
  }
}

cv::Mat JpegRoundTrip(const cv::Mat& grey8, int quality) {
  if (quality <= 0) return grey8;
  std::vector<unsigned char> buf;
  cv::imencode(".jpg", grey8, buf, {cv::IMWRITE_JPEG_QUALITY, quality});
  return cv::imdecode(buf, cv::IMREAD_GRAYSCALE);
}

}  // namespace cib::render
