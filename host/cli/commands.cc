#include "commands.h"

namespace cib::cli {

std::vector<Command>& Registry() {
  static std::vector<Command> registry;  // function-local: safe from static-initialisation order
  return registry;
}

}  // namespace cib::cli
