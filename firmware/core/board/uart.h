/* HAL: the serial link to the host (CIB_LINK_BAUD, 8N1). The port buffers in both directions;
 * the core polls from its main loop (link.c), never from an interrupt. */
#ifndef CIB_BOARD_UART_H
#define CIB_BOARD_UART_H

#include <stddef.h> /* size_t */
#include <stdint.h> /* uint8_t */

#ifdef __cplusplus
extern "C" {
#endif

/* Next received byte (0..255), or -1 if none is waiting. */
int uart_read_byte(void);
/* Queue len bytes for sending; returns the number accepted (the rest is dropped, counted by the port). */
size_t uart_write(const uint8_t *data, size_t len);

#ifdef __cplusplus
}
#endif
#endif
