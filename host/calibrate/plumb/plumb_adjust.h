// Plumb-line adjustment (thesis 5.4, eq. 42-44): the line condition on the corrected coordinates
// of every measured centroid (plumb_line_condition.h), per line its normal direction alpha and
// distance d, common distortion parameters (by default k1, k2, p1, p2 as in the thesis; k3 on
// request). The principal point cx, cy, the camera constant c and the affinity a and skew b are
// held at the input camera's values: straight lines stay straight under a change of c, and a shift
// of the principal point is absorbed by the decentring terms, so plumb lines cannot determine
// them (solve them on a test field: plumb_alternate.h).
//
// Layers: checks of the data (enough lines, both directions, the frame covered), the Ceres solve,
// then statistics: sigma0 (eq. 45), the cofactors of the distortion parameters from the full normal
// matrix (line parameters included), their correlations and a warning for |rho| > 0.9; a test of
// every line for a systematic bow of its residuals ("line 3 ... is not straight"), which leaves
// the line out and solves again.
#ifndef CIB_CALIBRATE_PLUMB_PLUMB_ADJUST_H
#define CIB_CALIBRATE_PLUMB_PLUMB_ADJUST_H

#include <Eigen/Dense>

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "adjust/camera_model.h"
#include "calibrate/plumb/plumb_measure.h"

namespace cib::calibrate::plumb {

// Data that cannot determine the distortion; the message says what to photograph differently.
class PlumbDataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The five distortion parameters the plumb lines can solve, in this order.
const std::vector<std::string>& PlumbParameterNames();

struct PlumbAdjustOptions {
  std::vector<std::string> estimate = {"k1", "k2", "p1", "p2"};  // the others stay at the input values
  double correlation_warn = 0.9;  // warn for |rho| above this
  int max_iterations = 100;       // Ceres iterations
  int min_lines = 6;              // fewer lines: PlumbDataError
  double min_coverage = 0.55;     // lines must reach this fraction of the half-diagonal (98th pct. radius)
  double bow_t = 8.0;             // a line whose residual bow exceeds this many sigma ...
  double bow_rms_ratio = 2.0;     // ... and whose RMS is this many times the median line's is not straight
  bool drop_bent_lines = true;    // leave such lines out and solve again (else: only warn)
  std::string Check() const;      // empty if valid, otherwise "field: problem"
};

struct LineResult {
  std::string name;                // MeasuredLine::Describe()
  std::string image;               // its image
  double alpha_rad = 0, d_px = 0;  // eq. 42 line parameters (corrected image)
  std::vector<double> s_px;        // coordinate along the line of every point (corrected image)
  std::vector<double> residual_px; // F of eq. 42 per point (px, across the line)
  double rms_px = 0;               // RMS of the residuals (px)
  double bow_px = 0, bow_t = 0;    // quadratic bow of the residuals along the line (px) and its t value
  bool left_out = false;           // not straight: excluded from the final solution
};

struct PlumbSolution {
  adjust::CameraIntrinsics camera;       // the input camera with the solved distortion
  std::vector<std::string> estimated;    // the solved distortion parameters
  std::map<std::string, double> sigma;   // their a-posteriori sigma (spec units: px^-2, px^-4, ... px^-1)
  Eigen::MatrixXd correlation;           // correlations of `estimated`
  double sigma0 = 0;                     // sigma0 hat (dimensionless: weights from the centroid sigma)
  int observations = 0, unknowns = 0, redundancy = 0, iterations = 0;
  bool converged = false;
  double coverage = 0;                   // 98th percentile of the point radii / half-diagonal
  double r0_px = 0;                      // half-diagonal of the frame (px)
  std::vector<LineResult> lines;         // one per input line, in input order
  std::vector<std::string> warnings;     // correlations, lines left out
};

// Adjusts the lines (any images of one camera). Throws PlumbDataError for data that cannot
// determine the distortion and std::invalid_argument for invalid options.
PlumbSolution AdjustPlumbLines(const adjust::CameraIntrinsics& camera, const std::vector<MeasuredLine>& lines,
                               const PlumbAdjustOptions& options);
// All lines of a measured session, in image order.
std::vector<MeasuredLine> AllLines(const std::vector<ImageLines>& images);
// Radial distortion (px) at radius r (px) of a camera: r (k1 r^2 + k2 r^4 + k3 r^6).
double RadialDistortionPx(const adjust::CameraIntrinsics& camera, double r_px);

}  // namespace cib::calibrate::plumb

#endif
