// The thumbnail of a frame for the operator's page: the stored frame scaled to 480 px wide, each
// measured target circled and numbered with its point id, the image id and the count in a corner.
// Written as SESSION/thumbs/<image id>.jpg (a small JPEG: the page polls nothing, it loads the one
// the session state names).
#ifndef CIB_STATION_THUMBNAIL_H
#define CIB_STATION_THUMBNAIL_H

#include <string>

#include "measure/session_measurer.h"
#include "station/session_store.h"

namespace cib::station {

// Writes the thumbnail of frame (read back from the session folder); returns its path relative to
// the session folder, or "" if the frame could not be read or the thumbnail written.
std::string WriteThumbnail(const std::string& session_dir, const FrameRecord& frame, const measure::FrameQuality& quality);

}  // namespace cib::station

#endif
