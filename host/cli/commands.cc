#include "commands.h"

#include <stdexcept>

#include "command_table.h"

namespace cib::cli {

const char* Summary(const char* name) {
  const CommandInfo* c = FindCommand(name);
  if (!c) throw std::logic_error(std::string("command \"") + name + "\" is not in host/cli/commands.def");
  return c->summary;
}

std::vector<Command>& Registry() {
  static std::vector<Command> registry;  // function-local: safe from static-initialisation order
  return registry;
}

}  // namespace cib::cli
