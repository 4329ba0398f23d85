/* Events from the core modules to the host, queued until the link sends them (link.c drains the
 * queue into trigger_event, homing_result, fault_event and block_event frames). Keeping this queue
 * between the modules and the link lets every module be tested without a serial line. */
#ifndef CIB_EVENTS_H
#define CIB_EVENTS_H

#include <stdint.h> /* int16_t, uint64_t */

#ifdef __cplusplus
extern "C" {
#endif

#define EVENTS_QUEUE 8 /* events waiting for the link (flushed every main-loop iteration) */

enum core_event_kind { EV_TRIGGER = 1, EV_HOMING, EV_FAULT, EV_BLOCK };

struct core_event {
  uint8_t kind;        /* enum core_event_kind */
  uint64_t t_us;       /* MCU time of the event (us) */
  union {
    struct {
      int16_t block, stop;
      int8_t attempt;       /* 0 = first trigger of the stop */
      int8_t result;        /* CIB_OK, CIB_FAULT_EXPOSURE_MISSED or CIB_FAULT_EXPOSURE_FAILED */
      int32_t position;     /* at the shutter edge (microsteps) */
      uint64_t t_trigger_us, t_exposure_start_us, t_exposure_end_us; /* MCU times (us), 0 = none */
    } trigger;
    struct {
      int16_t status;          /* CIB_OK or the homing fault */
      int32_t switch_position; /* raw latched edge (microsteps) */
      int32_t position;        /* after the move to the offset (microsteps) */
    } homing;
    struct {
      int16_t code;
      int32_t detail;
      int32_t position;        /* microsteps */
    } fault;
    struct {
      int16_t block, stop;
      int8_t kind;             /* block_event STARTED .. ABORTED */
      int16_t status;
    } block;
  } u;
};

/* Reset (boot). */
void events_init(void);
/* Append an event (t_us is filled in); returns 0 if the queue was full (the event is dropped). */
int events_push(struct core_event *e);
/* Take the oldest event; returns 0 if none. */
int events_pop(struct core_event *out);
/* Events dropped because the queue was full. */
uint32_t events_dropped(void);

#ifdef __cplusplus
}
#endif
#endif
