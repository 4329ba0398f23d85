// The firmware's configure message from a station configuration (degrees and milliseconds of
// station.toml converted to microsteps and microseconds): sent by the acquisition before homing
// and by cibd when it takes the link.
#ifndef CIB_STATION_CONFIGURE_MESSAGE_H
#define CIB_STATION_CONFIGURE_MESSAGE_H

#include "cib/configure.hpp"
#include "station/station_config.h"

namespace cib::station {

cib::configure ConfigureMessage(const StationConfig& config);

}  // namespace cib::station

#endif
