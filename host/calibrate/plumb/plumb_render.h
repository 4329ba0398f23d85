// Plumb-line images rendered with a known camera (issue 8): the distorted image of straight lines,
// for tests and benchmarks of the plumb-line calibration (thesis 5.4).
//
// A straight line in the object projects to a straight line of the ideal (collinearity) image, so a
// plumb line is described directly in corrected image coordinates: x cos(alpha) + y sin(alpha) = d
// (eq. 42; pixels, principal-point centred, y up). A pixel is painted by correcting its observed
// coordinates (CorrectObservation of adjust/camera_model.h, the model the adjustment uses) and
// measuring the distance to each line, on a 4x4 sample grid per pixel near a line (each sample
// antialiased by a linear ramp across the line's edge). Then Gaussian blur (defocus), Gaussian
// sensor noise and 8-bit quantisation. Each image holds lines of one direction (the plumb lines
// hang vertically); the camera is rolled between images (90 deg steps, as in the thesis) so that
// the lines run both ways over the frame.
#ifndef CIB_CALIBRATE_PLUMB_PLUMB_RENDER_H
#define CIB_CALIBRATE_PLUMB_PLUMB_RENDER_H

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "adjust/camera_model.h"

namespace cib::calibrate::plumb {

// One line of the ideal image: x cos(alpha) + y sin(alpha) = d + sag(s), with s the coordinate
// along the line from its foot point and sag(s) = sag_px (1 - (s / s_half)^2) (0: straight).
struct PlumbLineTruth {
  int id = 0;               // index within its image
  double alpha_rad = 0.0;   // direction of the line normal in the image plane (rad, from +x towards +y)
  double d_px = 0.0;        // distance of the line from the principal point (px)
  double sag_px = 0.0;      // bow at the middle of the line (px); non-zero only for bad-data tests
  double s_half_px = 1.0;   // half length over which the bow is spread (px)
  double s_min_px = -1e9;   // extent along the line (px from the foot point); +-1e9: through the frame
  double s_max_px = 1e9;
};

struct PlumbImageTruth {
  std::string file;           // PNG file name inside the session folder
  double roll_deg = 0.0;      // camera roll of this exposure
  std::vector<PlumbLineTruth> lines;
};

struct PlumbRenderOptions {
  std::vector<double> rolls_deg = {0.0, 90.0, 180.0};  // one image per roll (thesis: 90 deg steps)
  int lines_per_image = 12;     // thesis: 12 plumb lines
  double extent = 0.92;         // lines spread over this fraction of the frame across them (0.3: centre only)
  double length = 1.0;          // fraction of the frame the lines run along (1: from edge to edge)
  double tilt_deg = 1.2;        // the lines are not exactly parallel to the image axes
  double width_px = 3.0;        // line width in the ideal image (px)
  bool dark_lines = true;       // dark lines on a bright background (false: bright on dark, thesis Fig. 18)
  double background_grey = 200.0, line_grey = 40.0;  // grey levels before noise
  double noise_grey = 2.0;      // sensor noise sigma (grey levels)
  double blur_px = 0.8;         // Gaussian defocus sigma (px)
  int bent_line = -1;           // index of a line that is bent (bad-data tests), -1: none
  double bent_sag_px = 0.0;     // its bow (px)
  bool single_direction = false;  // every image with the lines of the first roll (bad-data tests)
  uint64_t seed = 1;            // noise seed
  std::string Check() const;    // empty if valid, otherwise "field: problem"
};

// The lines of one exposure at the given roll.
std::vector<PlumbLineTruth> PlumbLinesForRoll(const adjust::CameraIntrinsics& camera, const PlumbRenderOptions& options,
                                              double roll_deg);
// Renders one image (CV_8UC1) of the given lines; the seed selects the noise.
cv::Mat RenderPlumbImage(const adjust::CameraIntrinsics& camera, const std::vector<PlumbLineTruth>& lines,
                         const PlumbRenderOptions& options, uint64_t seed);
// Writes plumb-NN.png for every roll and plumb_truth.json (format cib-plumb-truth/1: the camera,
// the options and every line) into out_dir (created). Returns the images' truth.
std::vector<PlumbImageTruth> RenderPlumbSession(const adjust::CameraIntrinsics& camera,
                                                const PlumbRenderOptions& options, const std::string& out_dir);

}  // namespace cib::calibrate::plumb

#endif
