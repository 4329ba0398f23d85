/* Vector table and reset handler shared by the Cortex-M3 ports: copy .data, zero .bss, call main.
 * The port defines the handlers it uses; the rest fall into Default_Handler. */
#include <stdint.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
int main(void);

void Reset_Handler(void);
void Default_Handler(void);
void HardFault_Handler(void) __attribute__((weak, alias("Default_Handler")));
void SysTick_Handler(void) __attribute__((weak, alias("Default_Handler")));
#define IRQ(n) void IRQ##n##_Handler(void) __attribute__((weak, alias("Default_Handler")));
IRQ(0) IRQ(1) IRQ(2) IRQ(3) IRQ(4) IRQ(5) IRQ(6) IRQ(7) IRQ(8) IRQ(9) IRQ(10) IRQ(11) IRQ(12) IRQ(13) IRQ(14)
IRQ(15) IRQ(16) IRQ(17) IRQ(18) IRQ(19) IRQ(20) IRQ(21) IRQ(22) IRQ(23) IRQ(24) IRQ(25) IRQ(26) IRQ(27) IRQ(28)
IRQ(29) IRQ(30) IRQ(31) IRQ(32) IRQ(33) IRQ(34) IRQ(35) IRQ(36) IRQ(37) IRQ(38) IRQ(39) IRQ(40) IRQ(41) IRQ(42)
#undef IRQ

__attribute__((section(".isr_vector"), used)) void (*const vector_table[16 + 43])(void) = {
  (void (*)(void))(&_estack), Reset_Handler, Default_Handler /* NMI */, HardFault_Handler,
  Default_Handler, Default_Handler, Default_Handler, 0, 0, 0, 0, Default_Handler /* SVC */, Default_Handler, 0,
  Default_Handler /* PendSV */, SysTick_Handler,
#define IRQ(n) IRQ##n##_Handler,
  IRQ(0) IRQ(1) IRQ(2) IRQ(3) IRQ(4) IRQ(5) IRQ(6) IRQ(7) IRQ(8) IRQ(9) IRQ(10) IRQ(11) IRQ(12) IRQ(13) IRQ(14)
  IRQ(15) IRQ(16) IRQ(17) IRQ(18) IRQ(19) IRQ(20) IRQ(21) IRQ(22) IRQ(23) IRQ(24) IRQ(25) IRQ(26) IRQ(27) IRQ(28)
  IRQ(29) IRQ(30) IRQ(31) IRQ(32) IRQ(33) IRQ(34) IRQ(35) IRQ(36) IRQ(37) IRQ(38) IRQ(39) IRQ(40) IRQ(41) IRQ(42)
#undef IRQ
};

void Reset_Handler(void) {
  uint32_t *src = &_sidata, *dst = &_sdata;
  while (dst < &_edata) *dst++ = *src++;
  for (dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  main();
  for (;;) {}
}

void Default_Handler(void) {
  for (;;) {}
}
