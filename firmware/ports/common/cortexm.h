/* Cortex-M3 core registers shared by the ARM ports (NVIC, SCB, DWT, SysTick): the few the ports use. */
#ifndef CIB_CORTEXM_H
#define CIB_CORTEXM_H

#include <stdint.h>

#define REG32(addr) (*(volatile uint32_t *)(addr))

#define NVIC_ISER(n) REG32(0xE000E100u + 4u * (n))  /* interrupt set-enable */
#define NVIC_ICPR(n) REG32(0xE000E280u + 4u * (n))  /* interrupt clear-pending */
#define NVIC_IPR(n) (*(volatile uint8_t *)(0xE000E400u + (n)))  /* priority bytes */
#define SCB_AIRCR REG32(0xE000ED0Cu)
#define SCB_SHPR3 REG32(0xE000ED20u)
#define DEMCR REG32(0xE000EDFCu)
#define DWT_CTRL REG32(0xE0001000u)
#define DWT_CYCCNT REG32(0xE0001004u)
#define SYST_CSR REG32(0xE000E010u)
#define SYST_RVR REG32(0xE000E014u)
#define SYST_CVR REG32(0xE000E018u)

static inline void nvic_enable(int irq) { NVIC_ISER(irq >> 5) = 1u << (irq & 31); }
static inline void nvic_priority(int irq, uint8_t prio) { NVIC_IPR(irq) = prio; }
static inline void system_reset(void) {
  __asm__ volatile("dsb");
  SCB_AIRCR = (0x5FAu << 16) | (1u << 2); /* VECTKEY | SYSRESETREQ */
  for (;;) {}
}

static inline uint32_t cm_irq_save(void) {
  uint32_t primask;
  __asm__ volatile("mrs %0, primask\n cpsid i" : "=r"(primask)::"memory");
  return primask;
}
static inline void cm_irq_restore(uint32_t primask) { __asm__ volatile("msr primask, %0" ::"r"(primask) : "memory"); }
static inline void cm_wfi(void) { __asm__ volatile("wfi" ::: "memory"); }

#endif
