/* The MCU clock: the 32-bit step timer extended to 64 bits, and microseconds since boot.
 * Extension: the core keeps the last 32-bit reading and a high word; every read that sees the
 * counter smaller than before has crossed a wrap. Valid while clock_now() is called at least once
 * per 2^31 ticks (30 s at 72 MHz): the main loop calls it on every iteration. */
#ifndef CIB_CLOCK_H
#define CIB_CLOCK_H

#include <stdint.h> /* uint64_t */

#ifdef __cplusplus
extern "C" {
#endif

/* Reset the extension (boot). */
void clock_init(void);
/* Current time, 64-bit ticks since boot. Not for interrupts (it updates the extension). */
uint64_t clock_now(void);
/* Current time, microseconds since boot. */
uint64_t clock_now_us(void);
/* Extend a 32-bit timer value that lies at most 2^31 ticks before or after now to 64 bits. */
uint64_t clock_extend(uint32_t t32);
/* Pure: extend t32 relative to a known 64-bit time ref (same rule as clock_extend). */
uint64_t clock_extend_from(uint64_t ref, uint32_t t32);
/* Ticks (64-bit) to microseconds. */
uint64_t clock_ticks_to_us(uint64_t ticks);

#ifdef __cplusplus
}
#endif
#endif
