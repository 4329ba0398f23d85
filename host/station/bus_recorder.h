// Records the LCM bus of a session into SESSION/bus.lcmlog, in LCM's own log format (lcm::LogFile,
// what lcm-logger writes), so that `cib replay` or `lcm-logplayer` can replay the session later.
// It listens through bus::OpenBus (its sockets on loopback with ttl=0, where the session talks),
// on a thread of its own; every message, whatever its channel.
#ifndef CIB_STATION_BUS_RECORDER_H
#define CIB_STATION_BUS_RECORDER_H

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace cib::station {

class BusRecorder {
 public:
  // Starts recording url into path; throws std::runtime_error naming what failed (bus, file).
  BusRecorder(const std::string& url, const std::string& path);
  // Stops and closes the log (what was received until then is in it).
  ~BusRecorder();
  BusRecorder(const BusRecorder&) = delete;
  BusRecorder& operator=(const BusRecorder&) = delete;

  int64_t events() const { return events_; }  // messages written

 private:
  void On(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  std::unique_ptr<lcm::LCM> lcm_;
  std::unique_ptr<lcm::LogFile> log_;
  std::mutex mu_;  // the log
  std::atomic<bool> stop_{false};
  std::atomic<int64_t> events_{0};
  std::thread thread_;
};

}  // namespace cib::station

#endif
