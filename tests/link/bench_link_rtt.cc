// Benchmark of the host link (not a test: it measures, docs/benchmarks.md reports):
//  * command round trip, Send() -> ack callback, over the emulator's pty (cibfw-sim, when built)
//    and over the fake firmware's pty: median, p90, p99, max;
//  * clock-sync fit over the same links: residual, shortest round trip, drift;
//  * clock-sync accuracy on synthetic clocks with known offset and drift (error of the recovered
//    host time, us).
//
// usage: bench_link_rtt [--commands N] [--sync-seconds S]
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <random>
#include <signal.h>
#include <string>
#include <thread>
#include <vector>

#include "clock_sync.h"
#include "fake_firmware.h"
#include "link.h"
#include "open_port.h"

using namespace cib::link;
using namespace std::chrono_literals;

namespace {

struct Percentiles {
  double median, p90, p99, max;
};
Percentiles Stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))]; };
  return {at(0.5), at(0.9), at(0.99), v.back()};
}

// Sequential commands: each one sent when the previous ack arrived; round trip per command (us).
std::vector<double> RoundTrips(Link& link, int n) {
  std::vector<double> rtt;
  for (int i = 0; i < n; ++i) {
    cib::clear_fault c{};
    c.host_time_us = HostNowUs();
    c.mask = 0;  // clears nothing: a command every firmware state accepts
    const int64_t t0 = HostNowUs();
    const CommandResult r = link.Send(c).get();
    const int64_t t1 = HostNowUs();
    if (r.status != 0 && r.status != 5) {  // CIB_OK, or CIB_ERR_FAULT_LATCHED: an answer either way
      std::fprintf(stderr, "command %d: %s\n", i, r.message.c_str());
      continue;
    }
    rtt.push_back(static_cast<double>(t1 - t0));
  }
  return rtt;
}

void Report(const char* what, Link& link, int n, double sync_s) {
  if (link.WaitIdentified(10s).status != 0) {
    std::printf("| %s | not identified | | | | | | |\n", what);
    return;
  }
  const std::vector<double> rtt = RoundTrips(link, n);
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(sync_s * 1000)));
  const ClockFit f = link.clock();
  const Percentiles p = Stats(rtt);
  const LinkStats s = link.stats();
  std::printf("| %s | %zu | %.0f | %.0f | %.0f | %.0f | %.1f | %.0f | %.1f | %zu/%zu |\n", what, rtt.size(), p.median, p.p90,
              p.p99, p.max, f.residual_us, f.min_rtt_us, f.drift_ppm(), f.n_used, f.n_samples);
  if (s.retransmits) std::printf("|   (%u retransmissions) |\n", s.retransmits);
}

class Emulator {
 public:
  explicit Emulator(const std::string& exe) {
    link_ = (std::filesystem::temp_directory_path() / ("cib_bench_sim_" + std::to_string(getpid()))).string();
    int out[2];
    if (pipe(out) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], 1);
      close(out[0]);
      execl(exe.c_str(), exe.c_str(), "--link", link_.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    close(out[1]);
    f_ = fdopen(out[0], "r");
    char line[512];
    ok_ = f_ && fgets(line, sizeof line, f_) && std::strncmp(line, "pty: ", 5) == 0;
  }
  ~Emulator() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int st;
      for (int i = 0; i < 200 && waitpid(pid_, &st, WNOHANG) == 0; ++i) std::this_thread::sleep_for(10ms);
      if (waitpid(pid_, &st, WNOHANG) == 0) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &st, 0);
      }
    }
    if (f_) fclose(f_);
    std::filesystem::remove(link_);
  }
  bool ok() const { return ok_; }
  const std::string& path() const { return link_; }

 private:
  pid_t pid_ = -1;
  FILE* f_ = nullptr;
  std::string link_;
  bool ok_ = false;
};

// qemu-system-arm running the mps2-an385 image in real time, UART0 on a pty.
class Qemu {
 public:
  Qemu(const std::string& qemu, const std::string& elf) {
    int out[2];
    if (pipe(out) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], 1);
      dup2(out[1], 2);
      close(out[0]);
      execl(qemu.c_str(), qemu.c_str(), "-M", "mps2-an385", "-display", "none", "-monitor", "none", "-serial", "pty",
            "-semihosting-config", "enable=on,target=native,arg=cibfw", "-kernel", elf.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    close(out[1]);
    f_ = fdopen(out[0], "r");
    char line[512];
    while (f_ && fgets(line, sizeof line, f_)) {
      const char* p = std::strstr(line, "/dev/pts/");
      if (!p) continue;
      pty_ = p;
      pty_ = pty_.substr(0, pty_.find_first_of(" \n"));
      break;
    }
  }
  ~Qemu() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int st;
      for (int i = 0; i < 200 && waitpid(pid_, &st, WNOHANG) == 0; ++i) std::this_thread::sleep_for(10ms);
      if (waitpid(pid_, &st, WNOHANG) == 0) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &st, 0);
      }
    }
    if (f_) fclose(f_);
  }
  const std::string& pty() const { return pty_; }

 private:
  pid_t pid_ = -1;
  FILE* f_ = nullptr;
  std::string pty_;
};

void SyntheticClock() {
  // 45 ppm crystal, 2.5 s offset, one way = 50 us + exponential jitter (mean 100 us), 5 % stalls of
  // 20 ms; one probe every 200 ms (the link's default), 400 probes; error at the last probe.
  std::vector<double> err, resid;
  for (uint32_t seed = 1; seed <= 50; ++seed) {
    std::mt19937 rng(seed);
    std::exponential_distribution<double> jit(1.0 / 100.0);
    std::uniform_real_distribution<double> u(0, 1);
    ClockSync cs;
    const double offset = 2.5e6, drift = 45e-6;
    auto mcu_of = [&](double h) { return static_cast<int64_t>(std::llround((h - offset) * (1 + drift))); };
    double host = 1e9;
    for (int i = 0; i < 400; ++i, host += 200000) {
      const double a = 50 + jit(rng) + (u(rng) < 0.05 ? 20000 : 0), b = 50 + jit(rng) + (u(rng) < 0.05 ? 20000 : 0);
      cs.AddSample(static_cast<int64_t>(host), static_cast<int64_t>(host + a + b), mcu_of(host + a));
    }
    const int64_t m = mcu_of(host);
    const double truth = static_cast<double>(m) / (1 + drift) + offset;
    err.push_back(std::fabs(cs.HostFromMcu(m) - truth));
    resid.push_back(cs.fit().residual_us);
  }
  const Percentiles e = Stats(err), r = Stats(resid);
  std::printf("\nsynthetic clocks (50 seeds): |host time error| median %.1f us, p90 %.1f us, max %.1f us; "
              "fit residual median %.1f us\n", e.median, e.p90, e.max, r.median);
}

}  // namespace

int main(int argc, char** argv) {
  int n = 300;
  double sync_s = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--commands")) n = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--sync-seconds")) sync_s = std::atof(argv[i + 1]);
  }
  LinkOptions lo;
  lo.ping_period_ms = 50;
  std::printf("| link | commands | rtt median (us) | p90 | p99 | max | clock residual (us) | min ping rtt (us) | drift (ppm) | samples used |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
#ifdef CIB_FW_SIM
  if (std::filesystem::exists(CIB_FW_SIM)) {
    Emulator sim(CIB_FW_SIM);
    if (sim.ok()) {
      Link link([&] { PortSelector s; s.path = sim.path(); return OpenStationPort(s); }, lo);
      link.Start();
      Report("cibfw-sim pty (115200 baud paced)", link, n, sync_s);
      link.Stop();
    }
  } else {
    std::printf("| cibfw-sim | not built | | | | | | | | |\n");
  }
#else
  std::printf("| cibfw-sim | not in this build | | | | | | | | |\n");
#endif
#if defined(CIB_MPS2_ELF) && defined(CIB_QEMU)
  if (std::filesystem::exists(CIB_MPS2_ELF)) {
    Qemu q(CIB_QEMU, CIB_MPS2_ELF);
    if (!q.pty().empty()) {
      Link link([&] { PortSelector s; s.path = q.pty(); return OpenStationPort(s); }, lo);
      link.Start();
      Report("QEMU mps2-an385 pty (real time)", link, n, sync_s);
      link.Stop();
    }
  } else {
    std::printf("| QEMU mps2-an385 | image not built | | | | | | | | |\n");
  }
#endif
  {
    cib::testing::FakeFirmware fw({});
    fw.Start();
    Link link([&] { PortSelector s; s.path = fw.path(); return OpenStationPort(s); }, lo);
    link.Start();
    Report("fake firmware pty (unpaced)", link, n, sync_s);
    link.Stop();
    fw.Stop();
  }
  SyntheticClock();
  return 0;
}
