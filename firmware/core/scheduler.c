/* Timer channels on one hardware compare (see scheduler.h). With three channels a scan is cheaper
 * than a sorted list; the interrupt's path is one pass over them, as the ports' own loops were. */
#include "scheduler.h"

#include "board/irq.h" /* irq_save, irq_restore */

static struct {
  uint32_t wake[CIB_N_TIMERS];
  uint8_t on[CIB_N_TIMERS]; /* channel armed */
  uint8_t running;          /* inside sched_run: the caller programs the compare afterwards */
  uint8_t rescan;           /* a channel was armed or cancelled while running */
} sc;

/* The earliest armed channel, -1 if none. */
static int earliest(void) {
  int best = -1, ch;
  for (ch = 0; ch < CIB_N_TIMERS; ch++)
    if (sc.on[ch] && (best < 0 || timer_is_before(sc.wake[ch], sc.wake[best]))) best = ch;
  return best;
}

static void program(void) {
  int ch = earliest();
  if (ch >= 0) timer_set_compare(sc.wake[ch]);
  else timer_stop_compare();
}

void sched_init(void) {
  irqstatus_t f = irq_save();
  int ch;
  for (ch = 0; ch < CIB_N_TIMERS; ch++) sc.on[ch] = 0;
  sc.running = sc.rescan = 0;
  timer_stop_compare();
  irq_restore(f);
}

void sched_arm(uint8_t ch, uint32_t wake) {
  irqstatus_t f = irq_save();
  sc.wake[ch] = wake;
  sc.on[ch] = 1;
  if (sc.running) sc.rescan = 1;
  else program();
  irq_restore(f);
}

void sched_disarm(uint8_t ch) {
  irqstatus_t f = irq_save();
  sc.on[ch] = 0;
  if (sc.running) sc.rescan = 1;
  else program();
  irq_restore(f);
}

int sched_next_wake(uint32_t *wake) {
  int ch = earliest();
  if (ch < 0) return 0;
  *wake = sc.wake[ch];
  return 1;
}

/* One pass runs every channel due and finds the earliest wake left; passes repeat while that wake
 * has come already, or comes within SCHED_SPIN_TICKS. Returns the earliest armed channel left (-1:
 * none) and adds the number of handlers run to *ran. Inlined: it is the compare interrupt's path. */
static inline __attribute__((always_inline)) int run_due(int *ran) {
  int best;
  sc.running = 1;
  for (;;) {
    uint32_t now = timer_read_time();
    int ch, fired = 0;
    best = -1;
    for (ch = 0; ch < CIB_N_TIMERS; ch++) {
      if (!sc.on[ch]) continue;
      if (!timer_is_before(now, sc.wake[ch])) {
        fired++;
        /* The handler's next time goes straight into the channel's wake (read only while armed). */
        sc.on[ch] = (uint8_t)core_channel_event((uint8_t)ch, &sc.wake[ch]);
        if (!sc.on[ch]) continue;
      }
      if (best < 0 || timer_is_before(sc.wake[ch], sc.wake[best])) best = ch;
    }
    if (sc.rescan) {
      sc.rescan = 0;
      best = earliest();
    }
    *ran += fired;
    if (best < 0 || timer_is_before(timer_read_time() + SCHED_SPIN_TICKS, sc.wake[best])) break;
  }
  sc.running = 0;
  return best;
}

int sched_run(void) {
  int ran = 0;
  run_due(&ran);
  return ran;
}

void sched_dispatch(void) {
  int ran = 0, ch = run_due(&ran);
  if (ch < 0) timer_stop_compare();
  else timer_set_compare(sc.wake[ch]);
}
