// The picture of a drive learning (`cib drive learn --plot`): a PNG with the alpha error against
// the worm's phase — each adjusted alpha with its sigma, the fitted scale and block offsets taken
// off so that what is left is the periodic error, and the fitted curve through it — and below it
// the residuals of the fit against the same phase. Drawn with PLplot (its cairo PNG device), the
// plotting library of the project's reports.
#ifndef CIB_STATION_DRIVE_PLOT_H
#define CIB_STATION_DRIVE_PLOT_H

#include <string>

#include "station/drive_learning.h"

namespace cib::station {

// Writes png_path (".png" added when missing); throws plot::PlotError when it cannot.
void PlotDriveLearning(const DriveLearning& learning, const std::string& png_path);

}  // namespace cib::station

#endif
