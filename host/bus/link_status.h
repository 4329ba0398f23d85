// The link's state as a bus message (cib::link_status on CIB_LINK): what an operator tool shows and
// where the clock-sync residual is reported.
#ifndef CIB_BUS_LINK_STATUS_H
#define CIB_BUS_LINK_STATUS_H

#include "cib/link_status.hpp"
#include "link/link.h"

namespace cib::bus {

inline constexpr const char* kLinkChannel = "CIB_LINK";

// Snapshot of a link (thread-safe: Link's accessors lock).
cib::link_status MakeLinkStatus(const cib::link::Link& link);

}  // namespace cib::bus

#endif
