// The table of `cib`'s commands (commands.def): which program runs each and its one-line summary.
// No dependencies, so that the dispatcher (cib_main.cc) stays small and starts fast.
#ifndef CIB_CLI_COMMAND_TABLE_H
#define CIB_CLI_COMMAND_TABLE_H

#include <cstring>

namespace cib::cli {

struct CommandInfo {
  const char* name;     // `cib NAME ...`
  const char* program;  // runs in the executable cib-PROGRAM beside cib
  const char* summary;  // one line for `cib --help` and `cib NAME --help`
};

inline constexpr CommandInfo kCommandTable[] = {
#define CIB_COMMAND(name, program, summary) {name, program, summary},
#include "commands.def"
#undef CIB_COMMAND
};

// The command called `name`, or nullptr.
inline const CommandInfo* FindCommand(const char* name) {
  for (const CommandInfo& c : kCommandTable)
    if (std::strcmp(c.name, name) == 0) return &c;
  return nullptr;
}

}  // namespace cib::cli

#endif  // CIB_CLI_COMMAND_TABLE_H
