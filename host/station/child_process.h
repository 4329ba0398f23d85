// What every child the station starts (the emulator, QEMU) does between fork and exec.
#ifndef CIB_STATION_CHILD_PROCESS_H
#define CIB_STATION_CHILD_PROCESS_H

#include <signal.h>

namespace cib::station {

// `cib run` and `cibd` block SIGINT and SIGTERM in all their threads and take them with sigwait. A
// child inherits that mask through exec and would then ignore the SIGTERM it is stopped with and its
// parent-death signal: call this in the child, after fork and before exec (async-signal-safe).
inline void UnblockSignalsInChild() {
  sigset_t none;
  sigemptyset(&none);
  sigprocmask(SIG_SETMASK, &none, nullptr);
}

}  // namespace cib::station

#endif
