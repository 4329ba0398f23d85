#include "fake_firmware.h"

#include <fcntl.h>  // fcntl
#include <poll.h>   // poll
#include <pty.h>    // openpty
#include <unistd.h> // read, write, close

#include <chrono>
#include <cstring>

extern "C" {
#include "cib/codes.h"
#include "cib/protocol.h"
#include "cib_ack.h"
#include "cib_emergency_stop.h"
#include "cib_exposure_done.h"
#include "cib_fault_event.h"
#include "cib_identify_reply.h"
#include "cib_link_types.h"
#include "cib_ping.h"
#include "cib_pong.h"
#include "cib_resend_request.h"
#include "cib_status.h"
#include "cib_trigger_event.h"
// Every link type, for the fingerprint table of identify_reply.
#include "cib_block_event.h"
#include "cib_clear_fault.h"
#include "cib_configure.h"
#include "cib_controlled_stop.h"
#include "cib_heartbeat.h"
#include "cib_home.h"
#include "cib_homing_result.h"
#include "cib_identify_request.h"
#include "cib_move.h"
#include "cib_program_control.h"
#include "cib_run_block.h"
#include "cib_shoot.h"
}

#include "termios_port.h"  // MakeRaw

namespace cib::testing {

namespace {

int64_t HostUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Encodes a C LCM message into a payload (fingerprint first).
#define FAKE_ENCODE(type, msg)                                                  \
  [&] {                                                                         \
    std::vector<uint8_t> b(static_cast<size_t>(type##_encoded_size(&(msg))));   \
    type##_encode(b.data(), 0, static_cast<int>(b.size()), &(msg));             \
    return b;                                                                   \
  }()

int64_t Fingerprint(const uint8_t* p, size_t n) {
  if (n < 8) return 0;
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = v << 8 | p[i];
  return static_cast<int64_t>(v);
}

}  // namespace

FakeFirmware::FakeFirmware(Options opt) : opt_(opt), rng_(opt.seed), host_start_us_(HostUs()), boot_id_(opt.boot_id) {
  cib_deframer_init(&rx_);
  cib_rel_rx_init(&rel_);
  cib_event_tx_init(&events_);
  OpenPty();
}

FakeFirmware::~FakeFirmware() {
  Stop();
  if (master_ >= 0) ::close(master_);
  if (slave_ >= 0) ::close(slave_);
}

void FakeFirmware::OpenPty() {
  char name[128];
  if (openpty(&master_, &slave_, name, nullptr, nullptr) != 0) {
    master_ = slave_ = -1;
    return;
  }
  // Raw from the start: with the default line discipline the pty would echo and translate bytes
  // until the host configures it. The fake keeps the slave open so that a host closing its end
  // does not hang up the master.
  cib::link::MakeRaw(slave_, CIB_LINK_BAUD);
  fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
  path_ = name;
}

std::string FakeFirmware::path() const {
  std::lock_guard<std::mutex> l(mu_);
  return path_;
}

void FakeFirmware::Start() {
  stop_ = false;
  thread_ = std::thread([this] { Run(); });
}

void FakeFirmware::Stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void FakeFirmware::SetNak(int64_t fingerprint, int code, int32_t detail) {
  std::lock_guard<std::mutex> l(mu_);
  naks_[fingerprint] = {code, detail};
}
void FakeFirmware::SetMute(bool mute) {
  std::lock_guard<std::mutex> l(mu_);
  mute_ = mute;
}
void FakeFirmware::SetHoldAcks(bool hold) {
  std::lock_guard<std::mutex> l(mu_);
  hold_acks_ = hold;
}
void FakeFirmware::InjectAck(uint16_t seq, int64_t command_type, int64_t boot_id) {
  std::lock_guard<std::mutex> l(mu_);
  cib_ack a{};
  a.mcu_time_us = McuNowUs();
  a.command_seq = seq;
  a.command_type = command_type;
  a.boot_id = boot_id;
  SendPlain(FAKE_ENCODE(cib_ack, a));
}
int FakeFirmware::last_seq_seen() const {
  std::lock_guard<std::mutex> l(mu_);
  return last_seq_seen_;
}
void FakeFirmware::SwallowEvents(int n) {
  std::lock_guard<std::mutex> l(mu_);
  swallow_ = n;
}
void FakeFirmware::ClearEventRing() {
  std::lock_guard<std::mutex> l(mu_);
  for (auto& r : events_.ring) r.valid = 0;
}
void FakeFirmware::Reset(int64_t new_boot_id, bool announce) {
  std::lock_guard<std::mutex> l(mu_);
  boot_id_ = new_boot_id;
  cib_deframer_init(&rx_);
  cib_rel_rx_init(&rel_);
  cib_event_tx_init(&events_);
  if (announce) SendStatus();  // a booting firmware reports at once
}
void FakeFirmware::PauseStatus(bool pause) {
  std::lock_guard<std::mutex> l(mu_);
  status_paused_ = pause;
}
void FakeFirmware::Unplug() {
  std::lock_guard<std::mutex> l(mu_);
  if (master_ >= 0) ::close(master_);
  if (slave_ >= 0) ::close(slave_);
  master_ = slave_ = -1;
  path_ = "/dev/pts/unplugged";
}
void FakeFirmware::Replug() {
  std::lock_guard<std::mutex> l(mu_);
  OpenPty();
  cib_deframer_init(&rx_);
}

std::vector<FakeFirmware::Executed> FakeFirmware::executed() const {
  std::lock_guard<std::mutex> l(mu_);
  return executed_;
}
int FakeFirmware::executed_count(int64_t fingerprint) const {
  std::lock_guard<std::mutex> l(mu_);
  int n = 0;
  for (const Executed& e : executed_) n += e.fingerprint == fingerprint;
  return n;
}
int FakeFirmware::events_sent() const {
  std::lock_guard<std::mutex> l(mu_);
  return events_.next_seq;
}
int FakeFirmware::resend_requests() const {
  std::lock_guard<std::mutex> l(mu_);
  return resend_requests_;
}
int FakeFirmware::heartbeats() const {
  std::lock_guard<std::mutex> l(mu_);
  return heartbeats_;
}
int FakeFirmware::pings() const {
  std::lock_guard<std::mutex> l(mu_);
  return pings_;
}
int64_t FakeFirmware::boot_id() const {
  std::lock_guard<std::mutex> l(mu_);
  return boot_id_;
}

int64_t FakeFirmware::McuNowUs() const {
  const double dt = static_cast<double>(HostUs() - host_start_us_);
  return opt_.mcu_start_us + static_cast<int64_t>(dt * (1.0 + opt_.mcu_drift));
}

void FakeFirmware::WriteWire(const uint8_t* p, size_t n) {
  if (master_ < 0) return;
  std::vector<uint8_t> out;
  out.reserve(n + 4);
  for (size_t i = 0; i < n; ++i) {
    if (opt_.error_rate_to_host > 0 && u_(rng_) < opt_.error_rate_to_host) {
      switch (rng_() % 4) {
        case 0: out.push_back(static_cast<uint8_t>(p[i] ^ (1u << (rng_() % 8)))); break;  // flip
        case 1: break;                                                                   // drop
        case 2: out.push_back(static_cast<uint8_t>(rng_())); out.push_back(p[i]); break; // insert
        default: out.push_back(p[i]); out.push_back(p[i]); break;                        // duplicate
      }
    } else {
      out.push_back(p[i]);
    }
  }
  size_t done = 0;
  while (done < out.size()) {
    const ssize_t k = ::write(master_, out.data() + done, out.size() - done);
    if (k > 0) {
      done += static_cast<size_t>(k);
    } else if (k < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd pf{master_, POLLOUT, 0};
      ::poll(&pf, 1, 5);
    } else {
      return;
    }
  }
}

void FakeFirmware::SendPlain(const std::vector<uint8_t>& payload) {
  uint8_t wire[CIB_FRAME_MAX_WIRE];
  const size_t n = cib_frame_encode(0, 0, payload.data(), payload.size(), wire, sizeof wire);
  WriteWire(wire, n);
}

void FakeFirmware::SendEvent(const std::vector<uint8_t>& payload) {
  uint8_t wire[CIB_FRAME_MAX_WIRE];
  const size_t n = cib_event_tx_send(&events_, payload.data(), payload.size(), wire, sizeof wire);
  if (swallow_ > 0) {
    --swallow_;  // numbered and kept in the ring, but lost on the way
    return;
  }
  WriteWire(wire, n);
}

void FakeFirmware::SendStatus() {
  cib_status s{};
  s.mcu_time_us = McuNowUs();
  s.state = 0;
  s.block = -1;
  s.stop = -1;
  s.link_errors = static_cast<int32_t>(rx_.stats.crc_errors + rx_.stats.cobs_errors + rx_.stats.too_long + rx_.stats.too_short);
  s.events_sent = events_.next_seq;
  s.boot_id = boot_id_;
  SendPlain(FAKE_ENCODE(cib_status, s));
}

void FakeFirmware::EmitTrigger(int16_t block, int16_t stop) {
  std::lock_guard<std::mutex> l(mu_);
  cib_trigger_event e{};
  e.mcu_time_us = McuNowUs();
  e.block = block;
  e.stop = stop;
  e.result = CIB_OK;
  e.position = stop * 100;
  e.t_trigger_us = e.mcu_time_us;
  SendEvent(FAKE_ENCODE(cib_trigger_event, e));
}

void FakeFirmware::HandleFrame(const cib_frame& f) {
  const int64_t fp = Fingerprint(f.payload, f.len);
  if (f.flags & CIB_FLAG_RELIABLE) {
    last_seq_seen_ = f.seq;
    if (mute_) return;
    const enum cib_rel_rx_verdict v = cib_rel_rx_check(&rel_, f.seq, f.flags);
    if (v == CIB_RX_OUT_OF_ORDER) {
      // Safety does not wait for a retransmission: an emergency stop runs on arrival.
      if (fp == __cib_emergency_stop_get_hash()) executed_.push_back({fp, {f.payload, f.payload + f.len}, true});
      return;
    }
    if (v == CIB_RX_DUPLICATE) {
      size_t len;
      const uint8_t* a = cib_rel_rx_stored_ack(&rel_, f.seq, &len);
      if (a && !hold_acks_) SendPlain(std::vector<uint8_t>(a, a + len));
      return;
    }
    executed_.push_back({fp, {f.payload, f.payload + f.len}, false});
    cib_ack a{};
    a.mcu_time_us = McuNowUs();
    a.command_seq = f.seq;
    a.command_type = fp;
    a.boot_id = boot_id_;
    auto it = naks_.find(fp);
    if (it != naks_.end()) {
      a.status = static_cast<int16_t>(it->second.first);
      a.detail = it->second.second;
    }
    const std::vector<uint8_t> payload = FAKE_ENCODE(cib_ack, a);
    cib_rel_rx_store_ack(&rel_, f.seq, payload.data(), payload.size());
    if (opt_.ack_delay_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(opt_.ack_delay_us));
    if (!hold_acks_) SendPlain(payload);
    return;
  }
  if (fp == __cib_identify_request_get_hash()) {
    cib_identify_reply r{};
    r.mcu_time_us = McuNowUs();
    r.protocol_version = opt_.protocol_version >= 0 ? opt_.protocol_version : CIB_PROTOCOL_VERSION;
    r.firmware_version = 100;
    r.boot_id = boot_id_;
    r.clock_hz = 1000000;
    r.port = 1;
    r.n_types = CIB_N_LINK_TYPES;
    int i = 0;
#define FAKE_FP(t) r.type_fingerprints[i++] = __cib_##t##_get_hash();
    CIB_LINK_TYPES(FAKE_FP)
#undef FAKE_FP
    if (opt_.wrong_fingerprint_index >= 0) r.type_fingerprints[opt_.wrong_fingerprint_index] ^= 0x5A5A;
    SendPlain(FAKE_ENCODE(cib_identify_reply, r));
  } else if (fp == __cib_heartbeat_get_hash()) {
    heartbeats_++;
  } else if (fp == __cib_ping_get_hash()) {
    cib_ping p;
    if (cib_ping_decode(f.payload, 0, f.len, &p) < 0) return;
    pings_++;
    cib_pong q{};
    q.mcu_time_us = McuNowUs();
    q.host_time_us = p.host_time_us;
    q.id = p.id;
    SendPlain(FAKE_ENCODE(cib_pong, q));
  } else if (fp == __cib_resend_request_get_hash()) {
    cib_resend_request q;
    if (cib_resend_request_decode(f.payload, 0, f.len, &q) < 0) return;
    resend_requests_++;
    int lost = 0;
    for (uint16_t s = static_cast<uint16_t>(q.first_seq);; ++s) {
      uint8_t wire[CIB_FRAME_MAX_WIRE];
      const size_t n = cib_event_tx_resend(&events_, s, wire, sizeof wire);
      if (n) WriteWire(wire, n); else lost++;
      if (s == static_cast<uint16_t>(q.last_seq)) break;
    }
    if (lost) {
      cib_fault_event fe{};
      fe.mcu_time_us = McuNowUs();
      fe.code = CIB_FAULT_EVENTS_LOST;
      fe.detail = lost;
      SendEvent(FAKE_ENCODE(cib_fault_event, fe));
    }
  }
}

void FakeFirmware::Run() {
  int64_t next_status = HostUs();
  uint8_t buf[1024];
  while (!stop_) {
    int fd;
    {
      std::lock_guard<std::mutex> l(mu_);
      fd = master_;
    }
    if (fd < 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    pollfd p{fd, POLLIN, 0};
    ::poll(&p, 1, 5);
    std::lock_guard<std::mutex> l(mu_);
    if (master_ < 0) continue;
    if (p.revents & POLLIN) {
      const ssize_t n = ::read(master_, buf, sizeof buf);
      for (ssize_t i = 0; i < n; ++i) {
        uint8_t b = buf[i];
        if (opt_.error_rate_to_fw > 0 && u_(rng_) < opt_.error_rate_to_fw) {
          if (rng_() % 2) continue;  // dropped
          b ^= static_cast<uint8_t>(1u << (rng_() % 8));  // flipped
        }
        cib_frame f;
        if (cib_deframer_push(&rx_, b, &f)) HandleFrame(f);
      }
    }
    const int64_t now = HostUs();
    if (opt_.status_period_ms > 0 && now >= next_status && !status_paused_) {
      SendStatus();
      next_status = now + opt_.status_period_ms * 1000LL;
    }
  }
}

}  // namespace cib::testing
