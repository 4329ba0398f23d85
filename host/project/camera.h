// The interior orientation of the spec's "camera" object (../shared/spec/project-format.md, "Frames
// and conventions"): plain values, shared by the project, the engine's formulas
// (adjust/camera_model.h), the renderer and the measurement.
#ifndef CIB_PROJECT_CAMERA_H
#define CIB_PROJECT_CAMERA_H

#include <cstring>  // strcmp

namespace cib::project {

// Units: c, cx, cy in pixels; a, b dimensionless; k1, k2, k3 in px^-2, px^-4, px^-6; p1, p2 in px^-1
// (radii measured in pixels).
struct CameraIntrinsics {
  int width = 0, height = 0;  // image size (px)
  double c = 0.0;             // camera constant (px)
  double cx = 0.0, cy = 0.0;  // principal point (px, pixel coordinates)
  double a = 1.0, b = 0.0;    // affinity and skew of eq. (17)
  double k1 = 0.0, k2 = 0.0, k3 = 0.0;  // radial distortion of eq. (20)
  double p1 = 0.0, p2 = 0.0;            // decentring distortion of eq. (20)
};

// Order of the rotation product of a circular block. Eq. (28) and Appendix I use R0 * M_i (the
// default); the element list printed as eq. (30) corresponds to M_i * R0 (offered for comparison).
enum class RotationOrder { kBlockThenImage /* eq. 28: R0 * M */, kImageThenBlock /* eq. 30: M * R0 */ };

// The ten interior parameters in the order of a camera "estimate" list and of the engine's camera
// block: c, cx, cy, a, b, k1, k2, k3, p1, p2.
constexpr int kCameraParameterCount = 10;
inline const char* const* CameraParameterNames() {
  static const char* const kNames[kCameraParameterCount] = {"c", "cx", "cy", "a", "b", "k1", "k2", "k3", "p1", "p2"};
  return kNames;
}
// Index of a camera parameter name in that order, or -1.
inline int CameraParameterIndex(const char* name) {
  for (int k = 0; k < kCameraParameterCount; ++k)
    if (std::strcmp(CameraParameterNames()[k], name) == 0) return k;
  return -1;
}

}  // namespace cib::project

#endif  // CIB_PROJECT_CAMERA_H
