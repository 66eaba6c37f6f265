/* QEMU's MPS2 boards AN385 / AN386 (Cortex-M4) / AN500 (Cortex-M7): 4 MiB SSRAM1 at
   0x0000_0000 holds the image (loaded by -kernel), 4 MiB SSRAM2/3 at 0x2000_0000 is
   the RAM. The stack starts at the end of RAM. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
