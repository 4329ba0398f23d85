// A small host side for the scenario tests: starts the firmware (cibfw-sim behind a pty, or QEMU
// on a unix socket), sends reliable commands with cib_rel_tx, receives events with cib_event_rx
// (asking for resends of gaps), answers nothing itself. Deliberately minimal: the real host link
// library lives in host/link/.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "fw_wire.h"

namespace cibtest {

// A child process whose stdout is read until a line starting with prefix appears.
class Child {
 public:
  Child() = default;
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  // Start argv; returns false on failure. Stdout is captured (see WaitLine).
  bool Start(const std::vector<std::string>& argv);
  // Read stdout lines until one starts with prefix (returns the rest of it), or timeout.
  bool WaitLine(const std::string& prefix, std::string* rest, int timeout_ms);
  // Wait for exit up to timeout_ms; returns the exit status or -1.
  int Wait(int timeout_ms);
  void Kill();
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  std::string buf_;
};

class LinkClient {
 public:
  ~LinkClient();
  // Open a tty (pty slave) in raw mode.
  bool OpenTty(const std::string& path);
  // Connect to a unix socket (QEMU -serial unix:PATH,server=on).
  bool OpenUnix(const std::string& path, int timeout_ms);
  // Frame and send a reliable command; returns its seq or -1 if the window is full.
  int Send(const Bytes& payload);
  // Send a plain frame (ping, heartbeat, identify, resend).
  void SendPlain(const Bytes& payload);
  // Read, decode, ack-match, retransmit and resend-request for up to ms.
  void Pump(int ms);
  // Pump until pred() is true or timeout_ms; returns pred().
  bool WaitFor(const std::function<bool()>& pred, int timeout_ms);
  // Send a command and wait for its ack; returns the ack status or -1 on timeout.
  int Call(const Bytes& payload, int timeout_ms = 15000);
  // Send heartbeats every period_ms while pumping (0 = off).
  void SetHeartbeat(int period_ms) { hb_period_ms_ = period_ms; }

  // What the host side's deframer dropped (damage on the firmware -> host direction).
  const cib_frame_stats& frame_stats() const { return df_.stats; }

  Received rx;                    // events delivered exactly once; acks, statuses as received
  std::vector<int64_t> boot_ids;  // every distinct boot id seen, in order
  uint32_t gaps_requested = 0;    // resend requests sent

 private:
  void Write(const uint8_t* data, size_t len);
  void OnFrame(const cib_frame& f);
  int fd_ = -1;
  cib_deframer df_{};
  cib_rel_tx tx_{};
  cib_event_rx erx_{};
  int hb_period_ms_ = 0;
  int32_t hb_count_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_hb_{}, last_resend_{};
  uint64_t NowUs() const;
};

// Path of the cibfw-sim binary (set by CMake).
std::string SimBinary();

}  // namespace cibtest
