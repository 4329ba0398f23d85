// `cib`: the CIB Station command line. It only looks the command up in commands.def and replaces
// itself with the program that runs it, cib-<program> in its own folder, as git and cargo run their
// subcommands: `cib adjust P.json --out R.json` becomes `cib-adjust adjust P.json --out R.json`. So
// a command loads the libraries of its program and no others (the adjustment and the bus clients no
// OpenCV), and `cib --help` none at all. Exit status: the program's; 2 for an unknown command or no
// command; 1 when the program is missing (a partial build: its part was not configured).
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "command_table.h"

namespace {

constexpr int kExitNoProgram = 1;
constexpr int kExitUsage = 2;

// The folder of this executable (from /proc/self/exe; argv[0] as a fallback).
std::string OwnFolder(const char* argv0) {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  std::string path = n > 0 ? std::string(buf, static_cast<size_t>(n)) : std::string(argv0);
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

std::string ProgramPath(const std::string& folder, const char* program) { return folder + "/cib-" + program; }

void PrintHelp(const std::string& folder) {
  std::printf(
      "cib: circular imaging block station (acquisition, measurement, adjustment)\n"
      "Usage: cib [OPTIONS] SUBCOMMAND\n\n"
      "Options:\n"
      "  -h,--help                   Print this help message and exit\n\n"
      "Subcommands:\n");
  for (const cib::cli::CommandInfo& c : cib::cli::kCommandTable) {
    if (::access(ProgramPath(folder, c.program).c_str(), X_OK) != 0) continue;  // not built here
    std::printf("  %-27s %s\n", c.name, c.summary);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string folder = OwnFolder(argv[0]);
  if (argc < 2) {
    std::fprintf(stderr, "A subcommand is required\nRun with --help for more information.\n");
    return kExitUsage;
  }
  const std::string first = argv[1];
  if (first == "-h" || first == "--help") {
    PrintHelp(folder);
    return 0;
  }
  const cib::cli::CommandInfo* command = cib::cli::FindCommand(argv[1]);
  if (!command) {
    std::fprintf(stderr, "cib: unknown command \"%s\"\nRun with --help for more information.\n", argv[1]);
    return kExitUsage;
  }
  const std::string program = ProgramPath(folder, command->program);
  std::vector<char*> args(argv, argv + argc);
  args[0] = const_cast<char*>(program.c_str());
  args.push_back(nullptr);
  ::execv(program.c_str(), args.data());
  std::fprintf(stderr, "cib %s: cannot run %s: %s (its part is not built in this configuration?)\n", command->name,
               program.c_str(), std::strerror(errno));
  return kExitNoProgram;
}
