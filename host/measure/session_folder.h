// A session folder (DIR/session.json + frames) measured in shooting order, as `cib measure` does.
#ifndef CIB_MEASURE_SESSION_FOLDER_H
#define CIB_MEASURE_SESSION_FOLDER_H

#include <string>

#include "measure/session_measurer.h"

namespace cib::measure {

// Reads the metadata and feeds every frame (missing or unreadable files are reported as a frame
// flag "unreadable") to a SessionMeasurer, which is returned.
SessionMeasurer MeasureFolder(const std::string& dir, const MeasureOptions& options = {});

}  // namespace cib::measure

#endif
