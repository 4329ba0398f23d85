// Area-based matching of thesis 5.2.1: normalized cross-correlation search (eq. 38) in a window
// around a back-projected position, and least-squares matching (eq. 39-41) to sub-pixel accuracy.
//
// LSQ matching: the template f (grey values around the target in the previous image, its centre at
// the target centre) is compared with the target image g through a geometric transformation T
// (eq. 40: shift a0, b0, or the full affine a0..a2, b0..b2) and a linear radiometric one (eq. 41):
//   f(x, y) - e(x, y) = g(T(x, y)) + r_s + g(T(x, y)) r_t.
// Gauss-Newton on the linearised g; sigma0^2 = v'v / (n - u) is the grey-level fit's own noise
// estimate and sigma0^2 (A'A)^-1 the covariance of the parameters: the sigma of the matched
// position. The model is chosen by sigma0 (thesis: the affine model when the shift model's sigma0
// was too large): the affine model is taken when it lowers sigma0 by more than `affine_gain`.
#ifndef CIB_MEASURE_LSQ_MATCH_H
#define CIB_MEASURE_LSQ_MATCH_H

#include <opencv2/core.hpp>

namespace cib::measure {

// A template cut from an image at a sub-pixel centre by bilinear interpolation (as the thesis
// generated its templates), CV_32F, size (2 half + 1)^2; its centre pixel is the given point.
cv::Mat CutTemplate(const cv::Mat& grey, cv::Point2d centre, int half);

struct NccResult {
  bool found = false;     // best correlation above the threshold (the point is visible)
  cv::Point2d position;   // best match of the template centre (px), parabola-refined
  double rho = -1;        // best correlation coefficient (eq. 38)
};

// Searches for the template centre within +-search_px of `predicted`.
NccResult NccSearch(const cv::Mat& grey, const cv::Mat& templ, cv::Point2d predicted, int search_px, double threshold);

struct LsqOptions {
  int max_iterations = 30;
  bool try_affine = true;
  double affine_gain = 0.1;  // take the affine model if it lowers sigma0 by more than 10 %
};

struct LsqResult {
  bool ok = false;
  bool affine = false;         // which model was chosen
  cv::Point2d position;        // image of the template centre (px)
  double sigma_u = 0, sigma_v = 0;  // from sigma0^2 (A'A)^-1 (px)
  double sigma0_grey = 0;      // grey-level residual sigma of the chosen model
  double sigma0_shift = 0, sigma0_affine = 0;
  double r_s = 0, r_t = 0;     // radiometric shift and scale
  int iterations = 0;
};

// Least-squares matching of the template, started at `start` (e.g. the NCC position).
LsqResult LsqMatch(const cv::Mat& grey, const cv::Mat& templ, cv::Point2d start, const LsqOptions& options = {});

}  // namespace cib::measure

#endif
