// What a real camera does to the light between the targets and the file (issue 12), so that the
// measurement is tested on frames like real photographs. Options of the scene's "imaging" object
// (cib-scene/1, docs/measure.md) and of `cib render --imaging`, each checked with its field named:
//
//   "exposure"         relative exposure, > 0 (1: white at white_grey). Above 1 the whites clip
//                      at 255 after the optics' blur, as a saturated sensor does (over-exposure).
//   "vignetting"       light lost at the frame's corner, 0..0.95: natural (cos^4-shaped) falloff
//                      about the frame's centre, 1 - vignetting at the corner.
//   "shot_noise"       grey levels per photo-electron, >= 0: photon noise of variance
//                      shot_noise * signal (grey), beside noise_grey: noise that grows with brightness.
//   "motion_blur_deg"  the bar's turn during the exposure, 0..10 deg: a box blur along the image
//                      motion the turn causes (its median over the targets in the frame), as when
//                      the shutter opens before the bar has settled. Station sessions only.
//   "jpeg_quality"     1..100: the frame is what the camera's JPEG at this quality decodes to
//                      (0 or absent: no compression).
//
// The order of the pipeline (frame_renderer.h FinishFrame): reflectance x vignetting x exposure,
// defocus and motion blur, photon and read noise, clipping and quantisation to 8 bit, JPEG.
#ifndef CIB_RENDER_IMAGING_EFFECTS_H
#define CIB_RENDER_IMAGING_EFFECTS_H

#include <opencv2/core.hpp>

#include <nlohmann/json.hpp>

#include <string>

#include "common/json_fields.h"

namespace cib::render {

class SceneError;  // scene.h

struct ImagingEffects {
  double exposure = 1.0;
  double vignetting = 0.0;
  double shot_noise = 0.0;
  double motion_blur_deg = 0.0;
  int jpeg_quality = 0;
};

// Reads the options present in an "imaging" object into *effects (the others keep their values),
// through the reader of that object (so that they count as known fields). Throws SceneError
// naming the field and the value (docs/errors.md: "imaging.jpeg_quality: must be a whole number
// in 0 .. 100 (got 101)").
void ReadImagingEffects(json_fields::Reader<SceneError>& imaging, ImagingEffects* effects);
// The same on a JSON object of its own (`cib render --imaging`), unknown fields refused.
void ReadImagingEffects(const nlohmann::json& imaging, const std::string& path, ImagingEffects* effects);
// Writes the options into an "imaging" object.
void WriteImagingEffects(const ImagingEffects& effects, nlohmann::json* imaging);
// Throws SceneError for a value out of range (the same bounds as ReadImagingEffects).
void CheckImagingEffects(const ImagingEffects& effects, const std::string& path);

// The steps of the pipeline, each on a CV_32F image of grey levels.
void ApplyVignetting(double vignetting, cv::Mat& img);
// Box blur of `length_px` along the direction `angle_deg` (0: along the rows), fractional ends.
void ApplyMotionBlur(double length_px, double angle_deg, cv::Mat& img);
// Read noise of sigma noise_grey and photon noise of variance shot_noise * signal.
void AddSensorNoise(double noise_grey, double shot_noise, uint64_t seed, cv::Mat& img);
// 8-bit grey -> JPEG at the quality -> 8-bit grey.
cv::Mat JpegRoundTrip(const cv::Mat& grey8, int quality);

}  // namespace cib::render

#endif
