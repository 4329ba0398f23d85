/* STM32F103C8 (Blue Pill): 64 KB flash, 20 KB RAM. The firmware's goal is <= 32 KB / <= 8 KB. */
MEMORY
{
  FLASH (rx) : ORIGIN = 0x08000000, LENGTH = 64K
  RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 20K
}
INCLUDE cortexm.ld
