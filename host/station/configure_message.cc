#include "configure_message.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <utility>

#include "link/link.h"  // HostNowUs

namespace cib::station {
namespace {

int32_t Steps(const Drive& d, double deg) { return static_cast<int32_t>(d.Microsteps(deg)); }
int32_t Micros(double ms) { return static_cast<int32_t>(std::lround(ms * 1000.0)); }

// X(field, value): every field of cib::configure in the order of proto/configure.lcm, with its value
// from the station configuration c (drive d).
#define CIB_CONFIGURE_FIELDS(X)                                                         \
  X(host_time_us, link::HostNowUs())                                                    \
  X(microsteps_per_rev, d.microsteps_per_rev)                                           \
  X(gear_ratio, d.gear_ratio)                                                           \
  X(max_speed, Steps(d, c.max_speed_deg_s))                                             \
  X(acceleration, Steps(d, c.acceleration_deg_s2))                                      \
  X(jerk, Steps(d, c.jerk_deg_s3))                                                      \
  X(step_pulse_ns, std::lround(c.step_pulse_us * 1000.0))                               \
  X(backlash_takeup, Steps(d, c.backlash_takeup_deg))                                   \
  X(approach_direction, c.approach_direction)                                           \
  X(homing_direction, c.homing_direction)                                               \
  X(homing_fast_speed, Steps(d, c.homing_fast_deg_s))                                   \
  X(homing_slow_speed, std::max<int32_t>(1, Steps(d, c.homing_slow_deg_s)))             \
  X(homing_backoff, Steps(d, c.homing_backoff_deg))                                     \
  X(home_offset, Steps(d, c.home_offset_deg))                                           \
  X(home_debounce_us, Micros(c.home_debounce_ms))                                       \
  X(lost_steps_threshold, Steps(d, c.lost_steps_threshold_deg))                         \
  X(trigger_pulse_us, Micros(c.trigger_pulse_ms))                                       \
  X(focus_lead_us, Micros(c.focus_lead_ms))                                             \
  X(min_trigger_interval_us, Micros(c.min_trigger_interval_ms))                         \
  X(settle_us, Micros(c.settle_ms))                                                     \
  X(exposure_timeout_us, Micros(c.exposure_timeout_ms))                                 \
  X(trigger_retries, c.trigger_retries)                                                 \
  X(heartbeat_timeout_us, Micros(c.heartbeat_timeout_ms))                               \
  X(motor_idle_timeout_us, std::min(2.0e9, c.motor_idle_timeout_s * 1e6))

// The list against the generated struct: as many entries as the struct has fields, each a field
// at a larger offset than the one before, so every field is named exactly once, in order.
struct AnyField {
  template <typename T>
  operator T() const;
};
template <typename T, typename Seq, typename = void>
struct InitializableWith : std::false_type {};
template <typename T, size_t... I>
struct InitializableWith<T, std::index_sequence<I...>, std::void_t<decltype(T{(void(I), AnyField{})...})>>
    : std::true_type {};
// Number of fields of an aggregate: the most initializers it accepts.
template <typename T, size_t N = 0>
constexpr size_t FieldCount() {
  if constexpr (InitializableWith<T, std::make_index_sequence<N + 1>>::value) return FieldCount<T, N + 1>();
  else return N;
}

#define CIB_OFFSET(field, value) offsetof(cib::configure, field),
constexpr size_t kOffsets[] = {CIB_CONFIGURE_FIELDS(CIB_OFFSET)};
#undef CIB_OFFSET
constexpr bool Increasing() {
  for (size_t i = 1; i < std::size(kOffsets); ++i)
    if (kOffsets[i] <= kOffsets[i - 1]) return false;
  return true;
}
static_assert(std::is_standard_layout_v<cib::configure> && std::is_aggregate_v<cib::configure>,
              "cib::configure is a plain struct of its fields");
static_assert(std::size(kOffsets) == FieldCount<cib::configure>(),
              "CIB_CONFIGURE_FIELDS must give every field of proto/configure.lcm a value");
static_assert(Increasing(), "CIB_CONFIGURE_FIELDS must list the fields in the order of proto/configure.lcm");

}  // namespace

cib::configure ConfigureMessage(const StationConfig& c) {
  const Drive& d = c.drive;
  cib::configure m{};
#define CIB_SET(field, value) m.field = static_cast<decltype(m.field)>(value);
  CIB_CONFIGURE_FIELDS(CIB_SET)
#undef CIB_SET
  return m;
}

}  // namespace cib::station
