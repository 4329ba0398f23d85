/* The firmware's main loop and the glue between the port's interrupts and the core modules.
 * A port's main() calls core_init() once and core_run() (or core_poll() in its own loop). */
#ifndef CIB_CORE_H
#define CIB_CORE_H

#include <stdint.h> /* int64_t */

#include "config.h" /* fw_config */

#ifdef __cplusplus
extern "C" {
#endif

/* Period of the housekeeping tick: the longest the main loop sleeps (us). */
#define CORE_TICK_US 1000

/* Reset every module (boot). The boot id is drawn from board_entropy(). */
void core_init(void);
/* One main-loop iteration: link, commands, homing, block, trigger, motion, safety. */
void core_poll(void);
/* The main loop: core_poll() and irq_wait() forever. */
void core_run(void);
/* Apply a configuration (validated first); returns CIB_OK or the CIB_ERR_CONFIG_* code. */
int core_configure(const fw_config *c, int32_t *detail);
/* 1 once a valid configuration was applied. */
int core_configured(void);
/* The applied configuration. */
const fw_config *core_config(void);
/* Random value chosen at boot (identify_reply.boot_id, status.boot_id). */
int64_t core_boot_id(void);
/* Station state for status reports: a CIB_STATUS_STATE_* value (proto/status.lcm). */
int core_state(void);

#ifdef __cplusplus
}
#endif
#endif
