/* The link to the host over the UART, on the framing library (proto/frame, cib/frame.h).
 *
 * Receive: bytes -> cib_deframer -> frames. Reliable frames (commands) go through cib_rel_rx:
 * EXECUTE runs the command handler (commands.c) and answers with an ack carrying its code, which
 * is stored; DUPLICATE resends the stored ack; OUT_OF_ORDER is dropped (the host retransmits),
 * except emergency_stop, which is executed on arrival whatever its seq. Plain frames: ping ->
 * pong, heartbeat, identify_request -> identify_reply, resend_request -> events again from the
 * cib_event_tx ring (events gone from it -> one fault_event CIB_FAULT_EVENTS_LOST with the count).
 * Send: events of the core (events.h) as numbered event frames; status every LINK_STATUS_PERIOD_US
 * and on every state change; acks, pongs and identify replies as plain frames. */
#ifndef CIB_LINK_H
#define CIB_LINK_H

#include <stdint.h> /* uint32_t */

#ifdef __cplusplus
extern "C" {
#endif

#define LINK_STATUS_PERIOD_US 200000u /* status report period (us) */
#define LINK_RX_PER_POLL 256          /* bytes taken from the UART per main-loop iteration */

/* Reset (boot): decoder, command sequence and event numbering start afresh. */
void link_init(void);
/* Main loop: receive and handle frames. */
void link_poll(void);
/* Main loop: send queued core events and the periodic status. */
void link_flush_events(void);
/* Ask for a status report at the next flush (state changed). */
void link_status_now(void);
/* Frames dropped by the decoder since boot. */
uint32_t link_errors(void);

#ifdef __cplusplus
}
#endif
#endif
