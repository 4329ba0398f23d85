#include "configure_message.h"

#include <algorithm>
#include <cmath>

#include "link/link.h"  // HostNowUs

namespace cib::station {

cib::configure ConfigureMessage(const StationConfig& c) {
  const Drive& d = c.drive;
  auto steps = [&](double deg) { return static_cast<int32_t>(d.Microsteps(deg)); };
  cib::configure m{};
  m.host_time_us = link::HostNowUs();
  m.microsteps_per_rev = d.microsteps_per_rev;
  m.gear_ratio = d.gear_ratio;
  m.max_speed = steps(c.max_speed_deg_s);
  m.acceleration = steps(c.acceleration_deg_s2);
  m.jerk = steps(c.jerk_deg_s3);
  m.step_pulse_ns = static_cast<int32_t>(std::lround(c.step_pulse_us * 1000.0));
  m.backlash_takeup = steps(c.backlash_takeup_deg);
  m.approach_direction = static_cast<int8_t>(c.approach_direction);
  m.homing_direction = static_cast<int8_t>(c.homing_direction);
  m.homing_fast_speed = steps(c.homing_fast_deg_s);
  m.homing_slow_speed = std::max<int32_t>(1, steps(c.homing_slow_deg_s));
  m.homing_backoff = steps(c.homing_backoff_deg);
  m.home_offset = steps(c.home_offset_deg);
  m.home_debounce_us = static_cast<int32_t>(std::lround(c.home_debounce_ms * 1000.0));
  m.lost_steps_threshold = steps(c.lost_steps_threshold_deg);
  m.trigger_pulse_us = static_cast<int32_t>(std::lround(c.trigger_pulse_ms * 1000.0));
  m.focus_lead_us = static_cast<int32_t>(std::lround(c.focus_lead_ms * 1000.0));
  m.min_trigger_interval_us = static_cast<int32_t>(std::lround(c.min_trigger_interval_ms * 1000.0));
  m.settle_us = static_cast<int32_t>(std::lround(c.settle_ms * 1000.0));
  m.exposure_timeout_us = static_cast<int32_t>(std::lround(c.exposure_timeout_ms * 1000.0));
  m.trigger_retries = static_cast<int8_t>(c.trigger_retries);
  m.heartbeat_timeout_us = static_cast<int32_t>(std::lround(c.heartbeat_timeout_ms * 1000.0));
  m.motor_idle_timeout_us = static_cast<int32_t>(std::min(2.0e9, c.motor_idle_timeout_s * 1e6));
  return m;
}

}  // namespace cib::station
