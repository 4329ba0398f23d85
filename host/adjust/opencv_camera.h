// OpenCV's rational camera model (COLMAP's FULL_OPENCV) as plain arithmetic, without OpenCV: what
// `cib export --colmap` writes (the adjustment's program loads no OpenCV) and what the calibration
// compares with (calibrate/opencv_model.h, which uses OpenCV's own calibration).
#ifndef CIB_ADJUST_OPENCV_CAMERA_H
#define CIB_ADJUST_OPENCV_CAMERA_H

#include "adjust/camera_model.h"

namespace cib::adjust {

// OpenCV's rational camera model (COLMAP's FULL_OPENCV: the same parameters in the same order):
// the normalised projection (x, y) = (X/Z, Y/Z) of the camera looking along +z with y down is
// distorted, x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6) + 2 p1 x y +
// p2 (r^2 + 2 x^2), y_d likewise with p1 and p2 swapped, then u = fx x_d + cx, v = fy y_d + cy
// (pixel centres at integers, as OpenCV and our pixel coordinates).
struct OpenCvCamera {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;            // px
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;    // OpenCV's order
  double k4 = 0, k5 = 0, k6 = 0;                     // the rational denominator
  double fit_rms_px = 0, fit_max_px = 0;             // of the fit to our model, over the frame
};
// Where OpenCV's model puts the normalised projection (x, y) (pixel coordinates).
void OpenCvProject(const OpenCvCamera& cam, double x, double y, double* u, double* v);

// The OpenCV camera that reproduces ours (all ten parameters): least squares over a 41 x 31 grid of
// the frame, such that every grid pixel's correction (eq. 17, 20) mapped through OpenCV's model lands
// on that pixel again; fit_rms_px and fit_max_px are measured on a denser 81 x 61 grid. Exact to
// better than 0.001 px for the distortion of a real lens; a skew b has no counterpart in OpenCV's
// model and shows in fit_max_px (about |b| times the frame's half height).
OpenCvCamera FitOpenCvToOurModel(const adjust::CameraIntrinsics& camera);

}  // namespace cib::adjust

#endif  // CIB_ADJUST_OPENCV_CAMERA_H
