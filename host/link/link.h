// The reliable channel to the firmware over a serial port, on the framing library (cib/frame.h).
//
// One I/O thread owns the port and all protocol state (decoder, command window, event receiver,
// clock sync); other threads talk to it through a queue and get answers through callbacks or
// futures. What it does, in the order a connection lives:
//
//  1. open the port (through the Opener: OpenStationPort re-finds a USB port by its ids after an
//     unplug); identify: identify_request every identify_period_ms until identify_reply. A firmware
//     whose protocol version or link-type fingerprints differ is refused (state kIncompatible,
//     CIB_LINK_VERSION_MISMATCH / CIB_LINK_TYPES_MISMATCH naming the types) and nothing is sent to it.
//  2. commands: Send() queues a command; the I/O thread frames it into the cib_rel_tx window
//     (4 in flight, adaptive retransmission timeout) and completes it when its ack arrives: CIB_OK,
//     or the nak code from the ack with its message from codes.def. A command not acknowledged after
//     max_tries transmissions completes with CIB_LINK_TIMEOUT; the window is then resynchronised
//     (the firmware executes in order, so a lost command would block every later one).
//     emergency_stop goes to the head of the queue and, if the window is full, is also written at
//     once outside it (the firmware executes it on arrival, whatever its seq).
//  3. events: numbered frames are delivered exactly once, in order of arrival; gaps (in the
//     numbering, or before status.events_sent) are asked for again with resend_request; events the
//     firmware no longer has (fault_event CIB_FAULT_EVENTS_LOST) are given up and counted.
//  4. firmware reset: a new boot_id in status or identify_reply. Commands in flight are dropped
//     (cib_rel_tx_resync: whether they ran is unknowable) and completed with dropped_by_reset; acks
//     of the old boot are ignored from then on; events restart at 0; the clock sync restarts; the
//     firmware is identified again; Callbacks::on_reset lists the dropped commands. Re-configuring
//     and re-homing is the daemon's job.
//  5. the port closing (unplug, emulator killed): queued and in-flight commands complete with
//     CIB_LINK_CLOSED, the port is reopened every reopen_period_ms and the firmware re-identified.
//
// Callbacks run on the I/O thread: they must return quickly and must not wait on a future of this
// link (Send from a callback is fine: it only queues).
#ifndef CIB_LINK_LINK_H
#define CIB_LINK_LINK_H

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

extern "C" {
#include "cib/frame.h"
}
#include "clock_sync.h"
#include "link_messages.h"
#include "serial_port.h"

namespace cib::link {

// Host monotonic clock (us): the time base of pings, clock sync and Incoming::host_recv_us.
int64_t HostNowUs();
// A host monotonic time (us) as Unix time (us since the epoch), with the offset between the two
// clocks taken now (the bus messages' utime and t_exposure_host_us are Unix times).
int64_t EpochUsFromHostUs(int64_t host_us);

// One message from the firmware, as it came off the wire.
struct Incoming {
  int64_t fingerprint = 0;       // LCM type hash
  const char* type = "";         // link type name ("status", "trigger_event", ...)
  std::vector<uint8_t> payload;  // the LCM encoding, fingerprint first: republished unchanged on the bus
  bool event = false;            // a numbered event (trigger, homing, fault, block)
  uint16_t event_seq = 0;        // its number
  bool resent = false;           // it came again after a resend_request
  int64_t host_recv_us = 0;      // host monotonic time of arrival (us)

  // Decodes the payload into a generated C++ type; false if it is not that type or malformed.
  template <typename T>
  bool Decode(T* out) const {
    return fingerprint == T::getHash() && out->decode(payload.data(), 0, static_cast<int>(payload.size())) >= 0;
  }
};

// How a command ended.
struct CommandResult {
  int status = 0;                // CIB_OK, a nak code (ack.status), CIB_LINK_TIMEOUT, CIB_LINK_CLOSED, CIB_LINK_*_MISMATCH
  int32_t detail = 0;            // ack.detail (code-specific, e.g. the offending value)
  std::string message;           // "ERR_NOT_HOMED: refused: the axis is not homed"
  std::string type;              // the command's type name
  uint16_t seq = 0;              // link sequence number it was sent with
  bool dropped_by_reset = false; // the firmware reset while it was in flight: it may or may not have run
  int64_t boot_id = 0;           // boot id of the firmware that answered
  int64_t mcu_time_us = 0;       // ack.mcu_time_us
  bool ok() const { return status == 0; }
};

// Outcome of the handshake.
struct IdentifyResult {
  int status = -1;                          // CIB_OK, CIB_LINK_VERSION_MISMATCH, CIB_LINK_TYPES_MISMATCH; -1 none yet
  std::string message;                      // one line for the operator
  std::vector<std::string> differing_types; // names of the link types whose fingerprints differ
  cib::identify_reply reply;                // what the firmware said
};

struct ResetInfo {
  int64_t old_boot_id = 0, new_boot_id = 0;
  std::vector<std::string> dropped;  // commands dropped in flight, "move (seq 1234)"
};

struct LinkStats {
  // host's frame decoder (cib_frame_stats)
  uint32_t frames_ok = 0, crc_errors = 0, cobs_errors = 0, too_long = 0, too_short = 0, bytes_discarded = 0;
  // commands
  uint32_t commands_sent = 0, commands_acked = 0, naks = 0, retransmits = 0, timeouts = 0;
  uint32_t stray_acks = 0;      // acks for no command in flight (duplicates, late)
  uint32_t stale_acks = 0;      // acks of a previous boot, ignored
  uint32_t dropped_by_reset = 0, dropped_by_close = 0;
  uint32_t srtt_us = 0, rto_us = 0;
  // events
  uint32_t events_delivered = 0, event_duplicates = 0, events_late = 0, gaps = 0, resend_requests = 0;
  uint32_t events_lost = 0;     // given up after CIB_FAULT_EVENTS_LOST (its detail summed)
  uint32_t reset_duplicates = 0; // events of a new boot seen before its reset was, not delivered twice
  // everything else
  uint32_t unknown_types = 0, decode_errors = 0;
  uint32_t resets = 0, reopens = 0, pings = 0, pongs = 0;
  int32_t firmware_link_errors = 0;  // status.link_errors: frames the firmware dropped
  uint64_t bytes_in = 0, bytes_out = 0;
};

struct LinkOptions {
  uint32_t initial_rto_us = 200000;  // retransmission timeout before a round trip is measured (us)
  uint8_t max_tries = 8;             // transmissions of a command before CIB_LINK_TIMEOUT
  int identify_period_ms = 300;      // identify_request repeat while waiting for the reply
  int ping_period_ms = 200;          // clock-sync probe period (0: no pings)
  int heartbeat_period_ms = 0;       // heartbeat period (0: none; the firmware's timeout must exceed it)
  int reopen_period_ms = 300;        // retry period of a closed port
  int resend_min_interval_ms = 20;   // at most one resend_request per this interval (and per 2 round trips)
  size_t max_queued = 1024;          // commands waiting for the window before Send refuses
  int not_ready_timeout_ms = 10000;  // a command queued while the firmware is not identified fails
                                     // with CIB_LINK_TIMEOUT after this long
  ClockSync::Options clock;
};

enum class LinkState { kStopped, kClosed, kIdentifying, kReady, kIncompatible };
const char* LinkStateName(LinkState s);

class Link {
 public:
  using Opener = std::function<std::unique_ptr<SerialPort>()>;
  using Done = std::function<void(const CommandResult&)>;
  struct Callbacks {
    std::function<void(const Incoming&)> on_message;           // every firmware message (events once)
    std::function<void(const IdentifyResult&)> on_identified;  // each handshake result
    std::function<void(const ResetInfo&)> on_reset;            // firmware reset seen
    std::function<void(LinkState, const std::string&)> on_state;  // state changes, with the reason
  };

  Link(Opener opener, LinkOptions options = {}, Callbacks callbacks = {});
  ~Link();
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;

  // Starts the I/O thread (opens the port, identifies). Stop() joins it; commands still queued or
  // in flight complete with CIB_LINK_CLOSED.
  void Start();
  void Stop();

  // Waits for the handshake; returns its result, or status -1 on timeout.
  IdentifyResult WaitIdentified(std::chrono::milliseconds timeout);

  // Queues a command of any link type; done runs on the I/O thread when it has ended.
  template <typename T>
  void Send(const T& msg, Done done) {
    SendRaw(T::getHash(), T::getTypeName(), Encode(msg), std::move(done));
  }
  template <typename T>
  std::future<CommandResult> Send(const T& msg) {
    auto p = std::make_shared<std::promise<CommandResult>>();
    auto f = p->get_future();
    Send(msg, [p](const CommandResult& r) { p->set_value(r); });
    return f;
  }
  void SendRaw(int64_t fingerprint, const char* type, std::vector<uint8_t> payload, Done done);

  LinkState state() const;
  LinkStats stats() const;
  ClockFit clock() const;
  // MCU time -> host monotonic time (us); false while the clock fit is not valid.
  bool HostFromMcu(int64_t mcu_us, int64_t* host_us) const;
  // Boot id of the firmware (0 before the first identify_reply or status).
  int64_t boot_id() const;
  // Path and backend of the open port ("" when closed).
  std::string port_description() const;

 private:
  struct Command {
    int64_t fingerprint;
    const char* type;
    std::vector<uint8_t> payload;
    Done done;
    bool urgent;           // emergency_stop
    bool copy_sent = false;
    int64_t queued_us = 0; // host time when Send queued it (us)
  };
  void Run();
  void OpenPort(int64_t now);
  void ClosePort(const std::string& reason);
  void Service(int64_t now);
  void HandleFrame(const cib_frame& f, int64_t now);
  void HandleAck(const Incoming& in);
  void HandleIdentify(const cib::identify_reply& r);
  void CheckBoot(int64_t boot_id);
  void Write(const uint8_t* wire, size_t n);
  void WritePlain(const std::vector<uint8_t>& payload);
  void SetState(LinkState s, const std::string& why);
  void Finish(Command& c, CommandResult r);
  void FailAll(int status, const std::string& why, bool in_flight_dropped_by_reset, std::vector<std::string>* names);
  void FailQueued(int status, const std::string& why);
  void ExpireQueued(int64_t now);
  int TimeoutMs(int64_t now) const;
  void PublishStats();

  Opener opener_;
  LinkOptions opt_;
  Callbacks cb_;

  // Shared with other threads (mu_).
  mutable std::mutex mu_;
  std::condition_variable identified_cv_;
  std::deque<Command> queue_;
  IdentifyResult identify_;
  LinkState state_ = LinkState::kStopped;
  LinkStats stats_;
  ClockFit clock_fit_;
  int64_t boot_id_shared_ = 0;
  std::string port_desc_;

  std::thread thread_;
  std::atomic<bool> stop_{false};
  int wake_fd_ = -1;

  // Owned by the I/O thread.
  std::unique_ptr<SerialPort> port_;
  cib_deframer deframer_{};
  cib_rel_tx tx_{};
  cib_event_rx events_{};
  ClockSync clock_;
  std::map<uint16_t, Command> in_flight_;  // link seq -> command
  LinkState io_state_ = LinkState::kClosed;
  bool have_boot_ = false;
  int64_t boot_id_ = 0;
  int64_t next_open_us_ = 0, next_identify_us_ = 0, next_ping_us_ = 0, next_heartbeat_us_ = 0, last_resend_us_ = 0;
  int32_t ping_id_ = 0, heartbeat_count_ = 0;
  uint16_t last_resend_first_ = 0, last_resend_last_ = 0;
  bool identified_once_ = false;
  std::string last_close_reason_ = "not opened yet";
  LinkStats io_stats_;  // counters kept by the I/O thread, copied to stats_ under mu_
  // Events delivered since the last frame carrying the current boot id, and (after a reset) those
  // of them that may have come from the new boot: see HandleFrame.
  std::deque<std::vector<uint8_t>> recent_events_, reset_suspects_;
};

}  // namespace cib::link

#endif
