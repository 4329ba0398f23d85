// The firmware's configure message from the station configuration. proto/configure.lcm is the one
// list of the fields; configure_message.cc gives each of them, once and in that order, its value in
// the firmware's units (microsteps, us, ns) from the operator's (degrees, ms, s), and checks at
// compile time that its list names every field of the generated struct: a field added to the .lcm
// does not build until it is given a value here.
#ifndef CIB_STATION_CONFIGURE_MESSAGE_H
#define CIB_STATION_CONFIGURE_MESSAGE_H

#include "cib/configure.hpp"
#include "station/station_config.h"

namespace cib::station {

// The configure message of a station configuration (host_time_us = now on the host's clock).
cib::configure ConfigureMessage(const StationConfig& config);

}  // namespace cib::station

#endif
