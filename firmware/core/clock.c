/* 64-bit extension of the free-running step timer (see clock.h). */
#include "clock.h"

#include "board/irq.h"   /* irq_save, irq_restore */
#include "board/timer.h" /* timer_read_time, CIB_TICKS_PER_US */

static struct {
  uint32_t last;  /* last 32-bit reading (ticks) */
  uint32_t high;  /* wraps seen so far */
} clk;

void clock_init(void) {
  clk.last = timer_read_time();
  clk.high = 0;
}

uint64_t clock_now(void) {
  irqstatus_t f = irq_save();
  uint32_t t = timer_read_time();
  if (t < clk.last) clk.high++; /* the counter wrapped since the last reading */
  clk.last = t;
  uint64_t now = ((uint64_t)clk.high << 32) | t;
  irq_restore(f);
  return now;
}

uint64_t clock_ticks_to_us(uint64_t ticks) { return ticks / CIB_TICKS_PER_US; }

uint64_t clock_now_us(void) { return clock_ticks_to_us(clock_now()); }

uint64_t clock_extend_from(uint64_t ref, uint32_t t32) {
  /* The signed 32-bit distance from ref's low word to t32 places t32 within +-2^31 of ref. */
  int32_t d = (int32_t)(t32 - (uint32_t)ref);
  return ref + (int64_t)d;
}

uint64_t clock_extend(uint32_t t32) { return clock_extend_from(clock_now(), t32); }
