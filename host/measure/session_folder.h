// A session folder (DIR/session.json + frames) measured in shooting order, as `cib measure` does.
#ifndef CIB_MEASURE_SESSION_FOLDER_H
#define CIB_MEASURE_SESSION_FOLDER_H

#include <opencv2/core.hpp>

#include <string>

#include "measure/session_measurer.h"

namespace cib::measure {

// Reads the metadata (validated: MeasureError names the field) and feeds every frame to a
// SessionMeasurer, which is returned. A frame that cannot be read (missing, a directory, not an
// image, the wrong depth) is recorded with the flag "unreadable" and its reason.
SessionMeasurer MeasureFolder(const std::string& dir, const MeasureOptions& options = {});

// One frame file as 8-bit grey (a RAW through LibRaw: the sensor's green, linear; raw_image.h). Empty, with *why set ("no such file", "is a directory",
// "not an image OpenCV can decode (12 bytes): libpng error: ..."), when it cannot be read.
// The image libraries' own complaints (libpng writes to stderr) are taken into *why instead.
cv::Mat ReadFrameFile(const std::string& path, std::string* why);

}  // namespace cib::measure

#endif
