// The spec's "camera" object read with the one rule (json_fields.h): every value checked against
// what a camera can be before any work, refusals naming the field and the value, and warnings for
// values that are legal but suspicious. Used by every document that carries a camera (scene,
// session, calibration truth); the project's own reader applies the same limits.
//
// Limits: width, height whole numbers 1 .. 100000 px; c > 0 px; a > 0; every value finite.
// Warnings (CameraWarnings): the principal point outside the frame, an affinity or skew farther
// than 0.1 from 1 or 0, a distortion that moves a corner of the frame by more than the frame's size.
#ifndef CIB_COMMON_CAMERA_JSON_H
#define CIB_COMMON_CAMERA_JSON_H

#include <string>
#include <vector>

#include "adjust/camera_model.h"
#include "common/json_fields.h"

namespace cib::json_fields {

constexpr int kMaxImageSidePx = 100000;

// Legal but suspicious values of a camera, one line each naming the field ("camera.k1: ...").
std::vector<std::string> CameraWarnings(const adjust::CameraIntrinsics& camera, const std::string& path);

// How far the correction (a, b, k1 .. p2) moves a corner of the frame (px): the largest of the four.
double CornerCorrectionPx(const adjust::CameraIntrinsics& camera);

template <typename Error>
adjust::CameraIntrinsics ReadCamera(const json& j, const std::string& path, std::vector<std::string>* warnings) {
  Reader<Error> r(j, path, warnings);
  adjust::CameraIntrinsics c;
  c.width = r.Integer("width", 1, kMaxImageSidePx);
  c.height = r.Integer("height", 1, kMaxImageSidePx);
  c.c = r.Number("c", Positive());
  c.cx = r.Number("cx", 0.5 * (c.width - 1));
  c.cy = r.Number("cy", 0.5 * (c.height - 1));
  c.a = r.Number("a", 1.0, Positive());
  c.b = r.Number("b", 0.0);
  c.k1 = r.Number("k1", 0.0);
  c.k2 = r.Number("k2", 0.0);
  c.k3 = r.Number("k3", 0.0);
  c.p1 = r.Number("p1", 0.0);
  c.p2 = r.Number("p2", 0.0);
  r.WarnUnknown();
  if (warnings)
    for (const std::string& w : CameraWarnings(c, path)) warnings->push_back(w);
  return c;
}

}  // namespace cib::json_fields

#endif
