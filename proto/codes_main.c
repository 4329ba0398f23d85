/* cib-codes: print the list of status and fault codes (proto/codes.def).
 *   cib-codes          aligned table
 *   cib-codes --csv    CSV with header "code,name,message" (the content of docs/codes.csv) */
#include <stdio.h>
#include <string.h>

#include "cib/codes.h"

static void csv_field(const char *s) {
  putchar('"');
  for (; *s; s++) {
    if (*s == '"') putchar('"');
    putchar(*s);
  }
  putchar('"');
}

int main(int argc, char **argv) {
  int csv = argc > 1 && strcmp(argv[1], "--csv") == 0;
  if (argc > 1 && !csv) {
    fprintf(stderr, "usage: cib-codes [--csv]\n");
    return 2;
  }
  if (csv) printf("code,name,message\n");
  for (int code = 0; code < 1000; code++) {
    const char *name = cib_code_name(code);
    if (!name) continue;
    if (csv) {
      printf("%d,%s,", code, name);
      csv_field(cib_code_message(code));
      putchar('\n');
    } else {
      printf("%4d  %-24s %s\n", code, name, cib_code_message(code));
    }
  }
  return 0;
}
