/* mps2.ld - Arm MPS2 FPGA boards under qemu (mps2-an385 Cortex-M3,
 * mps2-an386 Cortex-M4F, mps2-an500 Cortex-M7): code at 0, RAM at
 * 0x20000000; 4 MiB of each is safe on all three. */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 4M
    RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 4M
}
STACK_SIZE = 16K;
INCLUDE sections.ld
