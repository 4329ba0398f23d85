// Report of a plumb-line calibration: a text summary (the distortion with sigma and correlations,
// sigma0, the lines with their RMS and bow, warnings, the radial distortion curve as a table) and
// plots drawn by cib_plot (PLplot), PNG and SVG:
//   distortion   radial distortion against radius and the size of the decentring distortion, each
//                with its +-3 sigma band (DistortionFigure, which the board and field reports draw too)
//   residuals    the residuals of every line across the frame (magnified), one panel per image
// (the names the board and field methods use for the same plots).
#ifndef CIB_CALIBRATE_PLUMB_PLUMB_REPORT_H
#define CIB_CALIBRATE_PLUMB_PLUMB_REPORT_H

#include <Eigen/Dense>

#include <string>
#include <vector>

#include "plot/plot.h"

#include "calibrate/plumb/plumb_adjust.h"
#include "calibrate/plumb/plumb_measure.h"

namespace cib::calibrate::plumb {

// Sigma (px) of the radial distortion at radius r (px), from the sigmas and correlations.
double RadialDistortionSigmaPx(const PlumbSolution& solution, double r_px);

// The distortion of a camera against the radius, with sigmas propagated from the estimated
// parameters (names of CameraParameterNames(); k1..k3, p1, p2 matter, the others are ignored).
struct DistortionCurve {
  std::vector<double> r_px, radial_px, radial_sigma_px, decentring_px, decentring_sigma_px;
};
DistortionCurve MakeDistortionCurve(const adjust::CameraIntrinsics& camera, double r_max_px,
                                    const std::vector<std::string>& estimated, const Eigen::VectorXd& sigma,
                                    const Eigen::MatrixXd& correlation);
// The distortion figure of every calibration report: both curves with their +-3 sigma bands.
plot::Figure DistortionFigure(const std::string& title, const DistortionCurve& curve);
// Text summary.
std::string PlumbReportText(const PlumbSolution& solution);
// Writes report.txt and the plots into dir (created); `lines` are the lines the solution was
// computed from. Returns the files written. Throws plot::PlotError if a plot cannot be drawn.
std::vector<std::string> WritePlumbReport(const PlumbSolution& solution, const std::vector<MeasuredLine>& lines,
                                          const std::string& dir, unsigned plot_formats = plot::kPng | plot::kSvg);

}  // namespace cib::calibrate::plumb

#endif
