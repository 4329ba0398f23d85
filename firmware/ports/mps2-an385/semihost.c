/* ARM semihosting (see semihost.h): a BKPT 0xAB with the operation in r0 and its argument in r1. */
#include "semihost.h"

static int call(int op, void *arg) {
  register int r0 __asm__("r0") = op;
  register void *r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

int semihost_cmdline(char *buf, int cap) {
  struct { char *buf; int len; } a = {buf, cap};
  if (call(0x15 /* SYS_GET_CMDLINE */, &a) != 0) return -1;
  return a.len;
}

uint32_t semihost_time(void) { return (uint32_t)call(0x11 /* SYS_TIME */, 0); }
uint32_t semihost_clock(void) { return (uint32_t)call(0x10 /* SYS_CLOCK */, 0); }
void semihost_puts(const char *s) { call(0x04 /* SYS_WRITE0 */, (void *)s); }

void semihost_exit(int status) {
  struct { uint32_t reason, code; } a = {0x20026 /* ADP_Stopped_ApplicationExit */, (uint32_t)status};
  call(0x20 /* SYS_EXIT_EXTENDED */, &a);
  for (;;) {}
}
