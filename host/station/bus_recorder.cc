#include "bus_recorder.h"

#include "child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace cib::station {

BusRecorder::BusRecorder(const std::string& url, const std::string& path) {
  const std::string url_arg = "--lcm-url=" + url;
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error(std::string("lcm-logger: fork: ") + std::strerror(errno));
  if (pid_ == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGINT);  // a killed station process leaves no logger behind
    UnblockSignalsInChild();
    const int null_fd = ::open("/dev/null", O_WRONLY);  // its "Logger exiting" is not the session's output
    if (null_fd >= 0) ::dup2(null_fd, STDOUT_FILENO);
    ::execlp("lcm-logger", "lcm-logger", "--quiet", "-f", url_arg.c_str(), path.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // A logger that cannot start (not installed, bad URL) exits at once: say so.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) == pid_) {
    pid_ = -1;
    throw std::runtime_error("lcm-logger could not record " + url + " (exit status " +
                             std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  }
}

BusRecorder::~BusRecorder() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGINT);
  for (int i = 0; i < 100; ++i) {
    if (::waitpid(pid_, nullptr, WNOHANG) == pid_) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid_, SIGKILL);
  ::waitpid(pid_, nullptr, 0);
}

}  // namespace cib::station
