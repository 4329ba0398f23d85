/* mps2-an385 port internals shared by board.c and main.c. */
#ifndef CIB_MPS2_BOARD_H
#define CIB_MPS2_BOARD_H

#include <stdint.h>

#include "sim.h" /* struct sim_settings: the same settings as the emulator's */

/* Start clocks, UART, interrupts and the plant with settings s. */
void board_init(const struct sim_settings *s);
/* 64-bit time (ticks). */
uint64_t board_now64(void);
/* 1 once the hang-at injection time has passed (main loop stops: the watchdog must fire). */
int board_hung(void);
/* Benchmarks: 1 = gpio_out_write is one store (no plant), as on a real board. */
extern int board_bench_no_plant;
/* The port's timer interrupt handler (benchmarks call it directly). */
void IRQ9_Handler(void);

/* Boots since power-on (survives resets). */
uint32_t board_boots(void);

#endif
