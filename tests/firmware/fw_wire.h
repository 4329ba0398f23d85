// Test helpers for the firmware's link: encode commands, decode everything the firmware sends.
// Used by the in-process tests (bytes captured from the simulated UART) and by the scenario
// client (bytes read from the emulator's pty or QEMU's serial socket).
#pragma once

#include <cstdint>
#include <vector>

extern "C" {
#include "cib/codes.h"
#include "cib/frame.h"
#include "cib_ack.h"
#include "cib_block_event.h"
#include "cib_clear_fault.h"
#include "cib_configure.h"
#include "cib_controlled_stop.h"
#include "cib_emergency_stop.h"
#include "cib_exposure_done.h"
#include "cib_fault_event.h"
#include "cib_heartbeat.h"
#include "cib_home.h"
#include "cib_homing_result.h"
#include "cib_identify_reply.h"
#include "cib_identify_request.h"
#include "cib_move.h"
#include "cib_ping.h"
#include "cib_pong.h"
#include "cib_program_control.h"
#include "cib_resend_request.h"
#include "cib_run_block.h"
#include "cib_shoot.h"
#include "cib_status.h"
#include "cib_trigger_event.h"
}

namespace cibtest {

using Bytes = std::vector<uint8_t>;

// LCM-encode a C message (fingerprint first).
#define CIBTEST_ENCODER(T)                                          \
  inline Bytes Encode(const T& m) {                                 \
    Bytes b(static_cast<size_t>(T##_encoded_size(&m)));             \
    T##_encode(b.data(), 0, static_cast<int>(b.size()), &m);        \
    return b;                                                       \
  }
CIBTEST_ENCODER(cib_configure)
CIBTEST_ENCODER(cib_home)
CIBTEST_ENCODER(cib_move)
CIBTEST_ENCODER(cib_run_block)
CIBTEST_ENCODER(cib_shoot)
CIBTEST_ENCODER(cib_program_control)
CIBTEST_ENCODER(cib_controlled_stop)
CIBTEST_ENCODER(cib_emergency_stop)
CIBTEST_ENCODER(cib_clear_fault)
CIBTEST_ENCODER(cib_exposure_done)
CIBTEST_ENCODER(cib_ping)
CIBTEST_ENCODER(cib_heartbeat)
CIBTEST_ENCODER(cib_identify_request)
CIBTEST_ENCODER(cib_resend_request)
#undef CIBTEST_ENCODER

// A frame with the given seq and flags around a payload.
inline Bytes Frame(uint16_t seq, uint8_t flags, const Bytes& payload) {
  Bytes out(CIB_FRAME_MAX_WIRE);
  size_t n = cib_frame_encode(seq, flags, payload.data(), payload.size(), out.data(), out.size());
  out.resize(n);
  return out;
}

// Everything the firmware sent, decoded, in arrival order per type.
struct Received {
  std::vector<cib_ack> acks;
  std::vector<cib_status> statuses;
  std::vector<cib_trigger_event> triggers;
  std::vector<cib_homing_result> homings;
  std::vector<cib_fault_event> faults;
  std::vector<cib_block_event> blocks;
  std::vector<cib_pong> pongs;
  std::vector<cib_identify_reply> identities;
  std::vector<uint16_t> event_seqs;   // seq of every event frame (including resent ones)
  uint32_t frames = 0;
  uint32_t unknown = 0;
};

// Stream decoder of the firmware's output.
class Decoder {
 public:
  Decoder() { cib_deframer_init(&df_); }
  void Feed(const uint8_t* data, size_t len, Received& r) {
    for (size_t i = 0; i < len; i++) {
      cib_frame f;
      if (cib_deframer_push(&df_, data[i], &f)) Handle(f, r);
    }
  }
  const cib_frame_stats& stats() const { return df_.stats; }

 private:
  template <typename T>
  static bool Dec(int (*dec)(const void*, int, int, T*), const cib_frame& f, std::vector<T>& out) {
    T m;
    if (dec(f.payload, 0, f.len, &m) < 0) return false;
    out.push_back(m);
    return true;
  }
  void Handle(const cib_frame& f, Received& r) {
    r.frames++;
    const int64_t fp = cib_frame_fingerprint(&f);
    if (f.flags & CIB_FLAG_EVENT) r.event_seqs.push_back(f.seq);
    if (fp == __cib_ack_get_hash()) Dec(cib_ack_decode, f, r.acks);
    else if (fp == __cib_status_get_hash()) Dec(cib_status_decode, f, r.statuses);
    else if (fp == __cib_trigger_event_get_hash()) Dec(cib_trigger_event_decode, f, r.triggers);
    else if (fp == __cib_homing_result_get_hash()) Dec(cib_homing_result_decode, f, r.homings);
    else if (fp == __cib_fault_event_get_hash()) Dec(cib_fault_event_decode, f, r.faults);
    else if (fp == __cib_block_event_get_hash()) Dec(cib_block_event_decode, f, r.blocks);
    else if (fp == __cib_pong_get_hash()) Dec(cib_pong_decode, f, r.pongs);
    else if (fp == __cib_identify_reply_get_hash()) Dec(cib_identify_reply_decode, f, r.identities);
    else r.unknown++;
  }
  cib_deframer df_;
};

// A configure message matching config_defaults() scaled for fast tests: 3200 x 10 = 32000
// microsteps per bar revolution.
inline cib_configure TestConfigure() {
  cib_configure c{};
  c.microsteps_per_rev = 3200;
  c.gear_ratio = 10;
  c.max_speed = 20000;
  c.acceleration = 80000;
  c.jerk = 0;
  c.step_pulse_ns = 2000;
  c.backlash_takeup = 200;
  c.approach_direction = 1;
  c.homing_direction = 1;
  c.homing_fast_speed = 16000;
  c.homing_slow_speed = 800;
  c.homing_backoff = 2400;
  c.home_offset = 0;
  c.home_debounce_us = 2000;
  c.lost_steps_threshold = 16;
  c.trigger_pulse_us = 50000;
  c.focus_lead_us = 100000;
  c.min_trigger_interval_us = 300000;
  c.settle_us = 100000;
  c.exposure_timeout_us = 300000;
  c.trigger_retries = 2;
  c.heartbeat_timeout_us = 0;
  c.motor_idle_timeout_us = 0;
  return c;
}

}  // namespace cibtest
