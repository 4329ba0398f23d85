// Angles <-> microsteps: the one conversion on the host side (the firmware only knows microsteps).
// One bar revolution is microsteps_per_rev * gear_ratio microsteps (the worm gear turns the bar once
// per gear_ratio motor revolutions).
#ifndef CIB_STATION_UNITS_H
#define CIB_STATION_UNITS_H

#include <cmath>
#include <cstdint>

namespace cib::station {

struct Drive {
  int32_t microsteps_per_rev = 3200;  // motor microsteps per motor revolution
  int32_t gear_ratio = 90;            // motor revolutions per bar revolution

  // Microsteps in one bar revolution.
  int64_t MicrostepsPerBarRev() const { return static_cast<int64_t>(microsteps_per_rev) * gear_ratio; }
  // Bar angle of a position (degrees).
  double Degrees(int64_t microsteps) const { return 360.0 * static_cast<double>(microsteps) / MicrostepsPerBarRev(); }
  // Nearest position of a bar angle (microsteps).
  int64_t Microsteps(double degrees) const {
    return static_cast<int64_t>(std::llround(degrees / 360.0 * static_cast<double>(MicrostepsPerBarRev())));
  }
  // Angular resolution of one microstep (degrees).
  double ResolutionDeg() const { return 360.0 / static_cast<double>(MicrostepsPerBarRev()); }
};

}  // namespace cib::station

#endif
