/* HAL: interrupts, sleep, watchdog and the few facts about the chip the core needs. */
#ifndef CIB_BOARD_IRQ_H
#define CIB_BOARD_IRQ_H

#include <stdint.h> /* uint32_t */

#ifdef __cplusplus
extern "C" {
#endif

typedef uint32_t irqstatus_t;

/* Mask interrupts; return the previous state for irq_restore. */
irqstatus_t irq_save(void);
/* Restore the state returned by irq_save. */
void irq_restore(irqstatus_t flag);
/* Sleep until the next interrupt (the main loop has nothing to do). */
void irq_wait(void);

/* Start the watchdog with a timeout of about timeout_ms. */
void watchdog_init(uint32_t timeout_ms);
/* Feed the watchdog (main loop, once per iteration). */
void watchdog_kick(void);

/* 1 if the last reset was caused by the watchdog. */
int board_reset_was_watchdog(void);
/* A value that differs from boot to boot (boot id). */
uint64_t board_entropy(void);
/* A value fixed for the board, the same at every boot (identify_reply.device_id). */
uint64_t board_device_id(void);
/* Which port runs the core: identify_reply PORT_* value, and its capability bits (CAP_*). */
int board_port_id(void);
int32_t board_capabilities(void);

#ifdef __cplusplus
}
#endif
#endif
