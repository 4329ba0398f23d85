/* The emulator's machine: a virtual clock, the HAL of board/ on top of it, the simulated plant,
 * the serial line with fault injection, reset and watchdog. Used by cibfw-sim (main.c, behind a
 * pty) and in-process by the firmware tests.
 *
 * Time is virtual: the core's "interrupts" are called by sim_wait() at their exact virtual
 * times; the main loop costs SIM_LOOP_COST_US per iteration. Nothing here depends on the wall
 * clock except the optional pacing of main.c. */
#ifndef CIB_SIM_H
#define CIB_SIM_H

#include <stddef.h>
#include <stdint.h>

#include "plant.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SIM_LOOP_COST_US 1      /* virtual time of one main-loop iteration (us) */
#define SIM_WAIT_QUANTUM_US 500 /* longest sleep of irq_wait without an event (us) */

struct sim_settings {
  struct plant_settings plant;
  double rx_corrupt;        /* probability that a byte host->firmware is corrupted */
  double rx_drop;           /* probability that a byte host->firmware is lost */
  double tx_corrupt;        /* same, firmware->host */
  double tx_drop;
  double reset_at_us;       /* reset the MCU at this virtual time (us; <0 = never) */
  double hang_at_us;        /* main loop stops (the watchdog must fire) at this time (us; <0 = never) */
  uint32_t baud;            /* bytes from the host arrive at this rate (0 = at once) */
  uint64_t boot_id;         /* first boot id (0 = random from the seed) */
  uint64_t device_id;       /* the board's fixed identity (identify_reply.device_id) */
};

/* Defaults: no faults, 115200 baud, device id 1. */
void sim_defaults(struct sim_settings *s);
/* Power on: plant, HAL and core_init(). tx: called with every byte the firmware sends. */
void sim_init(const struct sim_settings *s, void (*tx)(void *ctx, const uint8_t *data, size_t len), void *ctx);
/* One main-loop iteration of the firmware and the wait after it (core_poll + irq_wait). */
void sim_step(void);
/* Run sim_step until virtual time t_us or until stop(ctx) returns non-zero; returns 1 if stopped. */
int sim_run_until(uint64_t t_us, int (*stop)(void *ctx), void *ctx);
/* Bytes from the host arriving now (through the line's fault injection). */
void sim_host_write(const uint8_t *data, size_t len);
/* Virtual time (ticks, us). */
uint64_t sim_now(void);
uint64_t sim_now_us(void);
/* Virtual time of the next thing that will happen (ticks): timer, plant event, byte arrival. */
uint64_t sim_next_event(void);
/* Resets so far (reset_at, watchdog). */
uint32_t sim_resets(void);
/* Reset the MCU now (the plant keeps its state); watchdog = 1 marks a watchdog reset. */
void sim_reset(int watchdog);

#ifdef __cplusplus
}
#endif
#endif
