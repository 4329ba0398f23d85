// Scenario test client (see link_client.h).
#include "link_client.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cstring>
#include <thread>

namespace cibtest {

#ifndef CIBFW_SIM_PATH
#define CIBFW_SIM_PATH "cibfw-sim"
#endif
std::string SimBinary() { return CIBFW_SIM_PATH; }

Child::~Child() { Kill(); }

bool Child::Start(const std::vector<std::string>& argv) {
  int p[2];
  if (pipe(p) != 0) return false;
  pid_ = fork();
  if (pid_ < 0) return false;
  if (pid_ == 0) {
    dup2(p[1], 1);
    close(p[0]);
    close(p[1]);
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    execv(a[0], a.data());
    _exit(127);
  }
  close(p[1]);
  out_ = p[0];
  return true;
}

bool Child::WaitLine(const std::string& prefix, std::string* rest, int timeout_ms) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    size_t nl;
    while ((nl = buf_.find('\n')) != std::string::npos) {
      std::string line = buf_.substr(0, nl);
      buf_.erase(0, nl + 1);
      if (line.rfind(prefix, 0) == 0) {
        *rest = line.substr(prefix.size());
        return true;
      }
    }
    const int left = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now()).count());
    if (left <= 0) return false;
    pollfd pf{out_, POLLIN, 0};
    if (poll(&pf, 1, left) <= 0) return false;
    char b[512];
    ssize_t n = read(out_, b, sizeof b);
    if (n <= 0) return false;
    buf_.append(b, static_cast<size_t>(n));
  }
}

int Child::Wait(int timeout_ms) {
  for (int i = 0; i < timeout_ms; i += 5) {
    int st;
    if (waitpid(pid_, &st, WNOHANG) == pid_) {
      pid_ = -1;
      return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return -1;
}

void Child::Kill() {
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    if (Wait(2000) < 0 && pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    pid_ = -1;
  }
  if (out_ >= 0) close(out_);
  out_ = -1;
}

LinkClient::~LinkClient() {
  if (fd_ >= 0) close(fd_);
}

uint64_t LinkClient::NowUs() const {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - start_).count()) + 1;
}

static void Init(cib_deframer* df, cib_rel_tx* tx, cib_event_rx* erx) {
  cib_deframer_init(df);
  cib_rel_tx_init(tx, static_cast<uint16_t>(getpid() * 7919u), 100000, 50);
  cib_event_rx_init(erx, 1);
}

bool LinkClient::OpenTty(const std::string& path) {
  fd_ = open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd_ < 0) return false;
  termios t;
  if (tcgetattr(fd_, &t) == 0) {
    cfmakeraw(&t);
    tcsetattr(fd_, TCSANOW, &t);
  }
  Init(&df_, &tx_, &erx_);
  return true;
}

bool LinkClient::OpenUnix(const std::string& path, int timeout_ms) {
  for (int waited = 0; waited < timeout_ms; waited += 20) {
    int s = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
    if (connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
      fcntl(s, F_SETFL, fcntl(s, F_GETFL) | O_NONBLOCK);
      fd_ = s;
      Init(&df_, &tx_, &erx_);
      return true;
    }
    close(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

void LinkClient::Write(const uint8_t* data, size_t len) {
  while (len) {
    ssize_t n = write(fd_, data, len);
    if (n < 0) {
      if (errno == EAGAIN) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      return;
    }
    data += n;
    len -= static_cast<size_t>(n);
  }
}

int LinkClient::Send(const Bytes& payload) {
  uint16_t seq;
  const uint8_t* wire;
  size_t n;
  if (cib_rel_tx_send(&tx_, payload.data(), payload.size(), NowUs(), &seq, &wire, &n) != CIB_OK) return -1;
  Write(wire, n);
  return seq;
}

void LinkClient::SendPlain(const Bytes& payload) {
  const Bytes w = Frame(0, 0, payload);
  Write(w.data(), w.size());
}

void LinkClient::OnFrame(const cib_frame& f) {
  const int64_t fp = cib_frame_fingerprint(&f);
  if (fp == __cib_status_get_hash()) {
    cib_status s;
    if (cib_status_decode(f.payload, 0, f.len, &s) < 0) return;
    if (boot_ids.empty() || boot_ids.back() != s.boot_id) {
      if (!boot_ids.empty()) {
        // The firmware was reset: its command sequence and event numbering start again.
        uint16_t dropped[CIB_TX_WINDOW];
        cib_rel_tx_resync(&tx_, dropped, CIB_TX_WINDOW);
        cib_event_rx_init(&erx_, 1);
      }
      boot_ids.push_back(s.boot_id);
    }
    cib_event_rx_note_sent(&erx_, static_cast<uint16_t>(s.events_sent));
    rx.statuses.push_back(s);
    return;
  }
  if (fp == __cib_ack_get_hash()) {
    cib_ack a;
    if (cib_ack_decode(f.payload, 0, f.len, &a) < 0) return;
    if (!boot_ids.empty() && a.boot_id != boot_ids.back()) return; /* from before a reset */
    cib_rel_tx_on_ack(&tx_, static_cast<uint16_t>(a.command_seq), NowUs());
    rx.acks.push_back(a);
    return;
  }
  if (f.flags & CIB_FLAG_EVENT) {
    if (cib_event_rx_accept(&erx_, f.seq) != CIB_EVENT_DELIVER) return;
    rx.event_seqs.push_back(f.seq);
  }
  // Everything else: decode by type into rx.
  uint8_t buf[CIB_FRAME_MAX_WIRE];
  const size_t n = cib_frame_encode(f.seq, 0, f.payload, f.len, buf, sizeof buf);
  static thread_local Decoder dec;
  dec.Feed(buf, n, rx);
  if (fp == __cib_fault_event_get_hash() && !rx.faults.empty() && rx.faults.back().code == CIB_FAULT_EVENTS_LOST) {
    // Give up on what the firmware no longer has.
    cib_event_rx_forget_before(&erx_, static_cast<uint16_t>(f.seq));
  }
}

void LinkClient::Pump(int ms) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  do {
    pollfd pf{fd_, POLLIN, 0};
    if (poll(&pf, 1, 2) > 0 && (pf.revents & POLLIN)) {
      uint8_t b[4096];
      ssize_t n = read(fd_, b, sizeof b);
      for (ssize_t i = 0; i < n; i++) {
        cib_frame f;
        if (cib_deframer_push(&df_, b[i], &f)) OnFrame(f);
      }
    }
    uint16_t seq;
    const uint8_t* wire;
    size_t n;
    int r;
    while ((r = cib_rel_tx_poll(&tx_, NowUs(), &seq, &wire, &n)) != 0)
      if (r == 1) Write(wire, n);
    const auto now = std::chrono::steady_clock::now();
    uint16_t first, last;
    if (now - last_resend_ > std::chrono::milliseconds(30) && cib_event_rx_missing(&erx_, &first, &last)) {
      cib_resend_request q{};
      q.first_seq = first;
      q.last_seq = last;
      SendPlain(Encode(q));
      gaps_requested++;
      last_resend_ = now;
    }
    if (hb_period_ms_ > 0 && now - last_hb_ > std::chrono::milliseconds(hb_period_ms_)) {
      cib_heartbeat h{};
      h.count = hb_count_++;
      SendPlain(Encode(h));
      last_hb_ = now;
    }
  } while (std::chrono::steady_clock::now() < end);
}

bool LinkClient::WaitFor(const std::function<bool()>& pred, int timeout_ms) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    Pump(5);
  }
  return true;
}

int LinkClient::Call(const Bytes& payload, int timeout_ms) {
  int seq = -1;
  if (!WaitFor([&] { return (seq = Send(payload)) >= 0; }, timeout_ms)) return -1;
  const size_t from = rx.acks.size();
  int status = -1;
  WaitFor([&] {
    for (size_t i = from; i < rx.acks.size(); i++)
      if (rx.acks[i].command_seq == seq) {
        status = rx.acks[i].status;
        return true;
      }
    return false;
  }, timeout_ms);
  return status;
}

}  // namespace cibtest
