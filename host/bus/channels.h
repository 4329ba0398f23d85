// LCM channels of CIB Station. Firmware messages are republished unchanged (the same LCM bytes that
// crossed the serial link) on the channel of their type; host messages have their own channels.
//
//   CIB_IDENTIFY  identify_reply     CIB_STATUS   status          CIB_ACK      ack
//   CIB_TRIGGER   trigger_event      CIB_HOMING   homing_result   CIB_FAULT    fault_event
//   CIB_PONG      pong               CIB_BLOCK    block_event
//   CIB_FRAME     frame_meta         CIB_SOLUTION block_solution  CIB_SESSION  session_state
//   CIB_COMMAND   station_command (to cibd)      CIB_COMMAND_RESULT  command_result (from cibd)
//   CIB_LINK      link_status (the serial link: state, clock sync, counters; link_status.h)
#ifndef CIB_BUS_CHANNELS_H
#define CIB_BUS_CHANNELS_H

#include <string>

namespace cib::bus {

// Default LCM URL: UDP multicast that never leaves the host (ttl=0).
inline constexpr const char* kDefaultUrl = "udpm://239.255.76.67:7667?ttl=0";

inline constexpr const char* kFrameChannel = "CIB_FRAME";
inline constexpr const char* kSolutionChannel = "CIB_SOLUTION";
inline constexpr const char* kSessionChannel = "CIB_SESSION";
inline constexpr const char* kCommandChannel = "CIB_COMMAND";
inline constexpr const char* kCommandResultChannel = "CIB_COMMAND_RESULT";

// Channel of a firmware -> host link type ("status" -> "CIB_STATUS"), or nullptr for a type that
// only goes host -> firmware.
const char* ChannelForLinkType(const std::string& type);

}  // namespace cib::bus

#endif
