#include "emulator_process.h"

#include "child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace cib::station {

EmulatorProcess::EmulatorProcess(std::string program, std::vector<std::string> args, std::string link_path)
    : program_(std::move(program)), args_(std::move(args)), link_path_(std::move(link_path)) {}

EmulatorProcess::~EmulatorProcess() {
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 50; ++i) {
      if (::waitpid(pid_, nullptr, WNOHANG) == pid_) {
        pid_ = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (pid_ > 0) Kill();
  }
  if (stdout_fd_ >= 0) ::close(stdout_fd_);
}

std::unique_ptr<EmulatorProcess> EmulatorProcess::Qemu(std::string program, std::string image,
                                                       std::vector<std::string> settings, std::string link_path) {
  if (::access(image.c_str(), R_OK) != 0) {
    std::string looked;
    for (const std::string& c : QemuImageCandidates()) looked += (looked.empty() ? "" : ", ") + c;
    throw EmulatorError("the mps2-an385 image " + image + " is missing (looked for " + looked + "); build it from the "
                        "source folder with `cmake --preset arm && cmake --build --preset arm` (it goes to "
                        "build/arm/firmware/ports/mps2-an385/), or give its path with --qemu-image");
  }
  // The settings reach the firmware as its semihosting command line (argv[0] "cibfw"); a comma would
  // end QEMU's option value, so it is refused rather than passed on cut. `-icount shift=0,sleep=off`:
  // deterministic virtual time (one instruction = 1 ns) that skips the image's idle periods, as the
  // firmware's QEMU scenarios run it. In real time (no -icount, or sleep=on) the image stops with
  // FAULT_STEP_UNDERRUN within the first hundred steps of homing, even with QEMU at real-time
  // priority: its step interrupts then come late. The price: the MCU clock does not follow the host's
  // (no heartbeat; the clock sync fits a clock that runs in bursts).
  std::string semihosting = "enable=on,target=native,arg=cibfw";
  for (const std::string& s : settings) {
    if (s.find(',') != std::string::npos) throw EmulatorError("emulator setting \"" + s + "\": no commas under QEMU");
    semihosting += ",arg=" + s;
  }
  auto e = std::make_unique<EmulatorProcess>(std::move(program),
                                             std::vector<std::string>{"-M", "mps2-an385", "-display", "none", "-monitor",
                                                                      "none", "-serial", "pty", "-semihosting-config",
                                                                      semihosting, "-icount", "shift=0,sleep=off",
                                                                      "-kernel", image},
                                             std::move(link_path));
  e->qemu_ = true;
  return e;
}

std::string EmulatorProcess::DefaultQemu() {
  if (const char* env = std::getenv("CIB_QEMU")) return env;
  return "qemu-system-arm";
}

std::vector<std::string> EmulatorProcess::QemuImageCandidates() {
  std::vector<std::string> c;
  if (const char* env = std::getenv("CIB_QEMU_IMAGE")) c.push_back(env);
#ifdef CIB_QEMU_IMAGE_PATH
  c.push_back(CIB_QEMU_IMAGE_PATH);  // the image this build was configured with (CIB_ARM_IMAGE_DIR or its sub-build)
#endif
#ifdef CIB_ARM_PRESET_IMAGE_PATH
  c.push_back(CIB_ARM_PRESET_IMAGE_PATH);  // where `cmake --preset arm && cmake --build --preset arm` puts it
#endif
  if (c.empty()) c.push_back("cibfw-mps2.elf");
  return c;
}

std::string EmulatorProcess::DefaultQemuImage() {
  const std::vector<std::string> c = QemuImageCandidates();
  for (const std::string& path : c)
    if (::access(path.c_str(), R_OK) == 0) return path;
  return c.front();
}

std::string EmulatorProcess::DefaultProgram() {
  if (const char* env = std::getenv("CIB_EMULATOR")) return env;
#ifdef CIB_EMULATOR_PATH
  return CIB_EMULATOR_PATH;
#else
  return "cibfw-sim";
#endif
}

void EmulatorProcess::Start() {
  if (pid_ > 0) throw EmulatorError("the emulator is running already");
  if (stdout_fd_ >= 0) ::close(stdout_fd_);
  int out[2];
  if (::pipe2(out, O_CLOEXEC) != 0) throw EmulatorError(std::string("pipe: ") + std::strerror(errno));
  std::vector<std::string> argv_s = {program_};
  argv_s.insert(argv_s.end(), args_.begin(), args_.end());
  if (!link_path_.empty()) {
    ::unlink(link_path_.c_str());
    if (!qemu_) argv_s.push_back("--link=" + link_path_);  // QEMU's symlink is made here, below
  }
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw EmulatorError(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // The emulator dies with its parent: a station process killed outright leaves no emulator behind.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    UnblockSignalsInChild();
    ::dup2(out[1], STDOUT_FILENO);
    if (qemu_) ::dup2(out[1], STDERR_FILENO);  // QEMU names its pty on stderr
    ::execvp(argv[0], argv.data());
    std::fprintf(stderr, "cannot start the emulator %s: %s\n", argv[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(out[1]);
  pid_ = pid;
  stdout_fd_ = out[0];
  // Read "pty: PATH\n" (cibfw-sim) or "char device redirected to /dev/pts/N (label serial0)\n" (QEMU).
  std::string line;
  const std::string what = qemu_ ? "QEMU" : "the emulator";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  auto complete = [&] {
    for (size_t nl; (nl = line.find('\n')) != std::string::npos; line.erase(0, nl + 1))  // QEMU's other lines
      if (!qemu_ || line.find("/dev/pts/") < nl) return true;
    return false;
  };
  while (!complete()) {
    pollfd p{stdout_fd_, POLLIN, 0};
    const int left = static_cast<int>(
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count());
    if (left <= 0 || ::poll(&p, 1, left) <= 0) {
      Kill();
      throw EmulatorError(what + " (" + program_ + ") printed no pty path within 10 s");
    }
    char buf[256];
    const ssize_t n = ::read(stdout_fd_, buf, sizeof buf);
    if (n <= 0) {
      int status = 0;
      ::waitpid(pid_, &status, 0);
      pid_ = -1;
      throw EmulatorError(what + " (" + program_ + ") exited before printing its pty (status " +
                          std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")" +
                          (line.empty() ? "" : ": " + line.substr(0, line.find('\n'))));
    }
    line.append(buf, static_cast<size_t>(n));
  }
  line = line.substr(0, line.find('\n'));
  if (qemu_) {
    const size_t p = line.find("/dev/pts/");
    if (p == std::string::npos) {
      Kill();
      throw EmulatorError("QEMU printed \"" + line + "\" instead of naming its pty");
    }
    pty_ = line.substr(p, line.find_first_of(" \t", p) - p);
    if (!link_path_.empty() && ::symlink(pty_.c_str(), link_path_.c_str()) != 0) {
      Kill();
      throw EmulatorError("cannot link " + link_path_ + " to " + pty_ + ": " + std::strerror(errno));
    }
    return;
  }
  if (line.rfind("pty: ", 0) != 0) {
    Kill();
    throw EmulatorError("the emulator printed \"" + line + "\" instead of \"pty: PATH\"");
  }
  pty_ = line.substr(5);
}

void EmulatorProcess::Kill() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGKILL);
  ::waitpid(pid_, nullptr, 0);
  pid_ = -1;
}

}  // namespace cib::station
