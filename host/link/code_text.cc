#include "code_text.h"

#include "cib/codes.h"  // cib_code_name, cib_code_message

namespace cib {

std::string CodeText(int code) {
  const char* name = cib_code_name(code);
  const char* message = cib_code_message(code);
  if (!name) return "code " + std::to_string(code) + " (not in codes.def)";
  return std::string(name) + ": " + (message ? message : "");
}

std::string CodeName(int code) {
  const char* name = cib_code_name(code);
  return name ? name : "?";
}

}  // namespace cib
