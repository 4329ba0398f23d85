// What the acquisition needs of the link to the firmware, and no more, so that a test can stand in
// for it (tests/support/fake_station_link.h):
//
//  1. WaitIdentified: the handshake's result (link.h, step 1);
//  2. SendRaw / Send: a command, whose future completes when the firmware answered it, refused it,
//     or the link gave up (CommandResult; dropped_by_reset when the firmware reset under it);
//  3. Pop / TakeResets: the firmware's messages and resets in order of arrival, left by the link's
//     I/O thread in an Inbox;
//  4. HostFromMcu: MCU time -> host monotonic time (false while the clock fit is not valid).
//
// LinkAdapter is the real thing: a link::Link and the Inbox its callbacks fill.
#ifndef CIB_STATION_ACQUISITION_LINK_H
#define CIB_STATION_ACQUISITION_LINK_H

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "link/link.h"
#include "link/link_messages.h"

namespace cib::station {

// Where the link's I/O thread leaves firmware messages and resets for the acquisition thread.
class Inbox {
 public:
  // Link callbacks that fill this inbox (give them to the Link's constructor).
  link::Link::Callbacks Callbacks();
  void Push(link::Incoming message);
  void PushReset(const link::ResetInfo& reset);
  // Next message within timeout_ms, or nullopt (at once when a reset is waiting).
  std::optional<link::Incoming> Pop(int timeout_ms);
  // Resets seen since the last call.
  std::vector<link::ResetInfo> TakeResets();
  // Every message is also handed to this observer (on the I/O thread), e.g. the LCM bridge.
  void SetObserver(std::function<void(const link::Incoming&)> observer);

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<link::Incoming> messages_;
  std::vector<link::ResetInfo> resets_;
  std::function<void(const link::Incoming&)> observer_;
};

class AcquisitionLink {
 public:
  virtual ~AcquisitionLink() = default;
  virtual link::IdentifyResult WaitIdentified(std::chrono::milliseconds timeout) = 0;
  virtual std::future<link::CommandResult> SendRaw(int64_t fingerprint, const char* type,
                                                   std::vector<uint8_t> payload) = 0;
  virtual std::optional<link::Incoming> Pop(int timeout_ms) = 0;
  virtual std::vector<link::ResetInfo> TakeResets() = 0;
  virtual bool HostFromMcu(int64_t mcu_us, int64_t* host_us) const = 0;
  // The port, for messages ("/dev/pts/3 (termios)").
  virtual std::string port_description() const = 0;

  template <typename T>
  std::future<link::CommandResult> Send(const T& message) {
    return SendRaw(T::getHash(), T::getTypeName(), link::Encode(message));
  }
};

class LinkAdapter : public AcquisitionLink {
 public:
  // The link must have been built with inbox.Callbacks().
  LinkAdapter(link::Link& link, Inbox& inbox) : link_(link), inbox_(inbox) {}
  link::IdentifyResult WaitIdentified(std::chrono::milliseconds timeout) override { return link_.WaitIdentified(timeout); }
  std::future<link::CommandResult> SendRaw(int64_t fingerprint, const char* type, std::vector<uint8_t> payload) override;
  std::optional<link::Incoming> Pop(int timeout_ms) override { return inbox_.Pop(timeout_ms); }
  std::vector<link::ResetInfo> TakeResets() override { return inbox_.TakeResets(); }
  bool HostFromMcu(int64_t mcu_us, int64_t* host_us) const override { return link_.HostFromMcu(mcu_us, host_us); }
  std::string port_description() const override { return link_.port_description(); }

 private:
  link::Link& link_;
  Inbox& inbox_;
};

}  // namespace cib::station

#endif
