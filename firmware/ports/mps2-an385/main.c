/* mps2-an385 image: the firmware core and the simulated station under QEMU.
 *
 * Settings come from the semihosting command line (QEMU -semihosting-config enable=on,arg=...),
 * with the emulator's names (--switch-stuck=1, --miss-first=1, ...; see cibfw-sim --help), so the
 * scenario tests run the same on both. --selftest=1 homes and runs a 30-stop block inside the image
 * and ends QEMU with exit status 0 when every stop was exposed (SYS_EXIT_EXTENDED), else the
 * failing code. --exit-after-us ends QEMU after that much virtual time. */
#include <string.h>

#include "block.h"
#include "trigger.h"
#include "board.h"
#include "board/irq.h"
#include "board/timer.h"
#include "cib/codes.h"
#include "core.h"
#include "homing.h"
#include "motion.h"
#include "safety.h"
#include "semihost.h"
#include "stepper.h"
#include "settings.h"

static char cmdline[512];

/* Debug print of a labelled number on QEMU's console. */
static void put_num(const char *label, long long v) {
  char b[24];
  int i = 23, neg = v < 0;
  unsigned long long u = neg ? -(unsigned long long)v : (unsigned long long)v;
  b[i] = 0;
  do { b[--i] = (char)('0' + u % 10); u /= 10; } while (u);
  if (neg) b[--i] = '-';
  semihost_puts(label);
  semihost_puts(b + i);
  semihost_puts("\n");
}

int main(void) {
  struct sim_settings s;
  struct sim_program p;
  sim_defaults(&s);
  memset(&p, 0, sizeof p);
  p.exit_after_us = -1;
  int selftest = 0;
  int n = semihost_cmdline(cmdline, sizeof cmdline - 1);
  if (n > 0) {
    cmdline[n] = '\0';
    char *tok = strtok(cmdline, " ");
    while (tok) {
      if (strncmp(tok, "--", 2) == 0) {
        char *eq = strchr(tok, '=');
        if (eq) {
          *eq = '\0';
          if (strcmp(tok + 2, "selftest") == 0) selftest = eq[1] == '1';
          else if (settings_set(&s, &p, tok + 2, eq + 1) != 0) {
            semihost_puts("cibfw-mps2: bad setting ");
            semihost_puts(tok + 2);
            semihost_puts("\n");
            semihost_exit(2);
          }
        }
      }
      tok = strtok(0, " ");
    }
  }
  board_init(&s);
  core_init();
  if (selftest) {
    /* Home and run a 30-stop block through the core's own API; exit with the result. */
    struct fw_config c;
    config_defaults(&c);
    c.gear_ratio = s.plant.gear_ratio;
    c.microsteps_per_rev = s.plant.microsteps_per_rev;
    c.settle_us = 20000;
    c.focus_lead_us = 0;
    c.trigger_pulse_us = 10000;
    c.min_trigger_interval_us = 50000;
    c.homing_backoff = 3000;
    c.acceleration = 80000;
    int32_t detail;
    if (core_configure(&c, &detail) != CIB_OK) semihost_exit(3);
    homing_start(0);
    while (homing_active()) { core_poll(); irq_wait(); }
    put_num("cibfw-mps2 selftest: homed at us ", (long long)(board_now64() / CIB_TICKS_PER_US));
    if (!homing_homed()) semihost_exit(safety_faulted() ? 100 + __builtin_ctz(safety_faults()) : 4);
    struct block_request r;
    memset(&r, 0, sizeof r);
    r.n_stops = 30;
    r.direction = 1;
    r.settle_us = -1;
    r.trigger = 1;
    if (block_start(&r, &detail) != CIB_OK) semihost_exit(5);
    int failed = 0;
    while (block_active(0)) {
      core_poll();
      if (trigger_last_result() != CIB_OK) failed = 1;
      irq_wait();
    }
    put_num("cibfw-mps2 selftest: block done at us ", (long long)(board_now64() / CIB_TICKS_PER_US));
    put_num("cibfw-mps2 selftest: steps ", stepper_step_count());
    semihost_exit(failed || safety_faulted() ? 6 : 0);
  }
  for (;;) {
    if (!board_hung()) core_poll();
    if (p.exit_after_us >= 0 && board_now64() / CIB_TICKS_PER_US >= (uint64_t)p.exit_after_us) semihost_exit(0);
    irq_wait();
  }
}
