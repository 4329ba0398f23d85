#include "link.h"

#include <poll.h>         // poll: one wait on the port and the wake-up descriptor
#include <sys/eventfd.h>  // eventfd: Send() wakes the I/O thread
#include <unistd.h>       // read, write, close

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <random>

#include "cib/codes.h"     // CIB_OK, CIB_LINK_*
#include "cib/protocol.h"  // CIB_PROTOCOL_VERSION
#include "code_text.h"     // CodeText

namespace cib::link {

int64_t HostNowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int64_t EpochUsFromHostUs(int64_t host_us) {
  const int64_t epoch_now =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  return host_us + (epoch_now - HostNowUs());
}

const char* LinkStateName(LinkState s) {
  switch (s) {
    case LinkState::kStopped: return "stopped";
    case LinkState::kClosed: return "closed";
    case LinkState::kIdentifying: return "identifying";
    case LinkState::kReady: return "ready";
    case LinkState::kIncompatible: return "incompatible";
  }
  return "?";
}

namespace {

CommandResult Result(int status, const std::string& type, uint16_t seq, const std::string& extra = "") {
  CommandResult r;
  r.status = status;
  r.type = type;
  r.seq = seq;
  r.message = CodeText(status) + (extra.empty() ? "" : " (" + extra + ")");
  return r;
}

}  // namespace

Link::Link(Opener opener, LinkOptions options, Callbacks callbacks)
    : opener_(std::move(opener)), opt_(options), cb_(std::move(callbacks)), clock_(options.clock) {
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
}

Link::~Link() {
  Stop();
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

void Link::Start() {
  if (thread_.joinable()) return;
  stop_ = false;
  // A random first seq keeps this session's commands apart from an earlier host's (cib_rel_tx_init).
  std::random_device rd;
  cib_rel_tx_init(&tx_, static_cast<uint16_t>(rd()), opt_.initial_rto_us, opt_.max_tries);
  cib_deframer_init(&deframer_);
  cib_event_rx_init(&events_, 0);
  {
    std::lock_guard<std::mutex> l(mu_);
    state_ = LinkState::kClosed;
  }
  thread_ = std::thread([this] { Run(); });
}

void Link::Stop() {
  if (!thread_.joinable()) return;
  stop_ = true;
  const uint64_t one = 1;
  if (::write(wake_fd_, &one, sizeof one) < 0) { /* the thread also wakes on its poll timeout */ }
  thread_.join();
}

IdentifyResult Link::WaitIdentified(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> l(mu_);
  identified_cv_.wait_for(l, timeout, [this] { return identify_.status >= 0; });
  return identify_;
}

void Link::SendRaw(int64_t fingerprint, const char* type, std::vector<uint8_t> payload, Done done) {
  CommandResult refused;
  bool refuse = false;
  {
    std::lock_guard<std::mutex> l(mu_);
    if (state_ == LinkState::kStopped) {
      refused = Result(CIB_LINK_CLOSED, type, 0, "link not started");
      refuse = true;
    } else if (state_ == LinkState::kIncompatible) {
      refused = Result(identify_.status, type, 0, identify_.message);
      refuse = true;
    } else if (queue_.size() >= opt_.max_queued) {
      refused = Result(CIB_ERR_QUEUE_FULL, type, 0, "host queue of " + std::to_string(opt_.max_queued) + " commands full");
      refuse = true;
    } else {
      const bool urgent = fingerprint == cib::emergency_stop::getHash();
      Command c{fingerprint, type, std::move(payload), std::move(done), urgent};
      c.queued_us = HostNowUs();
      if (urgent) {
        // Ahead of everything not yet in the window, behind earlier emergency stops.
        auto it = queue_.begin();
        while (it != queue_.end() && it->urgent) ++it;
        queue_.insert(it, std::move(c));
      } else {
        queue_.push_back(std::move(c));
      }
    }
  }
  if (refuse) {
    if (done) done(refused);
    return;
  }
  const uint64_t one = 1;
  if (::write(wake_fd_, &one, sizeof one) < 0) { /* poll timeout picks it up */ }
}

LinkState Link::state() const {
  std::lock_guard<std::mutex> l(mu_);
  return state_;
}
LinkStats Link::stats() const {
  std::lock_guard<std::mutex> l(mu_);
  return stats_;
}
ClockFit Link::clock() const {
  std::lock_guard<std::mutex> l(mu_);
  return clock_fit_;
}
bool Link::HostFromMcu(int64_t mcu_us, int64_t* host_us) const {
  std::lock_guard<std::mutex> l(mu_);
  if (!clock_fit_.valid) return false;
  const double x = static_cast<double>(mcu_us - clock_fit_.mcu_ref_us);
  *host_us = mcu_us + static_cast<int64_t>(std::llround(clock_fit_.offset_us + clock_fit_.drift * x));
  return true;
}
int64_t Link::boot_id() const {
  std::lock_guard<std::mutex> l(mu_);
  return boot_id_shared_;
}
std::string Link::port_description() const {
  std::lock_guard<std::mutex> l(mu_);
  return port_desc_;
}

// ---- I/O thread ----------------------------------------------------------------------------

void Link::SetState(LinkState s, const std::string& why) {
  if (io_state_ == s) return;
  io_state_ = s;
  {
    std::lock_guard<std::mutex> l(mu_);
    state_ = s;
  }
  if (cb_.on_state) cb_.on_state(s, why);
}

void Link::PublishStats() {
  LinkStats s = io_stats_;
  const cib_frame_stats& d = deframer_.stats;
  s.frames_ok = d.frames_ok;
  s.crc_errors = d.crc_errors;
  s.cobs_errors = d.cobs_errors;
  s.too_long = d.too_long;
  s.too_short = d.too_short;
  s.bytes_discarded = d.bytes_discarded;
  s.retransmits = tx_.stats.retransmits;
  s.stray_acks = tx_.stats.stray_acks;
  s.srtt_us = tx_.srtt_us;
  s.rto_us = tx_.rto_us;
  s.event_duplicates = events_.duplicates;
  s.events_late = events_.late;
  s.gaps = events_.gaps_opened;
  std::lock_guard<std::mutex> l(mu_);
  stats_ = s;
  clock_fit_ = clock_.fit();
  boot_id_shared_ = have_boot_ ? boot_id_ : 0;
}

void Link::Run() {
  uint8_t buf[4096];
  while (!stop_) {
    int64_t now = HostNowUs();
    if (!port_) {
      if (now >= next_open_us_) OpenPort(now);
      if (!port_) {
        // No port: a command cannot go anywhere now, say so instead of letting it wait.
        FailQueued(CIB_LINK_CLOSED, "no port open: " + last_close_reason_);
        pollfd w{wake_fd_, POLLIN, 0};
        ::poll(&w, 1, std::max(1, static_cast<int>((next_open_us_ - now) / 1000)));
        uint64_t v;
        if (::read(wake_fd_, &v, sizeof v) < 0) { /* nothing to drain */ }
        continue;
      }
    }
    pollfd fds[2] = {{port_->fd(), POLLIN, 0}, {wake_fd_, POLLIN, 0}};
    ::poll(fds, 2, TimeoutMs(now));
    if (fds[1].revents & POLLIN) {
      uint64_t v;
      if (::read(wake_fd_, &v, sizeof v) < 0) { /* raced with another read */ }
    }
    try {
      if (fds[0].revents & POLLIN) {
        size_t n;
        while (port_ && (n = port_->ReadSome(buf, sizeof buf)) > 0) {
          io_stats_.bytes_in += n;
          const int64_t t = HostNowUs();
          for (size_t i = 0; i < n; ++i) {
            cib_frame f;
            if (cib_deframer_push(&deframer_, buf[i], &f)) HandleFrame(f, t);
          }
        }
      }
      if (port_ && (fds[0].revents & (POLLHUP | POLLERR | POLLNVAL)))
        throw PortError(CIB_LINK_CLOSED, "port " + port_->path() + " hung up");
      if (port_) Service(HostNowUs());
    } catch (const PortError& e) {
      ClosePort(e.what());
    }
    PublishStats();
  }
  if (port_) ClosePort("link stopped");
  {
    // Stopped first, so that a Send() racing with the end is refused rather than left queued.
    std::lock_guard<std::mutex> l(mu_);
    state_ = LinkState::kStopped;
  }
  FailAll(CIB_LINK_CLOSED, "link stopped", false, nullptr);
  PublishStats();
}

void Link::OpenPort(int64_t now) {
  next_open_us_ = now + opt_.reopen_period_ms * 1000LL;
  try {
    port_ = opener_();
  } catch (const std::exception& e) {
    last_close_reason_ = e.what();
    SetState(LinkState::kClosed, e.what());
    return;
  }
  if (!port_) return;
  if (identified_once_) io_stats_.reopens++;
  {
    std::lock_guard<std::mutex> l(mu_);
    port_desc_ = port_->path() + " (" + port_->backend() + ")";
  }
  {
    // A new stream: forget a half frame from the old one, keep the counters.
    const cib_frame_stats keep = deframer_.stats;
    cib_deframer_init(&deframer_);
    deframer_.stats = keep;
  }
  next_identify_us_ = now;
  SetState(LinkState::kIdentifying, "port " + port_desc_ + " open");
}

void Link::ClosePort(const std::string& reason) {
  port_.reset();
  last_close_reason_ = reason;
  {
    std::lock_guard<std::mutex> l(mu_);
    port_desc_.clear();
    identify_ = IdentifyResult{};
  }
  // Whether the commands in flight ran is unknown; the next command starts a new sequence (SYNC).
  std::vector<std::string> names;
  FailAll(CIB_LINK_CLOSED, reason, false, &names);
  io_stats_.dropped_by_close += static_cast<uint32_t>(names.size());
  uint16_t dropped[CIB_TX_WINDOW];
  cib_rel_tx_resync(&tx_, dropped, CIB_TX_WINDOW);
  next_open_us_ = HostNowUs() + opt_.reopen_period_ms * 1000LL;
  SetState(LinkState::kClosed, reason);
}

void Link::Finish(Command& c, CommandResult r) {
  PublishStats();  // a caller woken by its result sees counters that include it
  if (c.done) c.done(r);
}

void Link::FailAll(int status, const std::string& why, bool by_reset, std::vector<std::string>* names) {
  // In flight first (older), then queued; callbacks outside the lock.
  std::map<uint16_t, Command> flying;
  flying.swap(in_flight_);
  for (auto& [seq, c] : flying) {
    if (names) names->push_back(std::string(c.type) + " (seq " + std::to_string(seq) + ")");
    CommandResult r = Result(status, c.type, seq, why);
    r.dropped_by_reset = by_reset;
    Finish(c, r);
  }
  if (by_reset) return;  // queued commands never reached the old firmware: they go to the new one
  FailQueued(status, why);
}

void Link::ExpireQueued(int64_t now) {
  // While the firmware is not identified (booting, silent, wrong port) nothing leaves the queue; a
  // caller must not wait for ever.
  std::deque<Command> expired;
  {
    std::lock_guard<std::mutex> l(mu_);
    while (!queue_.empty() && now - queue_.front().queued_us > opt_.not_ready_timeout_ms * 1000LL) {
      expired.push_back(std::move(queue_.front()));
      queue_.pop_front();
    }
  }
  for (Command& c : expired)
    Finish(c, Result(CIB_LINK_TIMEOUT, c.type, 0, "firmware not identified within " + std::to_string(opt_.not_ready_timeout_ms) + " ms"));
}

void Link::FailQueued(int status, const std::string& why) {
  std::deque<Command> queued;
  {
    std::lock_guard<std::mutex> l(mu_);
    queued.swap(queue_);
  }
  for (Command& c : queued) Finish(c, Result(status, c.type, 0, why));
}

void Link::Write(const uint8_t* wire, size_t n) {
  if (!port_) return;
  port_->WriteAll(wire, n, 1000);
  io_stats_.bytes_out += n;
}

void Link::WritePlain(const std::vector<uint8_t>& payload) {
  uint8_t wire[CIB_FRAME_MAX_WIRE];
  const size_t n = cib_frame_encode(0, 0, payload.data(), payload.size(), wire, sizeof wire);
  if (n) Write(wire, n);
}

int Link::TimeoutMs(int64_t now) const {
  int64_t next = now + 100000;  // at most 100 ms asleep
  if (io_state_ == LinkState::kIdentifying) next = std::min(next, next_identify_us_);
  if (io_state_ == LinkState::kReady) {
    if (opt_.ping_period_ms > 0) next = std::min(next, next_ping_us_);
    if (opt_.heartbeat_period_ms > 0) next = std::min(next, next_heartbeat_us_);
    uint16_t a, b;
    if (cib_event_rx_missing(&events_, &a, &b)) next = std::min<int64_t>(next, last_resend_us_ + opt_.resend_min_interval_ms * 1000LL);
  }
  for (const auto& s : tx_.slots)
    if (s.used) next = std::min<int64_t>(next, static_cast<int64_t>(s.deadline_us));
  const int64_t ms = (next - now + 999) / 1000;
  return static_cast<int>(std::clamp<int64_t>(ms, 0, 100));
}

void Link::Service(int64_t now) {
  if (io_state_ == LinkState::kIdentifying && now >= next_identify_us_) {
    cib::identify_request q;
    q.host_time_us = now;
    q.protocol_version = CIB_PROTOCOL_VERSION;
    WritePlain(Encode(q));
    next_identify_us_ = now + opt_.identify_period_ms * 1000LL;
  }
  if (io_state_ == LinkState::kIncompatible) {
    FailAll(identify_.status >= 0 ? identify_.status : CIB_LINK_TYPES_MISMATCH, identify_.message, false, nullptr);
    return;
  }
  if (io_state_ != LinkState::kReady) {
    ExpireQueued(now);
    return;
  }

  // Queue -> window. The window (tx_) belongs to this thread; the queue is shared.
  for (;;) {
    Command c;
    uint16_t seq = 0;
    const uint8_t* wire = nullptr;
    size_t n = 0;
    int r;
    std::vector<uint8_t> oob;  // out-of-band copy of an emergency stop
    {
      std::lock_guard<std::mutex> l(mu_);
      if (queue_.empty()) break;
      Command& head = queue_.front();
      r = cib_rel_tx_send(&tx_, head.payload.data(), head.payload.size(), static_cast<uint64_t>(now), &seq, &wire, &n);
      if (r == CIB_ERR_QUEUE_FULL) {
        if (head.urgent && !head.copy_sent) {
          // The window is full: send a copy now with the seq the command will get. The firmware
          // executes an emergency_stop on arrival whatever its seq; if that seq is the one it
          // expects, the later in-window frame is a duplicate and gets the same stored ack.
          oob.resize(CIB_FRAME_MAX_WIRE);
          oob.resize(cib_frame_encode(tx_.next_seq, CIB_FLAG_RELIABLE, head.payload.data(), head.payload.size(), oob.data(), oob.size()));
          head.copy_sent = true;
        }
      } else {
        c = std::move(head);
        queue_.pop_front();
      }
    }
    if (r == CIB_ERR_QUEUE_FULL) {
      if (!oob.empty()) Write(oob.data(), oob.size());
      break;
    }
    if (r != CIB_OK) {
      Finish(c, Result(r, c.type, 0, "payload of " + std::to_string(c.payload.size()) + " bytes"));
      continue;
    }
    in_flight_[seq] = std::move(c);
    io_stats_.commands_sent++;
    Write(wire, n);
  }

  // Retransmissions and give-ups.
  for (;;) {
    uint16_t seq;
    const uint8_t* wire;
    size_t n;
    const int r = cib_rel_tx_poll(&tx_, static_cast<uint64_t>(now), &seq, &wire, &n);
    if (r == 0) break;
    if (r == 1) {
      Write(wire, n);
      continue;
    }
    // Gave up on seq. The firmware executes in order, so every later command waits for this one:
    // resynchronise and fail them all (the caller decides what to send again).
    auto it = in_flight_.find(seq);
    if (it != in_flight_.end()) {
      Command c = std::move(it->second);
      in_flight_.erase(it);
      io_stats_.timeouts++;
      Finish(c, Result(CIB_LINK_TIMEOUT, c.type, seq, std::to_string(opt_.max_tries) + " transmissions"));
    }
    uint16_t dropped[CIB_TX_WINDOW];
    const int k = cib_rel_tx_resync(&tx_, dropped, CIB_TX_WINDOW);
    for (int i = 0; i < k && i < CIB_TX_WINDOW; ++i) {
      auto jt = in_flight_.find(dropped[i]);
      if (jt == in_flight_.end()) continue;
      Command c = std::move(jt->second);
      in_flight_.erase(jt);
      io_stats_.timeouts++;
      Finish(c, Result(CIB_LINK_TIMEOUT, c.type, dropped[i], "an earlier command timed out; window resynchronised"));
    }
  }

  // Clock-sync probes and heartbeats.
  if (opt_.ping_period_ms > 0 && now >= next_ping_us_) {
    cib::ping p;
    p.host_time_us = now;
    p.id = ++ping_id_;
    WritePlain(Encode(p));
    io_stats_.pings++;
    next_ping_us_ = now + opt_.ping_period_ms * 1000LL;
  }
  if (opt_.heartbeat_period_ms > 0 && now >= next_heartbeat_us_) {
    cib::heartbeat h;
    h.host_time_us = now;
    h.count = ++heartbeat_count_;
    WritePlain(Encode(h));
    next_heartbeat_us_ = now + opt_.heartbeat_period_ms * 1000LL;
  }

  // Missing events: ask again, not more often than every resend interval or two round trips.
  uint16_t first, last;
  const int64_t interval = std::max<int64_t>(opt_.resend_min_interval_ms * 1000LL, 2LL * tx_.srtt_us);
  if (cib_event_rx_missing(&events_, &first, &last) && now - last_resend_us_ >= interval) {
    cib::resend_request q;
    q.host_time_us = now;
    q.first_seq = first;
    q.last_seq = last;
    WritePlain(Encode(q));
    last_resend_first_ = first;
    last_resend_last_ = last;
    last_resend_us_ = now;
    io_stats_.resend_requests++;
  }
}

void Link::CheckBoot(int64_t boot_id) {
  // boot_id() answers at once, not at the next PublishStats: a caller woken by an identify reply
  // or a status must see the boot id that came with it.
  const auto share = [&] {
    std::lock_guard<std::mutex> l(mu_);
    boot_id_shared_ = boot_id_;
  };
  if (!have_boot_) {
    have_boot_ = true;
    boot_id_ = boot_id;
    share();
    return;
  }
  if (boot_id == boot_id_) return;
  // The firmware was reset: everything it knew is gone.
  ResetInfo info;
  info.old_boot_id = boot_id_;
  info.new_boot_id = boot_id;
  boot_id_ = boot_id;
  share();
  uint16_t dropped[CIB_TX_WINDOW];
  cib_rel_tx_resync(&tx_, dropped, CIB_TX_WINDOW);
  FailAll(CIB_LINK_CLOSED, "firmware reset (boot id changed) while in flight: unknown whether it ran", true, &info.dropped);
  io_stats_.dropped_by_reset += static_cast<uint32_t>(info.dropped.size());
  io_stats_.resets++;
  cib_event_rx_init(&events_, 1);  // the new boot numbers its events from 0
  // Events delivered since the last frame with the old boot id may already be the new boot's,
  // judged by the old numbering. They will be asked for again under the new numbering; their bytes
  // (MCU times included) identify them then, so that they are not delivered twice.
  reset_suspects_ = std::move(recent_events_);
  recent_events_.clear();
  clock_.Reset();
  last_resend_us_ = 0;
  {
    std::lock_guard<std::mutex> l(mu_);
    identify_ = IdentifyResult{};
  }
  next_identify_us_ = HostNowUs();
  SetState(LinkState::kIdentifying, "firmware reset");
  if (cb_.on_reset) cb_.on_reset(info);
}

void Link::HandleIdentify(const cib::identify_reply& r) {
  IdentifyResult res;
  res.reply = r;
  if (r.protocol_version != CIB_PROTOCOL_VERSION) {
    res.status = CIB_LINK_VERSION_MISMATCH;
    res.message = CodeText(CIB_LINK_VERSION_MISMATCH) + ": firmware speaks protocol " + std::to_string(r.protocol_version) +
                  ", host " + std::to_string(CIB_PROTOCOL_VERSION);
  } else {
    const int n = std::clamp<int>(r.n_types, 0, 32);
    res.differing_types = DifferingLinkTypes(r.type_fingerprints, n);
    if (!res.differing_types.empty()) {
      res.status = CIB_LINK_TYPES_MISMATCH;
      std::string list;
      for (const std::string& t : res.differing_types) list += (list.empty() ? "" : ", ") + t;
      res.message = CodeText(CIB_LINK_TYPES_MISMATCH) + ": " + list;
    } else {
      res.status = CIB_OK;
      res.message = "firmware " + std::to_string(r.firmware_version) + " port " + std::to_string(r.port) + ", protocol " +
                    std::to_string(r.protocol_version) + ", boot id " + std::to_string(r.boot_id);
    }
  }
  const bool first = !identified_once_;
  identified_once_ = true;
  {
    std::lock_guard<std::mutex> l(mu_);
    identify_ = res;
  }
  identified_cv_.notify_all();
  if (res.status == CIB_OK) {
    if (first) cib_event_rx_init(&events_, 0);  // joining a running firmware: its first event starts the count
    next_ping_us_ = HostNowUs();
    next_heartbeat_us_ = HostNowUs();
    SetState(LinkState::kReady, res.message);
  } else {
    SetState(LinkState::kIncompatible, res.message);
  }
  if (cb_.on_identified) cb_.on_identified(res);
}

void Link::HandleAck(const Incoming& in) {
  cib::ack a;
  if (!in.Decode(&a)) {
    io_stats_.decode_errors++;
    return;
  }
  if (have_boot_ && a.boot_id != boot_id_) {
    io_stats_.stale_acks++;  // executed by a previous boot: its command was already reported dropped
    return;
  }
  const uint16_t seq = static_cast<uint16_t>(a.command_seq);
  auto it = in_flight_.find(seq);
  if (it == in_flight_.end() || it->second.fingerprint != a.command_type) {
    tx_.stats.stray_acks++;
    return;
  }
  if (!cib_rel_tx_on_ack(&tx_, seq, static_cast<uint64_t>(in.host_recv_us))) return;
  Command c = std::move(it->second);
  in_flight_.erase(it);
  CommandResult r;
  r.status = a.status;
  r.detail = a.detail;
  r.message = CodeText(a.status);
  if (a.status != CIB_OK && a.detail != 0) r.message += " (detail " + std::to_string(a.detail) + ")";
  r.type = c.type;
  r.seq = seq;
  r.boot_id = a.boot_id;
  r.mcu_time_us = a.mcu_time_us;
  io_stats_.commands_acked++;
  if (a.status != CIB_OK) io_stats_.naks++;
  Finish(c, r);
}

void Link::HandleFrame(const cib_frame& f, int64_t now) {
  Incoming in;
  in.fingerprint = cib_frame_fingerprint(&f);
  const char* name = LinkTypeName(in.fingerprint);
  if (!name) {
    io_stats_.unknown_types++;
    return;
  }
  in.type = name;
  in.payload.assign(f.payload, f.payload + f.len);
  in.event = (f.flags & CIB_FLAG_EVENT) != 0;
  in.event_seq = f.seq;
  in.resent = (f.flags & CIB_FLAG_RESENT) != 0;
  in.host_recv_us = now;

  if (in.fingerprint == cib::identify_reply::getHash()) {
    cib::identify_reply r;
    if (!in.Decode(&r)) {
      io_stats_.decode_errors++;
      return;
    }
    const int64_t before = boot_id_;
    CheckBoot(r.boot_id);
    if (boot_id_ == before) recent_events_.clear();
    HandleIdentify(r);
  } else if (io_state_ == LinkState::kIncompatible) {
    return;  // nothing from a refused firmware goes further
  } else if (in.fingerprint == cib::ack::getHash()) {
    HandleAck(in);
  } else if (in.fingerprint == cib::status::getHash()) {
    cib::status s;
    if (!in.Decode(&s)) {
      io_stats_.decode_errors++;
      return;
    }
    const uint32_t resets_before = io_stats_.resets;
    CheckBoot(s.boot_id);
    if (io_stats_.resets == resets_before) recent_events_.clear();  // everything before it was this boot's
    io_stats_.firmware_link_errors = s.link_errors;
    cib_event_rx_note_sent(&events_, static_cast<uint16_t>(s.events_sent));
  } else if (in.fingerprint == cib::pong::getHash()) {
    cib::pong p;
    if (!in.Decode(&p)) {
      io_stats_.decode_errors++;
      return;
    }
    io_stats_.pongs++;
    clock_.AddSample(p.host_time_us, now, p.mcu_time_us);
  }

  if (in.event) {
    if (cib_event_rx_accept(&events_, in.event_seq) != CIB_EVENT_DELIVER) return;  // seen before
    for (auto it = reset_suspects_.begin(); it != reset_suspects_.end(); ++it) {
      if (*it != in.payload) continue;
      reset_suspects_.erase(it);  // delivered already, before the reset was seen
      io_stats_.reset_duplicates++;
      return;
    }
    io_stats_.events_delivered++;
    recent_events_.push_back(in.payload);
    if (recent_events_.size() > CIB_EVENT_WINDOW) recent_events_.pop_front();
  }
  if (in.fingerprint == cib::fault_event::getHash()) {
    cib::fault_event fe;
    if (in.Decode(&fe) && fe.code == CIB_FAULT_EVENTS_LOST) {
      // The firmware's ring no longer holds the oldest `detail` events of the last request: they are
      // gone for good. Stop asking for them (the fault itself reports the loss to the daemon).
      const int lost = std::max(1, fe.detail);
      const int span = cib_seq_diff(last_resend_first_, last_resend_last_) + 1;
      const uint16_t upto = static_cast<uint16_t>(last_resend_first_ + std::min(lost, std::max(span, 1)));
      cib_event_rx_forget_before(&events_, upto);
      io_stats_.events_lost += static_cast<uint32_t>(lost);
    }
  }
  if (cb_.on_message) cb_.on_message(in);
}

}  // namespace cib::link
