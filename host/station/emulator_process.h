// Starts the firmware emulator `cibfw-sim` as a child process for a simulated session: it creates
// a pseudo-terminal and prints "pty: PATH"; the station connects to that path. Stops (SIGTERM, then
// SIGKILL) when destroyed. Also restarts it, for the fault campaign's "emulator killed" case.
#ifndef CIB_STATION_EMULATOR_PROCESS_H
#define CIB_STATION_EMULATOR_PROCESS_H

#include <sys/types.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace cib::station {

class EmulatorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class EmulatorProcess {
 public:
  // program: path of cibfw-sim; args: its --name=value settings (see cibfw-sim --help).
  // link_path: the emulator is asked to keep a symlink to its pty there, so that a restarted
  // emulator is found at the same path.
  EmulatorProcess(std::string program, std::vector<std::string> args, std::string link_path);
  ~EmulatorProcess();
  EmulatorProcess(const EmulatorProcess&) = delete;
  EmulatorProcess& operator=(const EmulatorProcess&) = delete;

  // Start it and wait (up to 10 s) for its pty; throws EmulatorError with its stderr if it fails.
  void Start();
  // Kill it at once (SIGKILL), like a crash or an unplugged board.
  void Kill();
  bool running() const { return pid_ > 0; }
  const std::string& pty() const { return pty_; }          // /dev/pts/N
  const std::string& link_path() const { return link_path_; }  // stable symlink to it

  // Default program: CIB_EMULATOR_PATH (set by CMake when cibfw-sim is built), or $CIB_EMULATOR.
  static std::string DefaultProgram();

 private:
  std::string program_;
  std::vector<std::string> args_;
  std::string link_path_;
  std::string pty_;
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
};

}  // namespace cib::station

#endif
