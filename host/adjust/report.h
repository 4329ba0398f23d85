// Report of an adjustment: a text summary (sigma0, redundancy, block parameters with sigmas and
// correlations, reliability figures of thesis Tables 15-18) and its plots (report_plots.h), drawn
// by cib_plot (PLplot) as PNG and SVG (PDF on request).
#ifndef CIB_ADJUST_REPORT_H
#define CIB_ADJUST_REPORT_H

#include <string>
#include <vector>

#include "adjustment.h"
#include "plot/plot.h"

namespace cib::adjust {

// Text summary of a solved adjustment (needs its statistics).
std::string ReportText(const Adjustment& adj, const SolveReport& rep);
// Writes summary.txt and the plots into dir (created) in plot_formats (plot::Format bits).
// Returns the files written. Throws plot::PlotError if a plot cannot be drawn.
std::vector<std::string> WriteReport(const Adjustment& adj, const SolveReport& rep, const std::string& dir,
                                     unsigned plot_formats = plot::kPng | plot::kSvg);
}  // namespace cib::adjust

#endif
