// Records the LCM bus of a session into SESSION/bus.lcmlog with `lcm-logger` (Debian's liblcm-bin),
// so that `lcm-logplayer` can replay the session later (into `cib replay` or any LCM tool).
#ifndef CIB_STATION_BUS_RECORDER_H
#define CIB_STATION_BUS_RECORDER_H

#include <sys/types.h>

#include <string>

namespace cib::station {

class BusRecorder {
 public:
  // Starts lcm-logger on url writing path; throws std::runtime_error if it cannot be started.
  BusRecorder(const std::string& url, const std::string& path);
  // Stops it (SIGINT: lcm-logger flushes and closes the log).
  ~BusRecorder();
  BusRecorder(const BusRecorder&) = delete;
  BusRecorder& operator=(const BusRecorder&) = delete;

 private:
  pid_t pid_ = -1;
};

}  // namespace cib::station

#endif
