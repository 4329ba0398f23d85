// The LCM bus side of cibd: firmware messages out unchanged, host messages out, commands in.
//
//  * RepublishFirmware(type, bytes): the LCM encoding that arrived over the serial link is
//    published as it is on the channel of its type (channels.h), so a logger records exactly what
//    the firmware said and any LCM tool decodes it with the generated types.
//  * Publish(channel, msg): host messages (frame_meta, block_solution, session_state, ...).
//  * CIB_COMMAND: each message is decoded as a station_command; a message that does not decode
//    (wrong type, truncated, garbage) is reported through on_error naming the channel, counted and
//    dropped. A command without valid proof of the station's key (command_auth.h; ESTOP needs
//    none) is answered ERR_NOT_AUTHORIZED with the reason, counted and logged through on_error. A
//    command outside its ranges (command_check.h) is answered at once on CIB_COMMAND_RESULT with
//    the refused field; a valid one goes to the handler, which answers (now or later, from any
//    thread) through the Reply it is given.
//  * The LCM sockets stay on loopback with ttl=0 (bus_socket.h).
//
// One bus thread runs lcm::LCM::handleTimeout; the handler and on_error run on it. Publishing is
// allowed from any thread.
#ifndef CIB_BUS_BRIDGE_H
#define CIB_BUS_BRIDGE_H

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "channels.h"
#include "cib/command_result.hpp"
#include "cib/station_command.hpp"
#include "command_auth.h"
#include "command_check.h"
#include "link/link.h"

namespace cib::bus {

struct BridgeStats {
  uint64_t republished = 0;  // firmware messages published
  uint64_t published = 0;    // host messages published
  uint64_t commands = 0;     // station_commands decoded
  uint64_t refused = 0;      // of them refused by the range checks
  uint64_t unauthorized = 0; // of them refused for want of a valid proof of the key (command_auth.h)
  uint64_t malformed = 0;    // messages on the command channel that did not decode
  uint64_t publish_errors = 0;
};

struct BridgeOptions {
  CommandLimits limits;
  std::optional<BusKey> key;  // the station's key; without one every command but ESTOP is refused
};

class Bridge {
 public:
  // Answer to a command: fills status, field and message; the bridge sets the rest.
  using Reply = std::function<void(int status, const std::string& field, const std::string& message)>;
  using Handler = std::function<void(const cib::station_command&, Reply)>;
  using ErrorSink = std::function<void(const std::string&)>;

  // Throws std::runtime_error naming the URL if LCM cannot be set up (e.g. no multicast route).
  Bridge(const std::string& url, Handler handler, ErrorSink on_error = {}, BridgeOptions options = {});
  ~Bridge();
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  void Start();  // the bus thread
  void Stop();

  // Publishes a firmware message's LCM bytes unchanged; false if its type has no channel.
  bool RepublishFirmware(const std::string& type, const uint8_t* data, size_t n);
  // The same for a message as the link delivers it (Link::Callbacks::on_message).
  bool RepublishFirmware(const cib::link::Incoming& in) { return RepublishFirmware(in.type, in.payload.data(), in.payload.size()); }
  template <typename T>
  void Publish(const std::string& channel, const T& msg) {
    std::lock_guard<std::mutex> l(publish_mu_);
    if (lcm_->publish(channel, &msg) != 0) stats_publish_errors_++; else published_++;
  }
  BridgeStats stats() const;
  const std::string& url() const { return url_; }

 private:
  void OnCommand(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void SendResult(const cib::station_command& c, int status, const std::string& field, const std::string& message);

  std::string url_;
  std::unique_ptr<lcm::LCM> lcm_;
  Handler handler_;
  ErrorSink on_error_;
  CommandLimits limits_;
  std::unique_ptr<CommandVerifier> verifier_;  // null: no key
  std::mutex publish_mu_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> republished_{0}, published_{0}, commands_{0}, refused_{0}, unauthorized_{0}, malformed_{0},
      stats_publish_errors_{0};
};

}  // namespace cib::bus

#endif
