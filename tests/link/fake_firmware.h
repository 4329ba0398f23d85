// A fake firmware behind a pseudo-terminal, for testing the host's link without the emulator: the
// same framing library and generated C types as the real firmware, none of its motion. It speaks the
// link protocol (identify, acks with stored duplicates, numbered events with a resend ring, status,
// pong) and injects faults on demand: byte errors in both directions, event frames that never leave,
// a mute command handler, a reset (new boot id), an unplug (the pty closes) and a replug.
#ifndef CIB_TESTS_LINK_FAKE_FIRMWARE_H
#define CIB_TESTS_LINK_FAKE_FIRMWARE_H

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

extern "C" {
#include "cib/frame.h"
}

namespace cib::testing {

class FakeFirmware {
 public:
  struct Options {
    int64_t boot_id = 0x0B0071;
    int32_t protocol_version = -1;     // -1: CIB_PROTOCOL_VERSION
    int wrong_fingerprint_index = -1;  // >= 0: this entry of type_fingerprints is altered
    double error_rate_to_host = 0;     // probability that a byte to the host is damaged
    double error_rate_to_fw = 0;       // probability that a byte from the host is damaged
    uint32_t seed = 1;
    int64_t mcu_start_us = 5000000;    // MCU clock when the fake starts (us)
    double mcu_drift = 0;              // MCU rate error (MCU runs at 1 + drift times host rate)
    int status_period_ms = 50;
    int64_t ack_delay_us = 0;          // the firmware takes this long to answer a command
  };
  struct Executed {
    int64_t fingerprint;
    std::vector<uint8_t> payload;
    bool out_of_band;  // an emergency_stop executed outside the sequence
  };

  explicit FakeFirmware(Options opt);
  ~FakeFirmware();

  // Path of the host's end (/dev/pts/N); changes after Replug().
  std::string path() const;
  void Start();
  void Stop();

  // Commands of this type are answered with code (and detail) instead of CIB_OK.
  void SetNak(int64_t fingerprint, int code, int32_t detail = 0);
  // Stop handling reliable frames (no execution, no acks) / resume.
  void SetMute(bool mute);
  // Execute commands but keep their acks back (the line to the host is slow) / send them again.
  void SetHoldAcks(bool hold);
  // Send an ack the fake never made: for seq, of a command type, from a given boot.
  void InjectAck(uint16_t seq, int64_t command_type, int64_t boot_id);
  // Seq of the last reliable frame received (also while muted).
  int last_seq_seen() const;
  // Send a trigger_event (a numbered event) for block/stop.
  void EmitTrigger(int16_t block, int16_t stop);
  // The next n events are numbered and kept in the ring but never sent the first time.
  void SwallowEvents(int n);
  // Forget every event in the ring (a resend request is then answered with EVENTS_LOST).
  void ClearEventRing();
  // Reboot: new boot id, command sequence and event numbering start again; with announce, a status
  // goes out at once (otherwise the new boot id shows with the next periodic status).
  void Reset(int64_t new_boot_id, bool announce = true);
  // Hold back the periodic status / send it again.
  void PauseStatus(bool pause);
  // Close the pty (the cable is pulled) / open a new one.
  void Unplug();
  void Replug();

  std::vector<Executed> executed() const;
  int executed_count(int64_t fingerprint) const;
  int events_sent() const;
  int resend_requests() const;
  int pings() const;
  int heartbeats() const;
  int64_t boot_id() const;

 private:
  void Run();
  void OpenPty();
  void HandleFrame(const cib_frame& f);
  void SendPlain(const std::vector<uint8_t>& payload);
  void SendEvent(const std::vector<uint8_t>& payload);
  void WriteWire(const uint8_t* p, size_t n);
  void SendStatus();
  int64_t McuNowUs() const;

  Options opt_;
  mutable std::mutex mu_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  int master_ = -1, slave_ = -1;
  std::string path_;
  std::mt19937 rng_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
  int64_t host_start_us_;

  cib_deframer rx_{};
  cib_rel_rx rel_{};
  cib_event_tx events_{};
  int64_t boot_id_;
  bool mute_ = false;
  bool hold_acks_ = false;
  bool status_paused_ = false;
  int last_seq_seen_ = -1;
  int swallow_ = 0;
  std::map<int64_t, std::pair<int, int32_t>> naks_;
  std::vector<Executed> executed_;
  int resend_requests_ = 0, pings_ = 0, heartbeats_ = 0;
};

}  // namespace cib::testing

#endif
