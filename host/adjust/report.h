// Report of an adjustment: a text summary (sigma0, redundancy, block parameters with sigmas and
// correlations, reliability figures of thesis Tables 15-18) and PNG plots drawn with OpenCV:
//   residuals.png     residual vectors per image (magnified), one panel per image
//   point_sigma.png   point sigma against distance from the centre with the fitted 2nd-order curve (Fig. 7/22)
//   theta_nu.png      theta and nu per image (Fig. 20), refined models
//   plan.png          plan view (X, Z) of the blocks and the points coloured by sigma
#ifndef CIB_ADJUST_REPORT_H
#define CIB_ADJUST_REPORT_H

#include <string>
#include <vector>

#include "adjustment.h"

namespace cib::adjust {

// Text summary of a solved adjustment (needs its statistics).
std::string ReportText(const Adjustment& adj, const SolveReport& rep);
// Writes the summary and the plots into dir (created). Returns the files written.
std::vector<std::string> WriteReport(const Adjustment& adj, const SolveReport& rep, const std::string& dir);
// A named series of (x, y) points for PlotLogLog.
struct PlotSeries {
  std::string name;
  std::vector<double> x, y;
};
// Log-log line plot of the series (e.g. time against the number of observations). False without OpenCV.
bool PlotLogLog(const std::vector<PlotSeries>& series, const std::string& title, const std::string& x_label,
                const std::string& y_label, const std::string& path);
// Whether the PNG plots are available (OpenCV found at build time).
bool ReportHasPlots();

}  // namespace cib::adjust

#endif
