// The plots of an adjustment's report (cib_plot, PLplot): what a person looks at to judge a solution.
//   residuals     image residual vectors, one panel per image over its frame (magnified; the scale
//                 is in the title), rejected observations marked
//   point_sigma   point sigma against the distance from the centre with the fitted 2nd-order curve
//                 (thesis Fig. 7/22) and the band of one standard deviation of the points about it
//   theta_nu      theta and nu of every image with their +-1 sigma bars (thesis Fig. 20), refined
//                 models only
//   plan          plan view (X, Z) of the points coloured by their sigma, and of the images' centres
//                 and viewing directions, block by block
#ifndef CIB_ADJUST_REPORT_PLOTS_H
#define CIB_ADJUST_REPORT_PLOTS_H

#include <string>
#include <vector>

#include "adjustment.h"
#include "plot/plot.h"

namespace cib::adjust {

plot::Figure ResidualFigure(const Adjustment& adj);
plot::Figure PointSigmaFigure(const Adjustment& adj);
plot::Figure ThetaNuFigure(const Adjustment& adj);
plot::Figure PlanFigure(const Adjustment& adj);

// A named series of (x, y) points for PlotLogLog.
struct PlotSeries {
  std::string name;
  std::vector<double> x, y;
};
// Log-log line plot of the series (e.g. time against the number of observations) as path + ".png"
// and ".svg" (a path ending in ".png" loses it first). Throws plot::PlotError if nothing can be drawn.
std::vector<std::string> PlotLogLog(const std::vector<PlotSeries>& series, const std::string& title,
                                    const std::string& x_label, const std::string& y_label, const std::string& path);

// Writes dir/residuals, point_sigma, theta_nu (refined models), plan in the formats; returns the files.
std::vector<std::string> WriteReportPlots(const Adjustment& adj, const std::string& dir, unsigned formats);

}  // namespace cib::adjust

#endif
