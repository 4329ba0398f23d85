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
#include "scheduler.h"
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

/* --bench-isr=1: instruction counts of the step interrupt and of the planner per step, measured
 * with the virtual clock of -icount shift=0 (one instruction = 1 ns = 1/40 tick of the 25 MHz timer).
 * Prints the numbers and exits. */
#define BENCH_N 20000u
static uint64_t elapsed_instr(uint32_t t0, uint32_t t1) { return (uint64_t)(uint32_t)(t1 - t0) * 40u; }

/* Instructions per step of the core step interrupt (stepper_event) for a STEP pulse of pulse_ns:
 * 2000 ns takes two interrupts (step, unstep), 200 ns one (the pulse is timed inside). */
static uint64_t bench_core(int32_t pulse_ns, uint32_t interval, uint64_t *base_out) {
  fw_config c;
  config_defaults(&c);
  c.step_pulse_ns = pulse_ns;
  int32_t detail;
  core_configure(&c, &detail);
  uint32_t i, next;
  stepper_halt();
  stepper_resume();
  /* Baseline: the loop and the ring refill without the interrupt body. */
  uint32_t t0 = timer_read_time();
  for (i = 0; i < BENCH_N; i++) {
    if (stepper_space() > 0) stepper_push(interval);
    __asm__ volatile("" ::: "memory");
  }
  uint32_t t1 = timer_read_time();
  uint64_t base = elapsed_instr(t0, t1);
  stepper_halt();
  stepper_resume();
  for (i = 0; i < STEPPER_RING; i++) stepper_push(interval);
  stepper_kick();
  sched_disarm(CIB_TIMER_STEP);
  uint32_t c0 = stepper_step_count();
  t0 = timer_read_time();
  for (i = 0; i < BENCH_N; i++) {
    if (stepper_space() > 0) stepper_push(interval);
    stepper_event(&next);
    if (pulse_ns > 1000) stepper_event(&next); /* the unstep interrupt */
  }
  t1 = timer_read_time();
  if (stepper_step_count() - c0 != BENCH_N) semihost_exit(9);
  stepper_halt();
  stepper_resume();
  *base_out = base;
  return elapsed_instr(t0, t1) - base;
}

static void bench_isr(void) {
  board_bench_no_plant = 1;
  uint64_t base;
  /* Intervals shorter than the work: the pulse wait of the inline case ends at once, so only the
   * interrupt's own instructions are counted (1 tick = 40 instructions here). */
  uint64_t two = bench_core(2000, 1, &base);
  uint64_t one = bench_core(200, 1, &base);
  /* The port's handler around it (dispatch loop, TIMER1 re-programming), one call per edge. */
  uint32_t i, t0, t1;
  for (i = 0; i < STEPPER_RING; i++) stepper_push(1u);
  stepper_kick();
  t0 = timer_read_time();
  for (i = 0; i < BENCH_N; i++) {
    if (stepper_space() > 0) stepper_push(1u);
    sched_arm(CIB_TIMER_STEP, timer_read_time() - 10);
    IRQ9_Handler();
  }
  t1 = timer_read_time();
  uint64_t port_one = elapsed_instr(t0, t1) - base;
  stepper_halt();
  stepper_resume();
  sched_disarm(CIB_TIMER_STEP);
  /* Planner: motion_poll() filling the ring from a long trapezoid, per generated step (cruise). */
  motion_move_to(2000000, 0, 0);
  uint32_t steps = 0;
  uint64_t plan = 0;
  while (steps < 20 * BENCH_N) {
    stepper_halt(); /* drop what was generated, keep the move */
    stepper_resume();
    t0 = timer_read_time();
    motion_poll();
    t1 = timer_read_time();
    sched_disarm(CIB_TIMER_STEP);
    plan += elapsed_instr(t0, t1);
    steps += STEPPER_RING;
  }
  put_num("bench-isr: iterations ", BENCH_N);
  put_num("bench-isr: core, 2 us pulse (2 interrupts), instructions per step x100 ", (long long)(two * 100 / BENCH_N));
  put_num("bench-isr: core, 0.2 us pulse (1 interrupt, pulse timed inside), instructions per step x100 ", (long long)(one * 100 / BENCH_N));
  put_num("bench-isr: mps2 port handler + core, 0.2 us pulse, instructions per step x100 ", (long long)(port_one * 100 / BENCH_N));
  put_num("bench-isr: planner (motion_poll), instructions per step x100 ", (long long)(plan * 100 / steps));
  semihost_exit(0);
}

int main(void) {
  struct sim_settings s;
  struct sim_program p;
  sim_defaults(&s);
  memset(&p, 0, sizeof p);
  p.exit_after_us = -1;
  int selftest = 0, bench = 0;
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
          else if (strcmp(tok + 2, "bench-isr") == 0) bench = eq[1] == '1';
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
  if (bench) bench_isr();
  if (selftest) {
    /* Home and run a 30-stop block through the core's own API; exit with the result. */
    fw_config c;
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
