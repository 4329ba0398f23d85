// Degrees of the bar <-> microsteps of the motor: the one conversion on the host (the firmware works
// in microsteps only, see proto/configure.lcm). One bar revolution is
//     microsteps_per_rev (motor microsteps per motor revolution) * gear_ratio (motor revs per bar rev)
// microsteps, so one microstep is 360 / (microsteps_per_rev * gear_ratio) degrees of the bar.
#ifndef CIB_LINK_UNITS_H
#define CIB_LINK_UNITS_H

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace cib::link {

// The drive's geometry, as sent in cib::configure.
struct DriveGeometry {
  int32_t microsteps_per_rev = 3200;  // motor microsteps per motor revolution (200 full steps * 16)
  int32_t gear_ratio = 90;            // motor revolutions per bar revolution (worm gear)

  // Microsteps per bar revolution; throws std::invalid_argument naming the field if not positive.
  int64_t MicrostepsPerBarRev() const {
    if (microsteps_per_rev <= 0) throw std::invalid_argument("microsteps_per_rev must be > 0, got " + std::to_string(microsteps_per_rev));
    if (gear_ratio <= 0) throw std::invalid_argument("gear_ratio must be > 0, got " + std::to_string(gear_ratio));
    return static_cast<int64_t>(microsteps_per_rev) * gear_ratio;
  }
};

// Bar angle (degrees) of a position (microsteps).
inline double DegreesFromMicrosteps(int64_t microsteps, const DriveGeometry& g) {
  return 360.0 * static_cast<double>(microsteps) / static_cast<double>(g.MicrostepsPerBarRev());
}

// Nearest position (microsteps) to a bar angle (degrees); throws std::out_of_range if it does not fit
// in the int32 of the link messages.
inline int32_t MicrostepsFromDegrees(double degrees, const DriveGeometry& g) {
  const double steps = std::round(degrees / 360.0 * static_cast<double>(g.MicrostepsPerBarRev()));
  if (!(std::fabs(steps) < 2147483647.0))
    throw std::out_of_range("angle " + std::to_string(degrees) + " deg does not fit in int32 microsteps");
  return static_cast<int32_t>(steps);
}

// One microstep in degrees of the bar: the drive's resolution (prior sigma of alpha is derived from it).
inline double DegreesPerMicrostep(const DriveGeometry& g) { return 360.0 / static_cast<double>(g.MicrostepsPerBarRev()); }

}  // namespace cib::link

#endif
