/* mps2-an385 under QEMU: code in SSRAM1 at 0 (loaded by -kernel), data in SSRAM2 at 0x20000000. */
MEMORY
{
  FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 4M
  RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 1M
}
INCLUDE cortexm.ld
