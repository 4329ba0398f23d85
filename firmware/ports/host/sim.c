/* The emulator's machine (see sim.h): HAL implementation, event queue, serial line. */
#include "sim.h"

#include <string.h> /* memset */

#include "board/gpio.h"
#include "board/irq.h"
#include "board/timer.h"
#include "board/uart.h"
#include "cib_identify_reply.h" /* PORT_HOST, CAP_* */
#include "core.h"               /* core_init, core_poll */
#include "scheduler.h"          /* sched_dispatch */

#define SIM_EVENTS 256
#define SIM_RX 8192

struct sim_ev {
  uint64_t t;
  int kind, arg;
};

static struct {
  struct sim_settings s;
  uint64_t now;                 /* ticks */
  uint8_t irq_off;
  /* the scheduler's compare (core/scheduler.h) */
  uint8_t cmp_on;
  uint64_t cmp;                 /* ticks */
  /* plant events (unsorted small set) */
  struct sim_ev ev[SIM_EVENTS];
  int n_ev;
  /* serial: bytes from the host with their arrival times */
  uint8_t rx[SIM_RX];
  uint64_t rx_t[SIM_RX];
  uint32_t rx_head, rx_tail;
  uint64_t rx_last;             /* arrival of the last queued byte (ticks) */
  void (*tx)(void *, const uint8_t *, size_t);
  void *tx_ctx;
  /* lines */
  uint8_t out[CIB_N_PINS];
  /* reset and watchdog */
  uint8_t wd_reset;
  uint8_t wd_on;
  uint64_t wd_timeout, wd_last;
  uint8_t hung;
  uint8_t reset_done;
  uint32_t resets;
  uint64_t boot_id;
  uint32_t rng;
} sim;

static double line_uniform(void) {
  sim.rng ^= sim.rng << 13;
  sim.rng ^= sim.rng >> 17;
  sim.rng ^= sim.rng << 5;
  return (sim.rng + 0.5) / 4294967296.0;
}

void sim_defaults(struct sim_settings *s) {
  memset(s, 0, sizeof *s);
  plant_defaults(&s->plant);
  s->reset_at_us = -1;
  s->hang_at_us = -1;
  s->baud = 115200;
}

/* ---- plant glue ---- */

static void plant_in(uint8_t pin, uint8_t level, uint64_t t) {
  /* Input capture: the interrupt gets the exact time of the edge. */
  gpio_edge_event(pin, level, (uint32_t)t);
}

static void plant_sched(uint64_t t, int kind, int arg) {
  if (sim.n_ev >= SIM_EVENTS) return;
  sim.ev[sim.n_ev].t = t;
  sim.ev[sim.n_ev].kind = kind;
  sim.ev[sim.n_ev].arg = arg;
  sim.n_ev++;
}

/* ---- HAL: gpio ---- */

struct gpio_out gpio_out_setup(uint8_t pin, uint8_t val) {
  struct gpio_out g;
  g.pin = pin;
  gpio_out_write(g, val);
  return g;
}

void gpio_out_write(struct gpio_out g, uint8_t val) {
  if (g.pin >= CIB_N_PINS) return;
  sim.out[g.pin] = val;
  plant_output(g.pin, val, sim.now);
}

struct gpio_in gpio_in_setup(uint8_t pin) {
  struct gpio_in g;
  g.pin = pin;
  return g;
}

uint8_t gpio_in_read(struct gpio_in g) { return plant_input(g.pin); }

/* ---- HAL: timer ---- */

uint32_t timer_read_time(void) { return (uint32_t)sim.now; }

void timer_set_compare(uint32_t wake) {
  /* Place the 32-bit wake time within +-2^31 of now. */
  sim.cmp = sim.now + (int64_t)(int32_t)(wake - (uint32_t)sim.now);
  sim.cmp_on = 1;
}

void timer_stop_compare(void) { sim.cmp_on = 0; }

/* ---- HAL: uart ---- */

int uart_read_byte(void) {
  if (sim.rx_tail == sim.rx_head || sim.rx_t[sim.rx_tail % SIM_RX] > sim.now) return -1;
  int b = sim.rx[sim.rx_tail % SIM_RX];
  sim.rx_tail++;
  return b;
}

size_t uart_write(const uint8_t *data, size_t len) {
  uint8_t buf[1024];
  size_t n = 0, i;
  for (i = 0; i < len; i++) {
    if (sim.s.tx_drop > 0 && line_uniform() < sim.s.tx_drop) continue;
    uint8_t b = data[i];
    if (sim.s.tx_corrupt > 0 && line_uniform() < sim.s.tx_corrupt) b ^= (uint8_t)(1u << (sim.rng % 8));
    buf[n++] = b;
    if (n == sizeof buf) {
      if (sim.tx) sim.tx(sim.tx_ctx, buf, n);
      n = 0;
    }
  }
  if (n && sim.tx) sim.tx(sim.tx_ctx, buf, n);
  return len;
}

void sim_host_write(const uint8_t *data, size_t len) {
  uint64_t byte_ticks = sim.s.baud ? (uint64_t)CIB_TIMER_HZ * 10 / sim.s.baud : 0;
  size_t i;
  for (i = 0; i < len; i++) {
    if (sim.s.rx_drop > 0 && line_uniform() < sim.s.rx_drop) continue;
    uint8_t b = data[i];
    if (sim.s.rx_corrupt > 0 && line_uniform() < sim.s.rx_corrupt) b ^= (uint8_t)(1u << (sim.rng % 8));
    if (sim.rx_head - sim.rx_tail >= SIM_RX) return; /* overrun */
    uint64_t t = sim.rx_last + byte_ticks;
    if (t < sim.now) t = sim.now;
    sim.rx_last = t;
    sim.rx[sim.rx_head % SIM_RX] = b;
    sim.rx_t[sim.rx_head % SIM_RX] = t;
    sim.rx_head++;
  }
}

/* ---- HAL: irq, watchdog, board ---- */

irqstatus_t irq_save(void) {
  irqstatus_t f = sim.irq_off;
  sim.irq_off = 1;
  return f;
}

void irq_restore(irqstatus_t flag) { sim.irq_off = (uint8_t)flag; }

void watchdog_init(uint32_t timeout_ms) {
  sim.wd_on = 1;
  sim.wd_timeout = (uint64_t)timeout_ms * 1000 * CIB_TICKS_PER_US;
  sim.wd_last = sim.now;
}

void watchdog_kick(void) { sim.wd_last = sim.now; }
int board_reset_was_watchdog(void) { return sim.wd_reset; }
uint64_t board_entropy(void) { return sim.boot_id; }
int board_port_id(void) { return CIB_IDENTIFY_REPLY_PORT_HOST; }

int32_t board_capabilities(void) {
  return CIB_IDENTIFY_REPLY_CAP_FLASH_SYNC | CIB_IDENTIFY_REPLY_CAP_FOCUS | CIB_IDENTIFY_REPLY_CAP_ESTOP_INPUT |
         CIB_IDENTIFY_REPLY_CAP_SIM_PLANT
#ifdef CIB_HAVE_SCURVE
         | CIB_IDENTIFY_REPLY_CAP_SCURVE
#endif
      ;
}

/* ---- the machine ---- */

static uint64_t next_boot_id(void) {
  /* splitmix64 of a counter and the seed: a new value at every boot. */
  uint64_t z = (uint64_t)(sim.resets + 1) * 0x9E3779B97F4A7C15ULL + sim.s.plant.seed + sim.s.boot_id;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

void sim_reset(int watchdog) {
  /* The MCU restarts: timers stop, outputs go low, bytes in flight are lost; the plant stays. */
  int i;
  sim.cmp_on = 0;
  sim.rx_tail = sim.rx_head;
  sim.irq_off = 0;
  sim.hung = 0;
  sim.wd_on = 0;
  sim.wd_reset = (uint8_t)watchdog;
  sim.resets++;
  sim.boot_id = next_boot_id();
  for (i = 0; i < CIB_N_PINS; i++) {
    struct gpio_out g = {(uint8_t)i};
    if (i <= CIB_PIN_SHUTTER) gpio_out_write(g, 0);
  }
  core_init();
}

void sim_init(const struct sim_settings *s, void (*tx)(void *, const uint8_t *, size_t), void *ctx) {
  memset(&sim, 0, sizeof sim);
  sim.s = *s;
  sim.tx = tx;
  sim.tx_ctx = ctx;
  sim.rng = s->plant.seed * 2654435761u + 7;
  if (!sim.rng) sim.rng = 1;
  sim.boot_id = next_boot_id();
  plant_init(&s->plant, CIB_TICKS_PER_US, plant_in, plant_sched);
  core_init();
}

uint64_t sim_now(void) { return sim.now; }
uint64_t sim_now_us(void) { return sim.now / CIB_TICKS_PER_US; }
uint32_t sim_resets(void) { return sim.resets; }

/* The earliest plant event (-1 if none). */
static int next_plant_event(void) {
  int i, best = -1;
  for (i = 0; i < sim.n_ev; i++)
    if (best < 0 || sim.ev[i].t < sim.ev[best].t) best = i;
  return best;
}

/* Next compare interrupt or plant event (ticks). */
static uint64_t next_isr(void) {
  uint64_t t = sim.cmp_on ? sim.cmp : UINT64_MAX;
  int e = next_plant_event();
  if (e >= 0 && sim.ev[e].t < t) t = sim.ev[e].t;
  return t;
}

/* Arrival of the next byte not yet arrived (ticks): a UART interrupt wakes the main loop. */
static uint64_t next_rx_arrival(void) {
  uint32_t i;
  for (i = sim.rx_tail; i != sim.rx_head; i++)
    if (sim.rx_t[i % SIM_RX] > sim.now) return sim.rx_t[i % SIM_RX];
  return UINT64_MAX;
}

/* A byte has arrived and waits to be read. */
static int rx_waiting(void) { return sim.rx_tail != sim.rx_head && sim.rx_t[sim.rx_tail % SIM_RX] <= sim.now; }

uint64_t sim_next_event(void) {
  uint64_t t = next_isr(), r = next_rx_arrival();
  return r < t ? r : t;
}

/* Run every interrupt and plant event due at or before now, in time order, each at its own time
 * (interrupt latency 0); returns the number run. */
static int run_due(void) {
  int ran = 0;
  for (;;) {
    int e = next_plant_event();
    int cmp = sim.cmp_on && sim.cmp <= sim.now;
    int ev = e >= 0 && sim.ev[e].t <= sim.now;
    if (!cmp && !ev) return ran;
    uint64_t t = sim.now;
    if (cmp && (!ev || sim.cmp <= sim.ev[e].t)) {
      sim.now = sim.cmp;
      sim.cmp_on = 0;
      sched_dispatch(); /* the compare interrupt */
    } else {
      struct sim_ev x = sim.ev[e];
      sim.ev[e] = sim.ev[--sim.n_ev];
      sim.now = x.t;
      plant_event(x.kind, x.arg, x.t);
    }
    sim.now = t;
    ran++;
  }
}

/* Advance to time t, running what falls due on the way in time order. */
static void advance_to(uint64_t t) {
  for (;;) {
    uint64_t n = next_isr();
    if (n > t) break;
    if (n > sim.now) sim.now = n;
    run_due();
  }
  if (t > sim.now) sim.now = t;
}

void irq_wait(void) {
  /* WFI: sleep until something happens, at most one quantum. */
  uint64_t limit = sim.now + (uint64_t)SIM_WAIT_QUANTUM_US * CIB_TICKS_PER_US;
  if (rx_waiting()) return; /* the UART interrupt is pending */
  uint64_t n = sim_next_event();
  if (n <= sim.now) {
    run_due();
    return;
  }
  if (n > limit) {
    sim.now = limit;
    return;
  }
  sim.now = n;
  run_due();
}

static void check_injections(void) {
  if (sim.s.reset_at_us >= 0 && !sim.reset_done && sim.now >= (uint64_t)(sim.s.reset_at_us * CIB_TICKS_PER_US)) {
    sim.reset_done = 1;
    sim_reset(0);
  }
  if (sim.s.hang_at_us >= 0 && !sim.hung && !sim.wd_reset && sim.now >= (uint64_t)(sim.s.hang_at_us * CIB_TICKS_PER_US))
    sim.hung = 1;
  if (sim.wd_on && sim.now - sim.wd_last > sim.wd_timeout) sim_reset(1);
}

void sim_step(void) {
  check_injections();
  if (!sim.hung) core_poll();
  advance_to(sim.now + (uint64_t)SIM_LOOP_COST_US * CIB_TICKS_PER_US);
  irq_wait();
}

int sim_run_until(uint64_t t_us, int (*stop)(void *), void *ctx) {
  uint64_t end = t_us * CIB_TICKS_PER_US;
  while (sim.now < end) {
    sim_step();
    if (stop && stop(ctx)) return 1;
  }
  return 0;
}
