// A firmware at the level of the acquisition's link (host/station/acquisition_link.h), for unit tests
// of the acquisition without a serial port or the emulator. Commands are answered at once (ack, or
// the nak a real firmware would give: not homed, busy, not running); the block program runs on its
// own thread, one stop every stop_period_ms: STOP_REACHED, then a trigger_event with flash-sync
// feedback; pause, resume and abort act at the next stop, as the firmware's do. The MCU clock is the
// host's monotonic clock (HostFromMcu is the identity).
//
// Faults on demand: a reset (new boot id: the program is gone, the axis unhomed, the reset reported
// as the link reports it), a reset that drops a command in flight, a fault event, a homing failure,
// trigger events that never reach the host.
#ifndef CIB_TESTS_SUPPORT_FAKE_STATION_LINK_H
#define CIB_TESTS_SUPPORT_FAKE_STATION_LINK_H

#include <atomic>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "station/acquisition_link.h"

namespace cib::testing {

class FakeStationLink : public station::AcquisitionLink {
 public:
  struct Options {
    int stop_period_ms = 30;  // from one stop of the block program to the next (well apart for the pairer)
    bool flash_sync = true;  // trigger events carry an exposure start (the flash-sync feedback)
  };
  FakeStationLink() : FakeStationLink(Options{}) {}
  explicit FakeStationLink(Options options);
  ~FakeStationLink() override;

  // AcquisitionLink
  link::IdentifyResult WaitIdentified(std::chrono::milliseconds timeout) override;
  std::future<link::CommandResult> SendRaw(int64_t fingerprint, const char* type, std::vector<uint8_t> payload) override;
  std::optional<link::Incoming> Pop(int timeout_ms) override { return inbox_.Pop(timeout_ms); }
  std::vector<link::ResetInfo> TakeResets() override { return inbox_.TakeResets(); }
  bool HostFromMcu(int64_t mcu_us, int64_t* host_us) const override;
  std::string port_description() const override { return "fake link"; }

  // Runs on the program's thread at each stop it reaches, before the trigger; may call Reset or
  // Fault. Return false to keep that stop's trigger event from the host. A program of a host-triggered
// camera (trigger = TRIGGER_HOST) fires no trigger: each stop waits for the host's exposure_done,
// which is refused as the firmware refuses it (no stop waiting, another stop).
  void OnStop(std::function<bool(int block, int stop)> hook);
  // The firmware reboots now.
  void Reset();
  // The next command of this type is dropped by a reset (it completes with dropped_by_reset).
  void ResetOnCommand(const std::string& type);
  // A fault event (the firmware latches it; the program ends ABORTED with it).
  void Fault(int code, int32_t detail = 0);
  // Homing ends with this status (CIB_OK by default).
  void SetHomingStatus(int code);

  // What the host sent: command types in order, run_block requests, trigger events sent.
  std::vector<std::string> commands() const;
  int count(const std::string& type) const;
  std::vector<std::pair<int, int>> run_blocks() const;  // (block, first_stop) of each accepted run_block
  int triggers() const;
  int64_t boot_id() const;

 private:
  struct Program {
    int block = 0, first = 0, n = 0;
    bool host = false;  // trigger = TRIGGER_HOST: each stop waits for the host's exposure_done
    std::vector<int32_t> positions;
  };
  link::CommandResult Execute(const std::string& type, int64_t fingerprint, const std::vector<uint8_t>& payload);
  void RunProgram(Program p, int generation);
  void Trigger(int block, int stop, int32_t position);
  void Event(int kind, int block, int stop, int status);
  void ResetLocked(std::vector<std::string> dropped);
  template <typename T>
  void Emit(const T& message);
  void JoinProgram();

  Options opt_;
  station::Inbox inbox_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::thread program_;
  int generation_ = 0;  // a new program or a reset ends the one running
  bool running_ = false, pause_ = false, abort_ = false, homed_ = false;
  int homing_status_ = 0;
  int64_t boot_id_ = 1;
  std::set<std::string> reset_on_;
  std::function<bool(int, int)> on_stop_;
  std::vector<std::string> commands_;
  std::vector<std::pair<int, int>> run_blocks_;
  int triggers_ = 0;
  std::pair<int, int> waiting_{-1, -1};  // stop-and-wait: the (block, stop) waiting for exposure_done
  bool exposed_ = false;                 // ... and it came
};

}  // namespace cib::testing

#endif
