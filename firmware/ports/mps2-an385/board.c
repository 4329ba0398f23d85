/* HAL of the Cortex-M3 port for QEMU's mps2-an385 (CMSDK peripherals), with the emulator's plant
 * (ports/host/plant.c) compiled in: the lines the core drives go into the simulated station, its
 * switch and flash-sync edges come back as edge interrupts. So the same scenarios run on the
 * emulator and on this image.
 *
 *  TIMER0 (0x40000000): free-running 32-bit down counter at 25 MHz; timer_read_time = ~VALUE.
 *  TIMER1 (0x40001000, IRQ 9): one-shot, programmed with the earlier of the core scheduler's
 *         compare and the plant's pending events.
 *  UART0 (0x40004000, RX IRQ 0): the link; received bytes are buffered by the RX interrupt.
 *  SysTick (1 kHz): software watchdog and the fault injections that act at a chosen time. */
#include "board.h"

#include <string.h>

#include "../common/cortexm.h"
#include "board/gpio.h"
#include "board/irq.h"
#include "board/timer.h"
#include "board/uart.h"
#include "cib_identify_reply.h"
#include "plant.h"
#include "scheduler.h"
#include "semihost.h"

#define TIMER0_BASE 0x40000000u
#define TIMER1_BASE 0x40001000u
#define UART0_BASE 0x40004000u
#define T_CTRL(b) REG32((b) + 0x00)
#define T_VALUE(b) REG32((b) + 0x04)
#define T_RELOAD(b) REG32((b) + 0x08)
#define T_INTCLR(b) REG32((b) + 0x0C)
#define U_DATA REG32(UART0_BASE + 0x00)
#define U_STATE REG32(UART0_BASE + 0x04)
#define U_CTRL REG32(UART0_BASE + 0x08)
#define U_INTCLR REG32(UART0_BASE + 0x0C)
#define U_BAUDDIV REG32(UART0_BASE + 0x10)
#define IRQ_UART0_RX 0
#define IRQ_TIMER1 9

#define N_PLANT_EV 64
#define RX_RING 1024

struct port_persist {
  uint32_t magic;
  uint32_t boots;
  uint8_t watchdog;   /* the last reset was the software watchdog */
  uint8_t reset_done; /* the reset-at injection has happened (survives the reset it causes) */
};
static struct port_persist persist __attribute__((section(".noinit")));
#define PERSIST_MAGIC 0xC1B5EED5u

static struct {
  struct sim_settings s;
  /* time */
  uint32_t last;
  uint32_t high;
  /* the scheduler's compare and the plant's events, on one timer */
  uint8_t cmp_on;
  uint32_t cmp;
  struct { uint64_t t; int kind, arg; } ev[N_PLANT_EV];
  int n_ev;
  /* uart */
  volatile uint8_t rx[RX_RING];
  volatile uint32_t rx_head, rx_tail;
  uint32_t rng;
  /* watchdog */
  uint8_t wd_on;
  volatile uint32_t wd_last_ms, ms;
  uint32_t wd_timeout_ms;
  uint64_t boot_id;
} bd;

/* ---- time ---- */

uint32_t timer_read_time(void) { return ~T_VALUE(TIMER0_BASE); }

uint64_t board_now64(void) {
  uint32_t f = cm_irq_save();
  uint32_t t = timer_read_time();
  if (t < bd.last) bd.high++;
  bd.last = t;
  uint64_t r = ((uint64_t)bd.high << 32) | t;
  cm_irq_restore(f);
  return r;
}

/* Program TIMER1 for the earliest of the scheduler's compare and the plant's events. Called with
 * interrupts masked. */
static void reprogram(void) {
  uint32_t now = timer_read_time();
  int have = bd.cmp_on, i;
  uint32_t best = bd.cmp;
  for (i = 0; i < bd.n_ev; i++) {
    uint32_t t = (uint32_t)bd.ev[i].t;
    if (!have || timer_is_before(t, best)) { best = t; have = 1; }
  }
  T_CTRL(TIMER1_BASE) = 0;
  T_INTCLR(TIMER1_BASE) = 1;
  NVIC_ICPR(0) = 1u << IRQ_TIMER1;
  if (!have) return;
  int32_t d = (int32_t)(best - now);
  if (d < 2) d = 2;
  T_RELOAD(TIMER1_BASE) = 0xFFFFFFFFu;
  T_VALUE(TIMER1_BASE) = (uint32_t)d;
  T_CTRL(TIMER1_BASE) = 1u | 8u; /* enable, interrupt enable */
}

void timer_set_compare(uint32_t wake) {
  bd.cmp_on = 1;
  bd.cmp = wake;
  reprogram();
}

void timer_stop_compare(void) {
  bd.cmp_on = 0;
  reprogram();
}

static void plant_sched(uint64_t t, int kind, int arg) {
  if (bd.n_ev >= N_PLANT_EV) return;
  bd.ev[bd.n_ev].t = t;
  bd.ev[bd.n_ev].kind = kind;
  bd.ev[bd.n_ev].arg = arg;
  bd.n_ev++;
}

static void plant_in(uint8_t pin, uint8_t level, uint64_t t) { gpio_edge_event(pin, level, (uint32_t)t); }

/* Run one plant event that is due; returns 1 if one ran. */
static int run_plant_event(void) {
  uint64_t now64 = board_now64();
  int i;
  for (i = 0; i < bd.n_ev; i++) {
    if (bd.ev[i].t <= now64) {
      uint64_t t = bd.ev[i].t;
      int kind = bd.ev[i].kind, arg = bd.ev[i].arg;
      bd.ev[i] = bd.ev[--bd.n_ev];
      plant_event(kind, arg, t);
      return 1;
    }
  }
  return 0;
}

void IRQ9_Handler(void) {
  T_CTRL(TIMER1_BASE) = 0;
  T_INTCLR(TIMER1_BASE) = 1;
  /* Run everything due (the scheduler's channels, the plant's events), then the next deadline. */
  for (;;) {
    int ran = sched_run();
    ran += run_plant_event();
    if (!ran) break;
  }
  bd.cmp_on = (uint8_t)sched_next_wake(&bd.cmp);
  reprogram();
}

/* ---- gpio: the plant ---- */

struct gpio_out gpio_out_setup(uint8_t pin, uint8_t val) {
  struct gpio_out g = {pin};
  gpio_out_write(g, val);
  return g;
}
/* Benchmarks: outputs become a single store, as on real hardware (no plant). */
int board_bench_no_plant;
volatile uint32_t board_bench_sink;

void gpio_out_write(struct gpio_out g, uint8_t val) {
  if (board_bench_no_plant) {
    board_bench_sink = ((uint32_t)g.pin << 8) | val;
    return;
  }
  plant_output(g.pin, val, board_now64());
}
struct gpio_in gpio_in_setup(uint8_t pin) {
  struct gpio_in g = {pin};
  return g;
}
uint8_t gpio_in_read(struct gpio_in g) { return plant_input(g.pin); }

/* ---- uart ---- */

static double line_uniform(void) {
  bd.rng ^= bd.rng << 13;
  bd.rng ^= bd.rng >> 17;
  bd.rng ^= bd.rng << 5;
  return (bd.rng + 0.5) / 4294967296.0;
}

void IRQ0_Handler(void) {
  U_INTCLR = 2;
  while (U_STATE & 2) {
    uint8_t b = (uint8_t)U_DATA;
    if (bd.s.rx_drop > 0 && line_uniform() < bd.s.rx_drop) continue;
    if (bd.s.rx_corrupt > 0 && line_uniform() < bd.s.rx_corrupt) b ^= (uint8_t)(1u << (bd.rng % 8));
    if (bd.rx_head - bd.rx_tail < RX_RING) {
      bd.rx[bd.rx_head % RX_RING] = b;
      bd.rx_head++;
    }
  }
}

int uart_read_byte(void) {
  if (bd.rx_tail == bd.rx_head) return -1;
  int b = bd.rx[bd.rx_tail % RX_RING];
  bd.rx_tail++;
  return b;
}

size_t uart_write(const uint8_t *data, size_t len) {
  size_t i;
  for (i = 0; i < len; i++) {
    if (bd.s.tx_drop > 0 && line_uniform() < bd.s.tx_drop) continue;
    uint8_t b = data[i];
    if (bd.s.tx_corrupt > 0 && line_uniform() < bd.s.tx_corrupt) b ^= (uint8_t)(1u << (bd.rng % 8));
    while (U_STATE & 1) {}
    U_DATA = b;
  }
  return len;
}

/* ---- irq, watchdog, board ---- */

irqstatus_t irq_save(void) { return cm_irq_save(); }
void irq_restore(irqstatus_t f) { cm_irq_restore(f); }
void irq_wait(void) { cm_wfi(); }

void watchdog_init(uint32_t timeout_ms) {
  bd.wd_timeout_ms = timeout_ms;
  bd.wd_last_ms = bd.ms;
  bd.wd_on = 1;
}
void watchdog_kick(void) { bd.wd_last_ms = bd.ms; }
int board_reset_was_watchdog(void) { return persist.watchdog; }
uint64_t board_entropy(void) { return bd.boot_id; }
int board_port_id(void) { return CIB_IDENTIFY_REPLY_PORT_MPS2_AN385; }
int32_t board_capabilities(void) {
  return CIB_IDENTIFY_REPLY_CAP_SCURVE | CIB_IDENTIFY_REPLY_CAP_FLASH_SYNC | CIB_IDENTIFY_REPLY_CAP_FOCUS |
         CIB_IDENTIFY_REPLY_CAP_ESTOP_INPUT | CIB_IDENTIFY_REPLY_CAP_SIM_PLANT;
}

static void reset_now(int watchdog) {
  persist.watchdog = (uint8_t)watchdog;
  system_reset();
}

int board_hung(void) {
  return bd.s.hang_at_us >= 0 && !persist.watchdog && board_now64() / CIB_TICKS_PER_US >= (uint64_t)bd.s.hang_at_us;
}

void SysTick_Handler(void) {
  bd.ms++;
  if (bd.wd_on && bd.ms - bd.wd_last_ms > bd.wd_timeout_ms) reset_now(1);
  if (bd.s.reset_at_us >= 0 && !persist.reset_done && board_now64() / CIB_TICKS_PER_US >= (uint64_t)bd.s.reset_at_us) {
    persist.reset_done = 1;
    reset_now(0);
  }
}

void sim_defaults(struct sim_settings *s) {
  memset(s, 0, sizeof *s);
  plant_defaults(&s->plant);
  s->reset_at_us = -1;
  s->hang_at_us = -1;
  s->baud = 115200;
}

void board_init(const struct sim_settings *s) {
  bd.s = *s;
  if (persist.magic != PERSIST_MAGIC) {
    memset(&persist, 0, sizeof persist);
    persist.magic = PERSIST_MAGIC;
  }
  persist.boots++;
  /* A new boot id every boot: host wall time from semihosting, mixed with the boot counter. */
  uint64_t z = ((uint64_t)semihost_time() << 32) ^ semihost_clock() ^ ((uint64_t)persist.boots * 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  bd.boot_id = z ^ (z >> 31);
  bd.rng = s->plant.seed * 2654435761u + 7u;
  if (!bd.rng) bd.rng = 1;
  /* Free-running time base. */
  T_CTRL(TIMER0_BASE) = 0;
  T_RELOAD(TIMER0_BASE) = 0xFFFFFFFFu;
  T_VALUE(TIMER0_BASE) = 0xFFFFFFFFu;
  T_CTRL(TIMER0_BASE) = 1;
  bd.last = timer_read_time();
  /* UART0: 115200 baud from 25 MHz, RX interrupt. */
  U_BAUDDIV = 25000000u / 115200u;
  U_CTRL = 1u | 2u | 8u;
  nvic_priority(IRQ_UART0_RX, 0x80);
  nvic_priority(IRQ_TIMER1, 0x40);
  nvic_enable(IRQ_UART0_RX);
  nvic_enable(IRQ_TIMER1);
  /* SysTick 1 kHz. */
  SYST_RVR = 25000000u / 1000u - 1u;
  SYST_CVR = 0;
  SYST_CSR = 7;
  plant_init(&s->plant, CIB_TICKS_PER_US, plant_in, plant_sched);
  /* The plant's first scheduled events (e-stop injection) need the timer. */
  uint32_t f = cm_irq_save();
  reprogram();
  cm_irq_restore(f);
}

uint32_t board_boots(void) { return persist.boots; }
