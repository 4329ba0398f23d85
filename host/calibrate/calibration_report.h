// Report of a calibration: report.txt (the camera with sigmas, the correlations of the camera
// parameters, sigma0, RMS, warnings) and plots drawn by cib_plot (PLplot), PNG and SVG:
//   residuals    every image point's reprojection residual as a vector over the frame (magnified)
//   distortion   radial correction dr(r) = r (k1 r^2 + k2 r^4 + k3 r^6) and the decentring
//                magnitude sqrt(p1^2 + p2^2) r^2 (eq. 20) against the radius, up to the frame corner,
//                with their +-3 sigma bands from the estimated parameters' covariance
#ifndef CIB_CALIBRATE_CALIBRATION_REPORT_H
#define CIB_CALIBRATE_CALIBRATION_REPORT_H

#include <string>
#include <vector>

#include "calibrate/calibrate.h"
#include "plot/plot.h"

namespace cib::calibrate {

std::string CalibrationReportText(const CalibrationRun& run);
// Writes camera.json, report.txt and the plots into dir (created). Returns the files written.
// Throws plot::PlotError if a plot cannot be drawn.
std::vector<std::string> WriteCalibrationReport(const CalibrationRun& run, const std::string& dir,
                                                unsigned plot_formats = plot::kPng | plot::kSvg);

}  // namespace cib::calibrate

#endif
