/* HAL: digital lines. Implemented by every port (ports/<port>/); the core never touches a register.
 * Pins are the core's logical lines (enum cib_pin); each port maps them to its physical pins
 * (docs/wiring.md for the STM32F103). Handles are passed by value, as in Klipper's board/gpio.h. */
#ifndef CIB_BOARD_GPIO_H
#define CIB_BOARD_GPIO_H

#include <stdint.h> /* uint8_t, uint32_t */

#ifdef __cplusplus
extern "C" {
#endif

/* The station's lines. Outputs: driver STEP/DIR/EN, camera focus and shutter (optocouplers).
 * Inputs: home switch, flash-sync (hot shoe), e-stop, driver fault. Levels are logical
 * (1 = active); the port handles inversion and pull-ups. */
enum cib_pin {
  CIB_PIN_STEP = 0,
  CIB_PIN_DIR,        /* 1 = negative direction */
  CIB_PIN_ENABLE,     /* 1 = driver enabled */
  CIB_PIN_FOCUS,      /* 1 = half-press */
  CIB_PIN_SHUTTER,    /* 1 = full press */
  CIB_PIN_HOME,       /* input, 1 = switch actuated */
  CIB_PIN_FLASH_SYNC, /* input, 1 = exposure in progress (hot-shoe contact closed) */
  CIB_PIN_ESTOP,      /* input, 1 = emergency stop pressed */
  CIB_PIN_DRIVER_FAULT, /* input, 1 = driver reports a fault */
  CIB_N_PINS
};

struct gpio_out { uint8_t pin; };
struct gpio_in { uint8_t pin; };

/* Configure an output line and drive it to val. */
struct gpio_out gpio_out_setup(uint8_t pin, uint8_t val);
/* Drive an output line (safe to call from interrupts). */
void gpio_out_write(struct gpio_out g, uint8_t val);
/* Configure an input line; edges on it are reported through gpio_edge_event(). */
struct gpio_in gpio_in_setup(uint8_t pin);
/* Read an input line now (logical level). */
uint8_t gpio_in_read(struct gpio_in g);

/* Implemented by the core, called by the port from its edge/input-capture interrupt: input pin
 * changed to level at timer time t (ticks, captured by hardware where the port can). */
void gpio_edge_event(uint8_t pin, uint8_t level, uint32_t t);

#ifdef __cplusplus
}
#endif
#endif
