/* HAL of the STM32F103 port, register level (no vendor library).
 *
 *  Clock: HSE 8 MHz x 9 = 72 MHz SYSCLK and HCLK, APB1 36 MHz (timers x2 = 72 MHz), flash 2 wait states.
 *  Time:  DWT->CYCCNT, the free-running 32-bit cycle counter (72 MHz = CIB_TIMER_HZ), as in Klipper.
 *  Compare: SysTick as a one-shot timer, programmed by the core's scheduler with the earliest
 *         channel (24 bits: at most 233 ms ahead; a later wake re-arms on the way).
 *  Inputs: HOME and ESTOP on EXTI0/EXTI2 (time = CYCCNT at interrupt entry); FLASH_SYNC on
 *         TIM2_CH2 input capture (16-bit capture at 72 MHz, extended with CYCCNT: 13.9 ns
 *         resolution, independent of interrupt latency; the polarity is flipped after every
 *         capture, since the F1 cannot capture both edges at once).
 *  Link:  USART1 PA9/PA10 at 115200 baud, RX and TX through rings served by the USART interrupt.
 *  Watchdog: IWDG on the 40 kHz LSI. */
#include <stdint.h>

#include "../common/cortexm.h"
#include "board/gpio.h"
#include "board/irq.h"
#include "board/timer.h"
#include "board/uart.h"
#include "cib/protocol.h"
#include "cib_identify_reply.h"
#include "core.h"
#include "pins.h"
#include "scheduler.h"

#define RCC 0x40021000u
#define RCC_CR REG32(RCC + 0x00)
#define RCC_CFGR REG32(RCC + 0x04)
#define RCC_APB2ENR REG32(RCC + 0x18)
#define RCC_APB1ENR REG32(RCC + 0x1C)
#define RCC_CSR REG32(RCC + 0x24)
#define FLASH_ACR REG32(0x40022000u)
#define GPIO_CRL(p) REG32((p) + 0x00)
#define GPIO_CRH(p) REG32((p) + 0x04)
#define GPIO_IDR(p) REG32((p) + 0x08)
#define GPIO_BSRR(p) REG32((p) + 0x10)
#define GPIO_ODR(p) REG32((p) + 0x0C)
#define AFIO_EXTICR1 REG32(0x40010008u)
#define EXTI_IMR REG32(0x40010400u)
#define EXTI_RTSR REG32(0x40010408u)
#define EXTI_FTSR REG32(0x4001040Cu)
#define EXTI_PR REG32(0x40010414u)
#define USART1 0x40013800u
#define USART_SR REG32(USART1 + 0x00)
#define USART_DR REG32(USART1 + 0x04)
#define USART_BRR REG32(USART1 + 0x08)
#define USART_CR1 REG32(USART1 + 0x0C)
#define TIM2 0x40000000u
#define TIM_CR1 REG32(TIM2 + 0x00)
#define TIM_DIER REG32(TIM2 + 0x0C)
#define TIM_SR REG32(TIM2 + 0x10)
#define TIM_CCMR1 REG32(TIM2 + 0x18)
#define TIM_CCER REG32(TIM2 + 0x20)
#define TIM_CNT REG32(TIM2 + 0x24)
#define TIM_ARR REG32(TIM2 + 0x2C)
#define TIM_CCR2 REG32(TIM2 + 0x38)
#define IWDG_KR REG32(0x40003000u)
#define IWDG_PR REG32(0x40003004u)
#define IWDG_RLR REG32(0x40003008u)
#define UID0 REG32(0x1FFFF7E8u)
#define UID1 REG32(0x1FFFF7ECu)
#define UID2 REG32(0x1FFFF7F0u)

#define IRQ_EXTI0 6
#define IRQ_EXTI2 8
#define IRQ_TIM2 28
#define IRQ_USART1 37
#define RX_RING 256
#define TX_RING 256 /* a status and two events; the main loop never waits for the line */

static struct {
  volatile uint8_t rx[RX_RING];
  volatile uint32_t rx_head, rx_tail;
  volatile uint8_t tx[TX_RING];
  volatile uint32_t tx_head, tx_tail;
  uint32_t tx_dropped;
  uint8_t wd_reset;
} bd;

static uint32_t boot_counter __attribute__((section(".noinit")));

/* ---- gpio ---- */

/* Configure pin as mode (4 bits: MODE | CNF << 2). */
static void pin_mode(uint32_t port, uint8_t pin, uint32_t mode) {
  volatile uint32_t *cr = pin < 8 ? &GPIO_CRL(port) : &GPIO_CRH(port);
  uint32_t sh = (pin & 7u) * 4u;
  *cr = (*cr & ~(0xFu << sh)) | (mode << sh);
}

struct gpio_out gpio_out_setup(uint8_t pin, uint8_t val) {
  struct gpio_out g = {pin};
  gpio_out_write(g, val);
  pin_mode(pin_table[pin].port, pin_table[pin].pin, 0x2u); /* output push-pull 2 MHz */
  return g;
}

void gpio_out_write(struct gpio_out g, uint8_t val) {
  const struct pin_map *m = &pin_table[g.pin];
  uint32_t bit = 1u << m->pin;
  GPIO_BSRR(m->port) = ((val != 0) ^ m->inverted) ? bit : bit << 16;
}

struct gpio_in gpio_in_setup(uint8_t pin) {
  struct gpio_in g = {pin};
  const struct pin_map *m = &pin_table[pin];
  pin_mode(m->port, m->pin, 0x8u); /* input with pull-up/down */
  GPIO_BSRR(m->port) = 1u << m->pin; /* ODR = 1: pull-up */
  return g;
}

uint8_t gpio_in_read(struct gpio_in g) {
  const struct pin_map *m = &pin_table[g.pin];
  return (uint8_t)(((GPIO_IDR(m->port) >> m->pin) & 1u) ^ m->inverted);
}

void IRQ6_Handler(void) { /* EXTI0: home switch */
  uint32_t t = DWT_CYCCNT;
  EXTI_PR = 1u << 0;
  struct gpio_in g = {CIB_PIN_HOME};
  gpio_edge_event(CIB_PIN_HOME, gpio_in_read(g), t);
}

void IRQ8_Handler(void) { /* EXTI2: e-stop */
  uint32_t t = DWT_CYCCNT;
  EXTI_PR = 1u << 2;
  struct gpio_in g = {CIB_PIN_ESTOP};
  gpio_edge_event(CIB_PIN_ESTOP, gpio_in_read(g), t);
}

void IRQ28_Handler(void) { /* TIM2: flash-sync input capture on CH2, both edges */
  if (TIM_SR & (1u << 2)) {
    uint32_t now = DWT_CYCCNT;
    uint16_t now16 = (uint16_t)TIM_CNT;
    uint16_t cap = (uint16_t)TIM_CCR2; /* reading clears the flag */
    uint32_t t = now - (uint16_t)(now16 - cap); /* CYCCNT at the captured edge */
    /* The F1's capture takes one edge polarity (CCxNP is reserved there): flip it for the next. */
    TIM_CCER ^= 1u << 5;
    struct gpio_in g = {CIB_PIN_FLASH_SYNC};
    gpio_edge_event(CIB_PIN_FLASH_SYNC, gpio_in_read(g), t);
  }
  TIM_SR = 0;
}

/* ---- timer ---- */

uint32_t timer_read_time(void) { return DWT_CYCCNT; }

/* The scheduler's compare (core/scheduler.h): SysTick as a one-shot, at least 64 cycles ahead (its
 * interrupt's entry and exit; nearer wakes are waited for inside the interrupt: SCHED_SPIN_TICKS). */
void timer_set_compare(uint32_t wake) {
  int32_t d = (int32_t)(wake - DWT_CYCCNT);
  if (d < 64) d = 64;
  if (d > 0xFFFFFF) d = 0xFFFFFF; /* SysTick is 24 bits: a later wake re-arms on the way */
  SYST_CSR = 0;
  SYST_RVR = (uint32_t)d - 1u;
  SYST_CVR = 0;
  SYST_CSR = 7; /* HCLK, interrupt, enable */
}

void timer_stop_compare(void) { SYST_CSR = 0; }

void SysTick_Handler(void) { sched_dispatch(); }

/* ---- uart ---- */

void IRQ37_Handler(void) {
  if ((USART_CR1 & (1u << 7)) && (USART_SR & (1u << 7))) { /* TXE with its interrupt on */
    if (bd.tx_tail != bd.tx_head) {
      USART_DR = bd.tx[bd.tx_tail % TX_RING];
      bd.tx_tail++;
    }
    if (bd.tx_tail == bd.tx_head) USART_CR1 &= ~(1u << 7); /* TXEIE off: nothing left */
  }
  while (USART_SR & (1u << 5)) { /* RXNE */
    uint8_t b = (uint8_t)USART_DR;
    if (bd.rx_head - bd.rx_tail < RX_RING) {
      bd.rx[bd.rx_head % RX_RING] = b;
      bd.rx_head++;
    }
  }
  if (USART_SR & (1u << 3)) (void)USART_DR; /* overrun: reading DR clears it */
}

int uart_read_byte(void) {
  if (bd.rx_tail == bd.rx_head) return -1;
  int b = bd.rx[bd.rx_tail % RX_RING];
  bd.rx_tail++;
  return b;
}

size_t uart_write(const uint8_t *data, size_t len) {
  /* Into the ring; the TXE interrupt sends. At 115200 baud a byte takes 87 us: waiting here would
   * starve the step generator. What does not fit is dropped and counted (events can be resent). */
  size_t i;
  for (i = 0; i < len; i++) {
    if (bd.tx_head - bd.tx_tail >= TX_RING) {
      bd.tx_dropped += (uint32_t)(len - i);
      break;
    }
    bd.tx[bd.tx_head % TX_RING] = data[i];
    bd.tx_head++;
  }
  uint32_t f = cm_irq_save();
  USART_CR1 |= 1u << 7; /* TXEIE */
  cm_irq_restore(f);
  return i;
}

/* ---- irq, watchdog, board ---- */

irqstatus_t irq_save(void) { return cm_irq_save(); }
void irq_restore(irqstatus_t f) { cm_irq_restore(f); }
void irq_wait(void) { cm_wfi(); }

void watchdog_init(uint32_t timeout_ms) {
  IWDG_KR = 0x5555;
  IWDG_PR = 3;                          /* LSI / 32 = 1.25 kHz */
  IWDG_RLR = (timeout_ms * 5u) / 4u;    /* ticks of 0.8 ms */
  IWDG_KR = 0xAAAA;
  IWDG_KR = 0xCCCC;                     /* start: cannot be stopped any more */
}
void watchdog_kick(void) { IWDG_KR = 0xAAAA; }
int board_reset_was_watchdog(void) { return bd.wd_reset; }

uint64_t board_entropy(void) {
  /* No RNG on the F103: the unique device id, a counter in uninitialised RAM (random at power-up,
   * incremented by every reset) and the cycle count at the first host byte would do; the first two
   * suffice to make consecutive boots differ. */
  uint64_t z = ((uint64_t)(UID0 ^ UID2) << 32 | UID1) ^ ((uint64_t)boot_counter * 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
int board_port_id(void) { return CIB_IDENTIFY_REPLY_PORT_STM32F103; }
int32_t board_capabilities(void) {
  return CIB_IDENTIFY_REPLY_CAP_FLASH_SYNC | CIB_IDENTIFY_REPLY_CAP_FOCUS | CIB_IDENTIFY_REPLY_CAP_ESTOP_INPUT;
}

static void clock_init72(void) {
  RCC_CR |= 1u << 16; /* HSEON */
  while (!(RCC_CR & (1u << 17))) {}
  FLASH_ACR = 0x12;   /* prefetch, 2 wait states */
  /* PLL = HSE x 9, APB1 = HCLK / 2, ADC / 6 */
  RCC_CFGR = (7u << 18) | (1u << 16) | (4u << 8) | (2u << 14);
  RCC_CR |= 1u << 24; /* PLLON */
  while (!(RCC_CR & (1u << 25))) {}
  RCC_CFGR = (RCC_CFGR & ~3u) | 2u; /* SYSCLK = PLL */
  while (((RCC_CFGR >> 2) & 3u) != 2u) {}
}

void board_init(void) {
  bd.wd_reset = (RCC_CSR >> 29) & 1u; /* IWDGRSTF */
  RCC_CSR |= 1u << 24;                /* RMVF: clear the reset flags */
  boot_counter++;
  clock_init72();
  RCC_APB2ENR |= (1u << 0) | (1u << 2) | (1u << 3) | (1u << 14); /* AFIO, GPIOA, GPIOB, USART1 */
  RCC_APB1ENR |= 1u << 0;                                        /* TIM2 */
  DEMCR |= 1u << 24;                                             /* TRCENA */
  DWT_CYCCNT = 0;
  DWT_CTRL |= 1u;                                                /* CYCCNTENA */
  /* USART1: PA9 TX alternate push-pull 50 MHz, PA10 input floating (reset state). */
  pin_mode(GPIOA, 9, 0xBu);
  USART_BRR = 72000000u / CIB_LINK_BAUD;
  USART_CR1 = (1u << 13) | (1u << 5) | (1u << 3) | (1u << 2);    /* UE, RXNEIE, TE, RE */
  /* EXTI0 (PA0 home) and EXTI2 (PA2 e-stop), both edges. */
  AFIO_EXTICR1 = 0;
  EXTI_RTSR |= (1u << 0) | (1u << 2);
  EXTI_FTSR |= (1u << 0) | (1u << 2);
  EXTI_IMR |= (1u << 0) | (1u << 2);
  /* TIM2 free-running at 72 MHz, CH2 capture of PA1 (TI2) on both edges. */
  TIM_ARR = 0xFFFF;
  TIM_CCMR1 = 1u << 8;                      /* CC2S = 01: IC2 on TI2 */
  /* CC2E; CC2P = 1: the first edge to capture is the falling one (the line is active low); the
   * interrupt flips CC2P after each capture, so both edges are captured. */
  TIM_CCER = (1u << 4) | (1u << 5);
  TIM_DIER = 1u << 2;                       /* CC2IE */
  TIM_CR1 = 1;
  /* Step timer above everything; inputs next; the link last. */
  SCB_SHPR3 = (SCB_SHPR3 & 0x00FFFFFFu) | (0x00u << 24); /* SysTick priority 0 */
  nvic_priority(IRQ_EXTI2, 0x10);
  nvic_priority(IRQ_TIM2, 0x20);
  nvic_priority(IRQ_EXTI0, 0x20);
  nvic_priority(IRQ_USART1, 0x80);
  nvic_enable(IRQ_EXTI0);
  nvic_enable(IRQ_EXTI2);
  nvic_enable(IRQ_TIM2);
  nvic_enable(IRQ_USART1);
}

int main(void) {
  board_init();
  core_init();
  core_run();
}
