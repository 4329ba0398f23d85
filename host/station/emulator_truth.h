// The emulator's truth log (cibfw-sim --truth-log, format in firmware/ports/host/main.c): for each
// shutter press, where the simulated bar really was. A simulated session's synthetic camera renders
// each frame at that angle, so the drive's error (the plant's worm periodic error, ratio error,
// backlash, a slipped belt) is in the images as it would be on a real station.
#ifndef CIB_STATION_EMULATOR_TRUTH_H
#define CIB_STATION_EMULATOR_TRUTH_H

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace cib::station {

class EmulatorTruthLog {
 public:
  explicit EmulatorTruthLog(std::string path) : path_(std::move(path)) {}
  // The bar's error (microsteps: true position minus commanded) at the press whose shutter edge the
  // firmware reported at t_trigger_mcu_us (trigger_event.t_trigger_us); nullopt when the log has no
  // such press (yet). Reads what the emulator appended since the last call.
  std::optional<double> BarErrorSteps(int64_t t_trigger_mcu_us);
  const std::string& path() const { return path_; }

 private:
  struct Press {
    uint32_t t32 = 0, ticks_per_us = 1;
    double bar_error = 0;
  };
  void ReadNew();
  std::string path_;
  uint64_t offset_ = 0;  // bytes of the file read so far (whole lines)
  std::vector<Press> presses_;
};

}  // namespace cib::station

#endif
