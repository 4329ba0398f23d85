// Subcommands of `cib`. Each part defines its subcommands in host/cli/cmd_<name>.cc and registers
// them with a static CommandRegistrar, so cib_main.cc never changes when a part is added:
//
//   static cib::cli::CommandRegistrar reg("adjust", [](CLI::App& app) {
//     auto* cmd = app.add_subcommand("adjust", "adjust a cib-project/1 document");
//     ... options ...
//     return [=]() -> int { ...; return exit_code; };
//   });
//
// The setup function adds the subcommand and returns the function that runs it; its int result is
// the process exit status. Invalid user input is reported as one line on stderr (see Fail below).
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
