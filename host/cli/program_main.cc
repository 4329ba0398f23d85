// The main of each program cib-<program> (commands.def): `cib` runs it as `cib-<program> NAME ARGS...`
// for the commands it holds. Subcommands come from the cmd_<name>.cc compiled in (see commands.h).
#include <algorithm>
#include <exception>
#include <iostream>
#include <map>

#include "commands.h"

int main(int argc, char** argv) {
  CLI::App app{"cib: circular imaging block station (acquisition, measurement, adjustment)", "cib"};
  app.require_subcommand(1);
  auto& registry = cib::cli::Registry();
  std::sort(registry.begin(), registry.end(),
            [](const cib::cli::Command& a, const cib::cli::Command& b) { return a.name < b.name; });
  std::map<CLI::App*, cib::cli::RunFn> runners;
  for (const auto& command : registry) {
    const size_t before = app.get_subcommands({}).size();
    cib::cli::RunFn run = command.setup(app);
    const auto subs = app.get_subcommands({});
    if (subs.size() > before) runners[subs.back()] = std::move(run);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : cib::cli::kExitInvalidInput;
  }
  for (CLI::App* sub : app.get_subcommands()) {
    auto it = runners.find(sub);
    if (it == runners.end()) continue;
    try {
      return it->second();
    } catch (const std::exception& e) {
      std::cerr << "cib " << sub->get_name() << ": " << e.what() << "\n";
      return cib::cli::kExitInvalidInput;
    }
  }
  return 0;
}
