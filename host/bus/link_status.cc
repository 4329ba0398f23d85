#include "link_status.h"

#include <chrono>

namespace cib::bus {

cib::link_status MakeLinkStatus(const cib::link::Link& link) {
  const link::LinkStats s = link.stats();
  const link::ClockFit f = link.clock();
  cib::link_status m;
  m.utime = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  m.port = link.port_description();
  m.state = link::LinkStateName(link.state());
  m.boot_id = link.boot_id();
  m.clock_valid = f.valid ? 1 : 0;
  m.clock_offset_us = f.offset_us;
  m.clock_ref_mcu_us = f.mcu_ref_us;
  m.clock_drift_ppm = f.drift_ppm();
  m.clock_residual_us = f.residual_us;
  m.clock_min_rtt_us = f.min_rtt_us;
  m.srtt_us = static_cast<int32_t>(s.srtt_us);
  m.commands_sent = static_cast<int32_t>(s.commands_sent);
  m.commands_acked = static_cast<int32_t>(s.commands_acked);
  m.naks = static_cast<int32_t>(s.naks);
  m.timeouts = static_cast<int32_t>(s.timeouts);
  m.retransmits = static_cast<int32_t>(s.retransmits);
  m.crc_errors = static_cast<int32_t>(s.crc_errors);
  m.frame_errors = static_cast<int32_t>(s.cobs_errors + s.too_long + s.too_short);
  m.firmware_link_errors = s.firmware_link_errors;
  m.events_delivered = static_cast<int32_t>(s.events_delivered);
  m.gaps = static_cast<int32_t>(s.gaps);
  m.resend_requests = static_cast<int32_t>(s.resend_requests);
  m.events_lost = static_cast<int32_t>(s.events_lost);
  m.resets = static_cast<int32_t>(s.resets);
  m.reopens = static_cast<int32_t>(s.reopens);
  return m;
}

}  // namespace cib::bus
