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

using Fields = json_fields::Reader<SceneError>;

// One table for the readers and the check: the field, its bounds, what it means.
struct Option {
  const char* key;
  json_fields::Bounds bounds;
  const char* meaning;
  double ImagingEffects::*slot;  // nullptr: jpeg_quality (a whole number)
};
const Option kOptions[] = {
    {"exposure", {0.0, 10.0, true, false}, "relative exposure (1 = nominal, above 1 the whites clip)", &ImagingEffects::exposure},
    {"vignetting", json_fields::Within(0.0, 0.95), "light lost at the frame's corner", &ImagingEffects::vignetting},
    {"shot_noise", json_fields::Within(0.0, 10.0), "grey levels per photo-electron", &ImagingEffects::shot_noise},
    {"motion_blur_deg", json_fields::Within(0.0, 10.0), "the bar's turn during the exposure (deg)", &ImagingEffects::motion_blur_deg},
    {"jpeg_quality", json_fields::Within(0, 100), "JPEG quality 1..100, 0: none", nullptr},
};

}  // namespace

void ReadImagingEffects(Fields& r, ImagingEffects* e) {
  for (const Option& o : kOptions) {
    if (!r.Has(o.key)) continue;
    if (o.slot) e->*o.slot = r.Number(o.key, o.bounds);
    else e->jpeg_quality = r.Integer(o.key, 0, 100);
  }
}

void ReadImagingEffects(const json& im, const std::string& path, ImagingEffects* e) {
  Fields r(im, path);
  ReadImagingEffects(r, e);
  for (const auto& [key, value] : im.items()) {
    bool known = false;
    for (const Option& o : kOptions) known = known || key == o.key;
    if (!known) r.Fail(key, "unknown: one of exposure, vignetting, shot_noise, motion_blur_deg, jpeg_quality (got " +
                                json_fields::Describe(value) + ")");
  }
}

void WriteImagingEffects(const ImagingEffects& e, json* im) {
  for (const Option& o : kOptions) (*im)[o.key] = o.slot ? e.*o.slot : static_cast<double>(e.jpeg_quality);
  (*im)["jpeg_quality"] = e.jpeg_quality;
}

void CheckImagingEffects(const ImagingEffects& e, const std::string& path) {
  for (const Option& o : kOptions) {
    const double v = o.slot ? e.*o.slot : static_cast<double>(e.jpeg_quality);
    if (!o.bounds.Contains(v))
      throw SceneError(path + "." + o.key, o.bounds.Text() + ": " + o.meaning + " (got " + json_fields::Describe(v) + ")");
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
