// Subcommands of `cib`, inside the program that runs them. `cib` itself (cib_main.cc) only looks the
// command up in commands.def and runs its program, cib-<program> beside it (as git and cargo run
// theirs), so a command loads only the libraries of its program. In a program each command is
// defined in host/cli/cmd_<name>.cc and registers itself with a static CommandRegistrar, so
// program_main.cc never changes when a command is added:
//
//   static cib::cli::CommandRegistrar reg("adjust", [](CLI::App& app) {
//     auto* cmd = app.add_subcommand("adjust", cib::cli::Summary("adjust"));
//     ... options ...
//     return [=]() -> int { ...; return exit_code; };
//   });
//
// The setup function adds the subcommand and returns the function that runs it; its int result is
// the process exit status. Invalid user input is reported as one line on stderr. A new command is a
// line in commands.def and its cmd_<name>.cc in its program's sources (CMakeLists.txt).
#ifndef CIB_CLI_COMMANDS_H
#define CIB_CLI_COMMANDS_H

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace cib::cli {

using RunFn = std::function<int()>;
using SetupFn = std::function<RunFn(CLI::App&)>;

struct Command {
  std::string name;  // subcommand name, used to order the help text
  SetupFn setup;
};

// The summary of a command of commands.def (throws std::logic_error for a name not listed there).
const char* Summary(const char* name);

// All registered subcommands, in registration order.
std::vector<Command>& Registry();

// Adds a subcommand to the registry at static-initialisation time.
struct CommandRegistrar {
  CommandRegistrar(std::string name, SetupFn setup) { Registry().push_back({std::move(name), std::move(setup)}); }
};

// Exit codes shared by every subcommand (the spec's codes for `cib adjust`).
constexpr int kExitOk = 0;
constexpr int kExitNotConverged = 1;  // also: the job ran but did not reach its goal
constexpr int kExitInvalidInput = 2;  // bad input: a one-line message names the field and the problem

}  // namespace cib::cli

#endif
