#include "channels.h"

namespace cib::bus {

const char* ChannelForLinkType(const std::string& type) {
  struct Entry {
    const char* type;
    const char* channel;
  };
  static const Entry kTable[] = {
      {"identify_reply", "CIB_IDENTIFY"}, {"ack", "CIB_ACK"},         {"status", "CIB_STATUS"},
      {"trigger_event", "CIB_TRIGGER"},   {"homing_result", "CIB_HOMING"}, {"fault_event", "CIB_FAULT"},
      {"pong", "CIB_PONG"},               {"block_event", "CIB_BLOCK"},
  };
  for (const Entry& e : kTable)
    if (type == e.type) return e.channel;
  return nullptr;
}

}  // namespace cib::bus
