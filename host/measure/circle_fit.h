// Sub-pixel centre of a circular target: edge points on radial profiles, a least-squares ellipse
// (conic) fit, and the correction of the perspective bias of the ellipse centre.
//
// The circle lives in a target plane with coordinates (x, y); `plane_to_image` is the homography
// from that plane to pixel coordinates (u, v). For a coded target it comes from the four ArUco
// corners; for a blob it is the similarity of the blob (centre, radius). Rays leave the circle
// centre in the plane; each profile is sampled in the image at ~0.2 px steps (bilinear), and the
// edge is where the grey level crosses the middle of the inner and outer plateau levels. The mid-
// level crossing of a blurred edge moves the same way all around the circle, so it changes the
// radius, not the centre.
//
// The image of a circle is an ellipse, but the centre of that ellipse is not the image of the
// circle's centre (perspective bias). With the conic of the circle mapped by the homography,
// C_img = H^-T diag(1, 1, -rho^2) H^-1, the bias is centre(C_img) - H (0, 0): it is subtracted.
// For the default scene it is below 0.01 px (docs/measure.md), but it grows with the target size
// over the distance and with obliquity, so it is always applied.
//
// Precision: the edge residuals of the fit give sigma_edge; for N points spread around a circle
// the centre's sigma per coordinate is sigma_edge * sqrt(2 / N) (the least-squares circle-centre
// variance), with N the number of independent edge samples: one per 2 px of edge, because the
// bilinear profiles of neighbouring rays share pixels.
#ifndef CIB_MEASURE_CIRCLE_FIT_H
#define CIB_MEASURE_CIRCLE_FIT_H

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace cib::measure {

struct CircleGuide {
  cv::Matx33d plane_to_image;  // homography, plane (x, y, 1) -> pixel (u, v, 1)
  double radius = 1;           // circle radius in plane units
  double r_inner = 0.4;        // profiles start here (plane units); inner level taken below it
  double r_outer = 1.5;        // profiles end here; outer level taken near it
  double r_outer_level = 1.3;  // outer level from samples between r_outer_level and r_outer
  int rays = 64;
  bool gradient_peak = false;  // edge at the steepest point (bilinear profiles: grid-biased) or mid-level
  bool global_outer = true;    // one outer level for all rays (median) rather than per ray
};

struct CircleFit {
  bool ok = false;
  std::string why;             // reason when !ok
  double u = 0, v = 0;         // centre (pixel coordinates), perspective bias removed
  double sigma_u = 0, sigma_v = 0;  // precision estimate (px)
  double bias_u = 0, bias_v = 0;    // perspective bias that was removed (px)
  double edge_rms_px = 0;      // RMS distance of the edge points from the fitted ellipse (px)
  int edges_used = 0, rays = 0;
  double semi_major_px = 0, semi_minor_px = 0;
  double blur_sigma_px = 0;    // edge spread as the sigma of a Gaussian blur (px), median over rays
  double inner_grey = 0, outer_grey = 0;
  std::vector<cv::Point2d> edges;  // edge points used (px)
};

CircleFit FitCircle(const cv::Mat& grey, const CircleGuide& guide);

// Perspective bias of a circle of the given radius (plane units) centred at the plane origin:
// centre of its image ellipse minus the image of its centre (px). False if degenerate.
bool PerspectiveBias(const cv::Matx33d& plane_to_image, double radius, double* bias_u, double* bias_v);

// Conic through points, algebraic least squares on normalised coordinates: a x^2 + b xy + c y^2 +
// d x + e y + f = 0. Returns false if the points do not define an ellipse.
bool FitEllipseConic(const std::vector<cv::Point2d>& pts, double conic[6]);
// Centre of a central conic; false if degenerate.
bool ConicCentre(const double conic[6], double* u, double* v);

// Bilinear grey value at (u, v); false outside the image.
bool SampleBilinear(const cv::Mat& grey, double u, double v, double* value);

}  // namespace cib::measure

#endif
