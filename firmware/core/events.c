/* Event queue between the core modules and the link (see events.h). Main loop only. */
#include "events.h"

#include "clock.h" /* clock_now_us */

static struct {
  struct core_event q[EVENTS_QUEUE];
  uint8_t head, n;
  uint32_t dropped;
} evq;

void events_init(void) {
  evq.head = evq.n = 0;
  evq.dropped = 0;
}

int events_push(struct core_event *e) {
  e->t_us = clock_now_us();
  if (evq.n >= EVENTS_QUEUE) {
    evq.dropped++;
    return 0;
  }
  evq.q[(evq.head + evq.n) % EVENTS_QUEUE] = *e;
  evq.n++;
  return 1;
}

int events_pop(struct core_event *out) {
  if (!evq.n) return 0;
  *out = evq.q[evq.head];
  evq.head = (uint8_t)((evq.head + 1) % EVENTS_QUEUE);
  evq.n--;
  return 1;
}

uint32_t events_dropped(void) { return evq.dropped; }
