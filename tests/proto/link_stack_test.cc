// The whole framing stack between a simulated host and firmware over a damaged serial line:
// commands must execute exactly once and in order, events must arrive exactly once, whatever the
// line does to the bytes (flips, drops, insertions, duplications).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <deque>
#include <map>
#include <random>
#include <vector>

extern "C" {
#include "cib/codes.h"
#include "cib/frame.h"
}

namespace {

using Bytes = std::vector<uint8_t>;

// Fake message types: the first 8 bytes are the fingerprint, then a 2-byte number.
constexpr uint8_t kCommand = 0xC1, kAck = 0xA1, kEvent = 0xE1, kResend = 0x5E, kLost = 0x10, kStatus = 0x57;

Bytes Message(uint8_t type, uint16_t a, uint16_t b = 0) {
  Bytes m(8, type);
  m.push_back(static_cast<uint8_t>(a));
  m.push_back(static_cast<uint8_t>(a >> 8));
  m.push_back(static_cast<uint8_t>(b));
  m.push_back(static_cast<uint8_t>(b >> 8));
  return m;
}
uint16_t Field(const uint8_t* p, int i) { return static_cast<uint16_t>(p[8 + 2 * i] | p[9 + 2 * i] << 8); }

// A serial line with a fixed latency (in ticks) that damages bytes with a given probability.
class Line {
 public:
  Line(double error_rate, uint32_t seed) : rate_(error_rate), rng_(seed) {}
  void Send(const uint8_t* p, size_t n, int now) {
    for (size_t i = 0; i < n; ++i) {
      if (u_(rng_) < rate_) {
        switch (rng_() % 4) {
          case 0: q_.push_back({now, static_cast<uint8_t>(p[i] ^ (1u << (rng_() % 8)))}); break;  // flip
          case 1: break;                                                                        // drop
          case 2: q_.push_back({now, static_cast<uint8_t>(rng_())}); q_.push_back({now, p[i]}); break;  // insert
          default: q_.push_back({now, p[i]}); q_.push_back({now, p[i]}); break;                 // duplicate
        }
        ++damaged_;
      } else {
        q_.push_back({now, p[i]});
      }
    }
  }
  template <typename F>
  void Deliver(int now, F&& sink) {
    while (!q_.empty() && q_.front().first + kLatency <= now) {
      sink(q_.front().second);
      q_.pop_front();
    }
  }
  int damaged() const { return damaged_; }

 private:
  static constexpr int kLatency = 3;
  double rate_;
  std::mt19937 rng_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
  std::deque<std::pair<int, uint8_t>> q_;
  int damaged_ = 0;
};

struct Firmware {
  cib_deframer rx_frames;
  cib_rel_rx rel;
  cib_event_tx events;
  std::vector<uint16_t> executed;  // command numbers in execution order
  uint16_t next_event = 0;
  uint16_t boot = 0;  // boot id, changes at every reset
  void Init() {
    cib_deframer_init(&rx_frames);
    cib_rel_rx_init(&rel);
    cib_event_tx_init(&events);
  }
};

struct Host {
  cib_rel_tx tx;
  cib_deframer rx_frames;
  cib_event_rx events;
  std::map<uint16_t, uint16_t> seq_to_command;  // link seq -> command number
  std::vector<uint16_t> acked;                  // command numbers acknowledged
  std::vector<uint16_t> event_values;           // event payloads delivered
  int lost_reports = 0;
  uint16_t boot = 0;  // boot id of the firmware as last seen
  std::deque<uint16_t> resend_queue;  // commands dropped at a reset, to send again first
  int dropped_at_reset = 0;
};

struct Result {
  std::vector<uint16_t> executed, acked, events;
  int gave_up, damaged, lost_reports, dropped_at_reset;
};

Result RunLink(double error_rate, int n_commands, int n_events, uint32_t seed, int reset_firmware_at = -1) {
  Line to_fw(error_rate, seed), to_host(error_rate, seed + 1);
  Firmware fw;
  fw.Init();
  Host host;
  cib_rel_tx_init(&host.tx, static_cast<uint16_t>(seed * 7919u), 50000, 50);
  cib_deframer_init(&host.rx_frames);
  cib_event_rx_init(&host.events, 1);
  int next_command = 0;
  uint8_t out[CIB_FRAME_MAX_WIRE];
  int last_resend_tick = -100;
  std::vector<uint16_t> executed_before_reset;

  for (int tick = 0; tick < 400000; ++tick) {
    const uint64_t now_us = static_cast<uint64_t>(tick) * 1000;
    if (tick == reset_firmware_at) {
      // The MCU resets: all its state is gone. The host notices (boot id) and resyncs.
      executed_before_reset = fw.executed;
      fw.Init();
      fw.executed = executed_before_reset;
      fw.boot++;
      host.boot = fw.boot;
      uint16_t dropped[CIB_TX_WINDOW];
      const int n = cib_rel_tx_resync(&host.tx, dropped, CIB_TX_WINDOW);
      // The host sends the dropped commands again (after re-configuring, in the real daemon).
      for (int i = n - 1; i >= 0; --i) host.resend_queue.push_front(host.seq_to_command[dropped[i]]);
      host.dropped_at_reset += n;
      cib_event_rx_init(&host.events, 1);
    }
    // Host: send the next command when the window allows.
    if (next_command < n_commands || !host.resend_queue.empty()) {
      const bool again = !host.resend_queue.empty();
      const uint16_t number = again ? host.resend_queue.front() : static_cast<uint16_t>(next_command);
      const Bytes m = Message(kCommand, number);
      uint16_t seq;
      const uint8_t* wire;
      size_t n;
      if (cib_rel_tx_send(&host.tx, m.data(), m.size(), now_us, &seq, &wire, &n) == CIB_OK) {
        host.seq_to_command[seq] = number;
        if (again) host.resend_queue.pop_front(); else ++next_command;
        to_fw.Send(wire, n, tick);
      }
    }
    {
      uint16_t seq;
      const uint8_t* wire;
      size_t n;
      int r;
      while ((r = cib_rel_tx_poll(&host.tx, now_us, &seq, &wire, &n)) != 0)
        if (r == 1) to_fw.Send(wire, n, tick);
    }
    // Host: ask again for missing events (not more often than every 10 ticks, ~3 round trips).
    uint16_t first, last;
    if (tick - last_resend_tick >= 10 && cib_event_rx_missing(&host.events, &first, &last)) {
      const Bytes m = Message(kResend, first, last);
      const size_t n = cib_frame_encode(0, 0, m.data(), m.size(), out, sizeof out);
      to_fw.Send(out, n, tick);
      last_resend_tick = tick;
    }
    // Firmware: an event every 20 ticks (a station sends a few per stop, stops are seconds apart).
    if (tick % 20 == 0 && fw.next_event < n_events) {
      const Bytes m = Message(kEvent, fw.next_event++);
      const size_t n = cib_event_tx_send(&fw.events, m.data(), m.size(), out, sizeof out);
      to_host.Send(out, n, tick);
    }
    // Firmware: a status every 50 ticks tells the seq of its next event.
    if (tick % 50 == 0) {
      const Bytes m = Message(kStatus, fw.events.next_seq);
      const size_t n = cib_frame_encode(0, 0, m.data(), m.size(), out, sizeof out);
      to_host.Send(out, n, tick);
    }
    // Firmware receives.
    to_fw.Deliver(tick, [&](uint8_t b) {
      cib_frame f;
      if (!cib_deframer_push(&fw.rx_frames, b, &f)) return;
      if (f.payload[0] == kCommand && (f.flags & CIB_FLAG_RELIABLE)) {
        switch (cib_rel_rx_check(&fw.rel, f.seq, f.flags)) {
          case CIB_RX_EXECUTE: {
            fw.executed.push_back(Field(f.payload, 0));
            const Bytes ack = Message(kAck, f.seq, fw.boot);
            cib_rel_rx_store_ack(&fw.rel, f.seq, ack.data(), ack.size());
            const size_t n = cib_frame_encode(0, 0, ack.data(), ack.size(), out, sizeof out);
            to_host.Send(out, n, tick);
            break;
          }
          case CIB_RX_DUPLICATE: {
            size_t len;
            const uint8_t* ack = cib_rel_rx_stored_ack(&fw.rel, f.seq, &len);
            if (ack) {
              const size_t n = cib_frame_encode(0, 0, ack, len, out, sizeof out);
              to_host.Send(out, n, tick);
            }
            break;
          }
          case CIB_RX_OUT_OF_ORDER: break;
        }
      } else if (f.payload[0] == kResend) {
        const uint16_t a = Field(f.payload, 0), z = Field(f.payload, 1);
        for (uint16_t s = a;; ++s) {
          const size_t n = cib_event_tx_resend(&fw.events, s, out, sizeof out);
          if (n) {
            to_host.Send(out, n, tick);
          } else {
            const Bytes lost = Message(kLost, s);
            const size_t m = cib_frame_encode(0, 0, lost.data(), lost.size(), out, sizeof out);
            to_host.Send(out, m, tick);
          }
          if (s == z) break;
        }
      }
    });
    // Host receives.
    to_host.Deliver(tick, [&](uint8_t b) {
      cib_frame f;
      if (!cib_deframer_push(&host.rx_frames, b, &f)) return;
      if (f.payload[0] == kAck) {
        const uint16_t seq = Field(f.payload, 0);
        if (Field(f.payload, 1) != host.boot) return;  // an ack from before the reset
        if (cib_rel_tx_on_ack(&host.tx, seq, now_us)) host.acked.push_back(host.seq_to_command[seq]);
      } else if (f.payload[0] == kEvent && (f.flags & CIB_FLAG_EVENT)) {
        if (cib_event_rx_accept(&host.events, f.seq) == CIB_EVENT_DELIVER)
          host.event_values.push_back(Field(f.payload, 0));
      } else if (f.payload[0] == kStatus) {
        cib_event_rx_note_sent(&host.events, Field(f.payload, 0));
      } else if (f.payload[0] == kLost) {
        host.lost_reports++;
        cib_event_rx_forget_before(&host.events, static_cast<uint16_t>(Field(f.payload, 0) + 1));
      }
    });
    if (next_command == n_commands && host.resend_queue.empty() && cib_rel_tx_in_flight(&host.tx) == 0 && fw.next_event == n_events &&
        tick > n_events * 20 + 200 && !cib_event_rx_missing(&host.events, &first, &last))
      break;
  }
  return {fw.executed, host.acked, host.event_values, static_cast<int>(host.tx.stats.gave_up),
          to_fw.damaged() + to_host.damaged(), host.lost_reports, host.dropped_at_reset};
}

std::vector<uint16_t> Iota(int n) {
  std::vector<uint16_t> v(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) v[static_cast<size_t>(i)] = static_cast<uint16_t>(i);
  return v;
}

TEST(LinkStack, CleanLineDeliversEverythingOnce) {
  const Result r = RunLink(0.0, 300, 300, 1);
  EXPECT_EQ(r.executed, Iota(300));
  EXPECT_EQ(r.events, Iota(300));
  EXPECT_EQ(r.gave_up, 0);
}

TEST(LinkStack, DamagedLineStillExecutesEachCommandOnceInOrder) {
  for (double rate : {1e-3, 1e-2}) {
    const Result r = RunLink(rate, 500, 500, 7);
    EXPECT_GT(r.damaged, 0);
    EXPECT_EQ(r.gave_up, 0) << rate;
    EXPECT_EQ(r.executed, Iota(500)) << "commands at byte error rate " << rate;
    std::vector<uint16_t> acked = r.acked;
    std::sort(acked.begin(), acked.end());
    EXPECT_EQ(acked, Iota(500)) << "every command acknowledged once at rate " << rate;
    std::vector<uint16_t> events = r.events;
    std::sort(events.begin(), events.end());
    EXPECT_EQ(events, Iota(500)) << "events at byte error rate " << rate;
    EXPECT_EQ(r.lost_reports, 0);
  }
}

TEST(LinkStack, FirmwareResetMidStreamLosesNoCommand) {
  // A reset at a different moment in each run: the host drops what was in flight, resyncs and sends
  // those commands again. Each command is executed; only a dropped one may have been executed twice
  // (before the reset, its ack lost with it), never one the host saw acknowledged.
  int dropped_total = 0;
  for (uint32_t seed = 0; seed < 40; ++seed) {
    const Result r = RunLink(1e-3, 100, 0, seed, 300 + static_cast<int>(seed) * 3);
    EXPECT_EQ(r.gave_up, 0) << seed;
    std::vector<int> count(100, 0);
    for (uint16_t c : r.executed) count[c]++;
    int twice = 0;
    for (int c = 0; c < 100; ++c) {
      EXPECT_GE(count[static_cast<size_t>(c)], 1) << "command " << c << " never executed, seed " << seed;
      EXPECT_LE(count[static_cast<size_t>(c)], 2) << seed;
      twice += count[static_cast<size_t>(c)] == 2;
    }
    EXPECT_LE(twice, r.dropped_at_reset) << seed;
    dropped_total += r.dropped_at_reset;
  }
  EXPECT_GT(dropped_total, 0) << "the resets never hit a command in flight: the test is too weak";
}

TEST(LinkStack, ManySeedsAtAHighErrorRate) {
  for (uint32_t seed = 100; seed < 130; ++seed) {
    const Result r = RunLink(1e-2, 200, 200, seed);
    EXPECT_EQ(r.gave_up, 0) << seed;
    EXPECT_EQ(r.executed, Iota(200)) << seed;
    std::vector<uint16_t> events = r.events;
    std::sort(events.begin(), events.end());
    EXPECT_EQ(events, Iota(200)) << seed;
  }
}

}  // namespace
