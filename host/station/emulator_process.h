// Starts a simulated station as a child process: the firmware emulator `cibfw-sim`, which creates a
// pseudo-terminal and prints "pty: PATH", or the firmware's Cortex-M image (mps2-an385) under
// `qemu-system-arm -serial pty`, which prints "char device redirected to /dev/pts/N"; the station
// connects to that path (through a stable symlink). Stops (SIGTERM, then SIGKILL) when destroyed.
// Also restarts it, for the fault campaign's "emulator killed" case.
#ifndef CIB_STATION_EMULATOR_PROCESS_H
#define CIB_STATION_EMULATOR_PROCESS_H

#include <sys/types.h>

#include <memory>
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
  // The mps2-an385 image under QEMU (program: qemu-system-arm). settings: the firmware's plant
  // settings as for cibfw-sim (--name=value), passed on the semihosting command line; deterministic
  // virtual time (-icount shift=0,sleep=off, see the .cc). link_path: a symlink to QEMU's pty.
  static std::unique_ptr<EmulatorProcess> Qemu(std::string program, std::string image, std::vector<std::string> settings,
                              std::string link_path);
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
  bool qemu() const { return qemu_; }

  // Default program: CIB_EMULATOR_PATH (set by CMake when cibfw-sim is built), or $CIB_EMULATOR.
  static std::string DefaultProgram();
  // Default QEMU and image: $CIB_QEMU or qemu-system-arm; $CIB_QEMU_IMAGE or CIB_QEMU_IMAGE_PATH (the
  // image of the arm build CMake was told of, or the firmware tests' sub-build).
  static std::string DefaultQemu();
  // The first of QemuImageCandidates() that exists (the first one if none does).
  static std::string DefaultQemuImage();
  // Where the mps2-an385 image may be, in order: $CIB_QEMU_IMAGE, the image this build was configured
  // with, the arm preset's build/arm/ of the source folder.
  static std::vector<std::string> QemuImageCandidates();

 private:
  bool qemu_ = false;
  std::string program_;
  std::vector<std::string> args_;  // cibfw-sim: its settings; QEMU: its whole command line
  std::string link_path_;
  std::string pty_;
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
};

}  // namespace cib::station

#endif
