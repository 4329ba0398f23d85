#include "emulator_process.h"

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
    argv_s.push_back("--link=" + link_path_);
  }
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw EmulatorError(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // The emulator dies with its parent: a station process killed outright leaves no emulator behind.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    ::dup2(out[1], STDOUT_FILENO);
    ::execvp(argv[0], argv.data());
    std::fprintf(stderr, "cannot start the emulator %s: %s\n", argv[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(out[1]);
  pid_ = pid;
  stdout_fd_ = out[0];
  // Read "pty: PATH\n" from its stdout.
  std::string line;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (line.find('\n') == std::string::npos) {
    pollfd p{stdout_fd_, POLLIN, 0};
    const int left = static_cast<int>(
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count());
    if (left <= 0 || ::poll(&p, 1, left) <= 0) {
      Kill();
      throw EmulatorError("the emulator " + program_ + " printed no pty path within 10 s");
    }
    char buf[256];
    const ssize_t n = ::read(stdout_fd_, buf, sizeof buf);
    if (n <= 0) {
      int status = 0;
      ::waitpid(pid_, &status, 0);
      pid_ = -1;
      throw EmulatorError("the emulator " + program_ + " exited before printing its pty (status " +
                          std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
    }
    line.append(buf, static_cast<size_t>(n));
  }
  line = line.substr(0, line.find('\n'));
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
