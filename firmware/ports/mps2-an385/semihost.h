/* ARM semihosting calls used by the QEMU port (QEMU: -semihosting-config enable=on,target=native). */
#ifndef CIB_SEMIHOST_H
#define CIB_SEMIHOST_H

#include <stdint.h>

/* Command line given to QEMU with -semihosting-config ...,arg=...; returns its length or -1. */
int semihost_cmdline(char *buf, int cap);
/* Host time (seconds since 1970) and centiseconds since QEMU started: entropy for the boot id. */
uint32_t semihost_time(void);
uint32_t semihost_clock(void);
/* Print a string on QEMU's stderr/stdout (debugging). */
void semihost_puts(const char *s);
/* End QEMU with an exit status (SYS_EXIT_EXTENDED). */
void semihost_exit(int status) __attribute__((noreturn));

#endif
