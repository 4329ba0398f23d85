/* Safety: the one shutdown path, latched faults, e-stop, heartbeat and idle timeouts, watchdog.
 *
 * Every broken invariant and every fault ends here. Two ways to stop:
 *  - safety_shutdown(code): steps stop at once, the driver is disabled, focus and shutter are
 *    released, homing and the block program end. Used for e-stop, driver fault, step underrun.
 *  - safety_fault_controlled(code): the axis decelerates along its ramp, then the program ends.
 *    Used for heartbeat loss, lost steps, homing faults (the mechanics are fine, the plan is not).
 * Either latches the fault (status.faults bit code - CIB_FAULT_BASE) and queues a fault_event;
 * motion commands are refused until clear_fault. The homed flag is cleared: the position can no
 * longer be trusted. */
#ifndef CIB_SAFETY_H
#define CIB_SAFETY_H

#include <stdint.h> /* uint32_t, int32_t */

#include "config.h" /* fw_config */

#ifdef __cplusplus
extern "C" {
#endif

#define SAFETY_WATCHDOG_MS 500 /* watchdog timeout (ms) */

/* Reset (boot); latches CIB_FAULT_WATCHDOG if the watchdog caused the reset. */
void safety_init(void);
/* Take the heartbeat and idle timeouts from a configuration; (re)starts the heartbeat timer. */
void safety_configure(const fw_config *c);
/* Immediate stop with every output safe, then latch code. */
void safety_shutdown(int code, int32_t detail);
/* Decelerate, end the program, latch code. */
void safety_fault_controlled(int code, int32_t detail);
/* Bit set of latched faults (bit k <=> code CIB_FAULT_BASE + k). */
uint32_t safety_faults(void);
/* 1 if any fault is latched. */
int safety_faulted(void);
/* Clear the latched faults in mask (status.faults bits; 0xffffffff = all) whose cause is gone:
 * an active e-stop or driver-fault input latches again at once. */
void safety_clear(uint32_t mask);
/* A heartbeat arrived from the host. */
void safety_heartbeat(void);
/* Interrupt context: the e-stop input became active; stops steps and driver at once. */
void safety_estop_isr(void);
/* Main loop: e-stop and driver-fault inputs, heartbeat and idle timeouts, watchdog. */
void safety_poll(void);

#ifdef __cplusplus
}
#endif
#endif
