// Sub-pixel chessboard corner by least squares on the grey values, with its own precision: the
// measurement behind the chessboard's image points and their sigma (so that sigma0 of a board
// calibration says how the actual image error compares with what the pixels promise).
//
// Model of the grey value at pixel p (integer coordinates at pixel centres) in a round window
// around the corner c:
//   g(p) = mu + gu du + gv dv + A X(s1, s2; rho),   (du, dv) = p - start   (a linear shading)
//   s_k  = n_k . (p - c) / sigma_b,   n_k = (cos th_k, sin th_k)   (normals of the two edge lines)
//   X    = E[sign(s1 + z1) sign(s2 + z2)],  (z1, z2) standard bivariate normal, rho = n1 . n2
//        = 1 - 2 Phi(s1) - 2 Phi(s2) + 4 Phi2(s1, s2; rho)
// which is exactly an ideal X-junction (two straight edges crossing at c at any angle, as
// perspective leaves them) blurred by an isotropic Gaussian of sigma sigma_b (defocus and the
// pixel's own area). Nine parameters (c, th1, th2, sigma_b, mu, A, gu, gv), Levenberg-Marquardt
// from the detector's corner and the grid's directions, the shading and contrast first solved
// linearly. Precision: sigma0^2 = v'v / (n - 9), the grey-level residual variance of the window,
// and the corner's covariance sigma0^2 (J'J)^-1 (its 2 x 2 block) — the least-squares matching of
// thesis 5.2.1 (measure/lsq_match.h) with a model in place of the template.
//
// The X-junction and the model are both point-symmetric about c, so a blur that is symmetric too
// (motion blur, the pixel's box) misfits both halves alike: it raises sigma0, it does not move c.
#ifndef CIB_CALIBRATE_CORNER_FIT_H
#define CIB_CALIBRATE_CORNER_FIT_H

#include <opencv2/core.hpp>

#include <string>

namespace cib::calibrate {

struct CornerFitOptions {
  double radius_px = 8;         // window radius (px); keep it below half the corner spacing
  int max_iterations = 40;
  double max_shift_px = 2.0;    // the fit may move the corner this far from its start
  double min_contrast = 8.0;    // |A| (grey levels): half the difference of black and white squares
  double max_abs_rho = 0.94;    // edges closer to parallel than ~20 deg are not a corner
};

struct CornerFit {
  bool ok = false;
  std::string why;              // reason when !ok
  cv::Point2d uv;               // the corner (pixel coordinates)
  double sigma_u = 0, sigma_v = 0;  // its precision (px)
  double blur_px = 0;           // sigma_b (px)
  double contrast = 0;          // A (grey levels; its sign says which quadrants are dark)
  double sigma0_grey = 0;       // grey-level residual sigma of the window
  int pixels = 0, iterations = 0;
};

// Fits the corner near `start`; dir1 and dir2 are image directions of the two edge lines (e.g. to
// the next corners along the grid's rows and columns; length and sign do not matter).
CornerFit FitCorner(const cv::Mat& grey, cv::Point2d start, cv::Vec2d dir1, cv::Vec2d dir2,
                    const CornerFitOptions& options = {});

// Phi2(a, b; rho): the standard bivariate normal distribution function (|rho| < 1).
double BivariateNormalCdf(double a, double b, double rho);

}  // namespace cib::calibrate

#endif
