/* Lookup of the names and messages of proto/codes.def (host side; the firmware uses only the enum). */
#include "cib/codes.h"

#include <stddef.h> /* NULL */

struct code_entry {
  int value;
  const char *name;
  const char *message;
};

static const struct code_entry kCodes[] = {
#define CIB_CODE(name, value, message) {value, #name, message},
#include "codes.def"
#undef CIB_CODE
};

static const struct code_entry *find(int code) {
  for (size_t i = 0; i < sizeof kCodes / sizeof kCodes[0]; i++)
    if (kCodes[i].value == code) return &kCodes[i];
  return NULL;
}

const char *cib_code_name(int code) {
  const struct code_entry *e = find(code);
  return e ? e->name : NULL;
}

const char *cib_code_message(int code) {
  const struct code_entry *e = find(code);
  return e ? e->message : NULL;
}
