/* STM32F103 (Blue Pill) pin map: one table, documented in docs/wiring.md. */
#ifndef CIB_STM32_PINS_H
#define CIB_STM32_PINS_H

#include <stdint.h>

/* GPIO port base addresses. */
#define GPIOA 0x40010800u
#define GPIOB 0x40010C00u

/* One line of the station: port, pin number, 1 if the electrical level is inverted. */
struct pin_map { uint32_t port; uint8_t pin; uint8_t inverted; };

/* Indexed by enum cib_pin (board/gpio.h). */
static const struct pin_map pin_table[] = {
  {GPIOB, 0, 0},   /* STEP        PB0  -> driver STEP (3.3 V logic, push-pull) */
  {GPIOB, 1, 0},   /* DIR         PB1  -> driver DIR */
  {GPIOB, 10, 1},  /* ENABLE      PB10 -> driver /EN (active low: enabled = 0 V) */
  {GPIOB, 12, 0},  /* FOCUS       PB12 -> optocoupler LED (focus / half-press) */
  {GPIOB, 13, 0},  /* SHUTTER     PB13 -> optocoupler LED (shutter / full press) */
  {GPIOA, 0, 1},   /* HOME        PA0  <- switch to GND, pull-up: closed = 0 V (EXTI0) */
  {GPIOA, 1, 1},   /* FLASH_SYNC  PA1  <- hot-shoe optocoupler to GND: exposing = 0 V (TIM2_CH2 capture) */
  {GPIOA, 2, 0},   /* ESTOP       PA2  <- NC contact to GND, pull-up: pressed or cut = 3.3 V (EXTI2) */
  {GPIOA, 3, 1},   /* DRIVER_FAULT PA3 <- driver /FAULT, open drain: fault = 0 V */
};

#endif
