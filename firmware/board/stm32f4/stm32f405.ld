/* STM32F405/407 memory map (RM0090 §2.3, §3.3): 1 MB flash in 12 sectors, 128 KB SRAM1+SRAM2.
 * Sectors 10 and 11 (0x080C0000 and 0x080E0000, 128 KB each) are reserved for the persistent
 * configuration (two slots, board/stm32f4/config_store.hpp), so a reflash of the image never
 * erases it. The 64 KB CCM RAM is not used.
 * .bss and .noinit are NOLOAD: they occupy RAM only, never the image, and .noinit is not zeroed
 * at reset (it carries the fault record across a reset). */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH  (rx)  : ORIGIN = 0x08000000, LENGTH = 768K
  CONFIG (r)   : ORIGIN = 0x080C0000, LENGTH = 256K
  RAM    (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

__stack_size = 8K;
__config_start = ORIGIN(CONFIG);
__config_size = LENGTH(CONFIG);

SECTIONS
{
  .isr_vector : ALIGN(4)
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text : ALIGN(4)
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    *(.glue_7) *(.glue_7t) *(.eh_frame)
    . = ALIGN(4);
  } > FLASH

  .ARM.exidx : ALIGN(4)
  {
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
  } > FLASH

  .init_array : ALIGN(4)
  {
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  .noinit (NOLOAD) : ALIGN(4)
  {
    *(.noinit .noinit.*)
    . = ALIGN(4);
    __noinit_end = .;
  } > RAM

  /* The main stack sits at the top of RAM; the link fails if the statics grow into it. */
  __stack_top = ORIGIN(RAM) + LENGTH(RAM);
  __stack_limit = __stack_top - __stack_size;
  ASSERT(__noinit_end <= __stack_limit, "static RAM overlaps the stack")
}
