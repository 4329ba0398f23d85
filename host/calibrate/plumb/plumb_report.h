// Report of a plumb-line calibration: a text summary (the distortion with sigma and correlations,
// sigma0, the lines with their RMS and bow, warnings, the radial distortion curve as a table) and
// PNG plots drawn with OpenCV:
//   distortion.png  radial distortion against radius with its +-3 sigma band, and the size of the
//                   decentring distortion
//   residuals.png   the residuals of every line across the frame (magnified), one panel per image
// (the names the board and field methods use for the same plots).
#ifndef CIB_CALIBRATE_PLUMB_PLUMB_REPORT_H
#define CIB_CALIBRATE_PLUMB_PLUMB_REPORT_H

#include <string>
#include <vector>

#include "calibrate/plumb/plumb_adjust.h"
#include "calibrate/plumb/plumb_measure.h"

namespace cib::calibrate::plumb {

// Sigma (px) of the radial distortion at radius r (px), from the sigmas and correlations.
double RadialDistortionSigmaPx(const PlumbSolution& solution, double r_px);
// Text summary.
std::string PlumbReportText(const PlumbSolution& solution);
// Writes report.txt and the plots into dir (created); `lines` are the lines the solution was
// computed from. Returns the files written.
std::vector<std::string> WritePlumbReport(const PlumbSolution& solution, const std::vector<MeasuredLine>& lines,
                                          const std::string& dir);

}  // namespace cib::calibrate::plumb

#endif
