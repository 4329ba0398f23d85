// Who may steer the station over the bus: a station_command carries proof that its sender holds
// the station's key (bus_key.h). The proof:
//   mac   = HMAC-SHA256(key, the command's LCM encoding with mac set to 32 zero bytes)
//   utime = the sender's clock (us since the Unix epoch), within +-window of the receiver's
//   nonce = random, never twice: the receiver keeps (utime, nonce) of every command it took for
//           2 x window, so a recorded command played again is refused as a replay.
// Telemetry stays open to read; ESTOP is the one action taken without proof (a local process may
// always stop the motor). Every refusal is counted by the receiver (Bridge::stats()).
#ifndef CIB_BUS_COMMAND_AUTH_H
#define CIB_BUS_COMMAND_AUTH_H

#include <cstdint>
#include <deque>
#include <mutex>
#include <set>
#include <string>
#include <utility>

#include "bus_key.h"
#include "cib/station_command.hpp"

namespace cib::bus {

// Current time (us since the Unix epoch), as utime is meant.
int64_t EpochNowUs();
// The command's MAC under key (over its encoding with mac zeroed; c is not changed).
std::array<uint8_t, 32> CommandMac(const cib::station_command& c, const BusKey& key);
// Sets c's utime (now), nonce (random) and mac; call after every other field is set.
void SignCommand(cib::station_command* c, const BusKey& key);

struct AuthCheck {
  bool ok = false;
  std::string reason;  // "", or one line: "no proof of the station's key (mac is empty)", ...
};

class CommandVerifier {
 public:
  explicit CommandVerifier(BusKey key, int64_t window_us = 30'000'000) : key_(std::move(key)), window_us_(window_us) {}
  // Checks the proof against the receiver's clock now_us; an accepted command's (utime, nonce) is
  // remembered. Thread-safe.
  AuthCheck Verify(const cib::station_command& c, int64_t now_us);

 private:
  BusKey key_;
  int64_t window_us_;
  std::mutex mu_;
  std::set<std::pair<int64_t, int64_t>> seen_;       // (utime, nonce) taken
  std::deque<std::pair<int64_t, int64_t>> by_age_;   // the same, oldest first
};

}  // namespace cib::bus

#endif
