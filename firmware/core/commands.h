/* Command handlers: one per host->firmware command type. Each decodes its LCM message, checks
 * that the station may do it now (configured, homed, not busy, no latched fault) and starts it.
 * The returned code goes back to the host in the ack (CIB_OK or why the command was refused),
 * with *detail naming the offending value where there is one. */
#ifndef CIB_COMMANDS_H
#define CIB_COMMANDS_H

#include <stdint.h> /* int32_t */

#include "cib/frame.h" /* struct cib_frame */

#ifdef __cplusplus
extern "C" {
#endif

/* Run the handler for a reliable command frame; returns a code, fills *detail. */
int commands_execute(const struct cib_frame *f, int32_t *detail);
/* 1 if the frame is an emergency_stop (executed even out of order). */
int commands_is_estop(const struct cib_frame *f);

#ifdef __cplusplus
}
#endif
#endif
