/* QEMU's mps2-an386 (ARM AN386, Cortex-M4F), as hw/arm/mps2.c maps it: ZBT SSRAM1, 4 MiB at
   0x0000_0000, where QEMU loads the image and the vector table sits; ZBT SSRAM2&3, 4 MiB at
   0x2000_0000, for data, bss and the stack. On the real board SSRAM1 also holds the code. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
