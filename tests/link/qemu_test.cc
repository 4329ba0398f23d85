// The host link against the Cortex-M image (mps2-an385) under QEMU, on QEMU's `-serial pty`, as
// cibd would use it for hardware-in-the-loop runs. Skipped, saying so, when the image or QEMU is
// missing (the image comes from the arm build: CIB_ARM_IMAGE_DIR, or the firmware tests' sub-build).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <thread>

#include "cib/codes.h"
#include "link.h"
#include "open_port.h"

using namespace cib::link;
using namespace std::chrono_literals;

namespace {

#ifdef CIB_MPS2_ELF
constexpr const char* kElf = CIB_MPS2_ELF;
#else
constexpr const char* kElf = "";
#endif
#ifdef CIB_QEMU
constexpr const char* kQemu = CIB_QEMU;
#else
constexpr const char* kQemu = "";
#endif

bool WaitFor(const std::function<bool()>& pred, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return pred();
}

// qemu-system-arm in real time (no -icount: the MCU clock follows the host's, as a board's would),
// its UART0 on a new pty, the plant's settings by semihosting as the firmware tests pass them.
class Qemu {
 public:
  Qemu() {
    int out[2];
    if (pipe(out) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], 1);
      dup2(out[1], 2);
      close(out[0]);
      execl(kQemu, kQemu, "-M", "mps2-an385", "-display", "none", "-monitor", "none", "-serial", "pty",
            "-semihosting-config", "enable=on,target=native,arg=cibfw", "-kernel", kElf, static_cast<char*>(nullptr));
      _exit(127);
    }
    close(out[1]);
    f_ = fdopen(out[0], "r");
    char line[512];
    // "char device redirected to /dev/pts/N (label serial0)"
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

#define REQUIRE_QEMU()                                                                          \
  do {                                                                                          \
    if (!*kQemu || !std::filesystem::exists(kQemu)) GTEST_SKIP() << "qemu-system-arm not found"; \
    if (!*kElf || !std::filesystem::exists(kElf))                                               \
      GTEST_SKIP() << "mps2-an385 image not built (" << kElf << "): build preset arm, pass CIB_ARM_IMAGE_DIR"; \
  } while (0)

TEST(LinkQemu, TheCortexMImageIdentifiesAcksAndSyncsItsClock) {
  REQUIRE_QEMU();
  Qemu q;
  ASSERT_FALSE(q.pty().empty()) << "QEMU did not report its pty";
  LinkOptions lo;
  lo.ping_period_ms = 20;
  Link link([&] { PortSelector s; s.path = q.pty(); return OpenStationPort(s); }, lo);
  link.Start();
  const IdentifyResult id = link.WaitIdentified(20s);
  ASSERT_EQ(id.status, CIB_OK) << id.message;
  EXPECT_EQ(id.reply.port, cib::identify_reply::PORT_MPS2_AN385);
  const CommandResult r = link.Send(cib::home{}).get();
  EXPECT_EQ(r.status, CIB_ERR_NOT_CONFIGURED) << r.message;
  cib::clear_fault c{};
  c.mask = 0;
  EXPECT_EQ(link.Send(c).get().status, CIB_OK);
  ASSERT_TRUE(WaitFor([&] { return link.stats().pongs >= 40; }, 20s));
  const ClockFit f = link.clock();
  ASSERT_TRUE(f.valid);
  std::printf("QEMU mps2-an385: clock residual %.1f us, drift %.1f ppm, min ping rtt %.0f us, srtt %u us\n", f.residual_us,
              f.drift_ppm(), f.min_rtt_us, link.stats().srtt_us);
  link.Stop();
}

}  // namespace
