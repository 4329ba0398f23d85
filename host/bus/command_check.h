// Range checks of a station_command from the bus, before the daemon looks at it: every field the
// action uses must be inside its range, and the check names the first one that is not. The state
// checks (homed? a block running?) are the daemon's, and the firmware checks again (acks).
#ifndef CIB_BUS_COMMAND_CHECK_H
#define CIB_BUS_COMMAND_CHECK_H

#include <string>

#include "cib/station_command.hpp"

namespace cib::bus {

struct CommandLimits {
  double max_jog_deg = 360.0;  // |angle_deg| of a jog (degrees)
  int max_block = 7;           // highest block number
  int max_stops = 1000;        // stops in a block
  size_t max_client_len = 128; // characters of client
};

struct CommandCheck {
  int status = 0;       // CIB_OK, or CIB_ERR_BAD_ARGUMENT / CIB_ERR_UNKNOWN_TYPE
  std::string field;    // the field that was refused
  std::string message;  // "angle_deg = 400 out of range [-360, 360] degrees"
  bool ok() const { return status == 0; }
};

// Name of an action ("jog"), or "action N" if unknown.
std::string ActionName(int action);

CommandCheck CheckCommand(const cib::station_command& c, const CommandLimits& limits = {});

}  // namespace cib::bus

#endif
