/* Linker script for the wheelload MCU images on QEMU's MPS2 boards.
 *
 * QEMU 7.2's memory map (`info mtree`) is the same for both boards in the two areas used here:
 *   mps2-an386 (Cortex-M4) and mps2-an500 (Cortex-M7):
 *     0x00000000 - 0x003fffff  ZBT SSRAM1, 4 MiB   (code; the core fetches its vectors at 0)
 *     0x20000000 - 0x203fffff  ZBT SSRAM2/3, 4 MiB (data)
 * The board RAM beyond (16 MiB at 0x21000000 on an386, at 0x60000000 on an500) differs between
 * the two and is not used. Both regions below are kept well inside the 4 MiB so that an image that
 * links here also fits a typical Cortex-M4F/M7 part (1 MiB flash, 256 KiB SRAM); raise them
 * (never above 4M) if the firmware outgrows that.
 */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 1M
  RAM   (rw)  : ORIGIN = 0x20000000, LENGTH = 256K
}

/* Main stack size; override with -Wl,--defsym=WHEELLOAD_STACK_SIZE=<bytes> (a multiple of 8),
 * as wheelload_add_mcu_image(... STACK_SIZE n) does. */
WHEELLOAD_STACK_SIZE = DEFINED(WHEELLOAD_STACK_SIZE) ? WHEELLOAD_STACK_SIZE : 8K;

ENTRY(Reset_Handler)

SECTIONS
{
  .isr_vector ORIGIN(FLASH) :
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text :
  {
    *(.text .text.* .gnu.linkonce.t.*)
    *(.glue_7 .glue_7t .vfp11_veneer .v4_bx)
    KEEP(*(.init))
    KEEP(*(.fini))
    *(.rodata .rodata.* .gnu.linkonce.r.*)
    . = ALIGN(4);
  } > FLASH

  /* The vehicle's calibration record (wheelload/app/calibration_record.hpp), in its own section
   * so that it can be written to its own flash page at end of line without relinking; the
   * firmware reads it between these symbols at boot (an empty section: no record). */
  .wl_calibration :
  {
    . = ALIGN(8);
    __wl_calibration_start = .;
    KEEP(*(.wl_calibration))
    __wl_calibration_end = .;
    . = ALIGN(4);
  } > FLASH

  /* Unwind tables: nothing throws (-fno-exceptions), but libgcc's objects still carry them. */
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  /* Static constructors and destructors, run by newlib's __libc_init_array/__libc_fini_array. */
  .preinit_array :
  {
    PROVIDE_HIDDEN(__preinit_array_start = .);
    KEEP(*(.preinit_array))
    PROVIDE_HIDDEN(__preinit_array_end = .);
  } > FLASH
  .init_array :
  {
    PROVIDE_HIDDEN(__init_array_start = .);
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    PROVIDE_HIDDEN(__init_array_end = .);
  } > FLASH
  .fini_array :
  {
    PROVIDE_HIDDEN(__fini_array_start = .);
    KEEP(*(SORT(.fini_array.*)))
    KEEP(*(.fini_array))
    PROVIDE_HIDDEN(__fini_array_end = .);
  } > FLASH

  /* The stack comes first in RAM: growing down past its end leaves RAM instead of running into
   * .data and .bss (on parts that fault there; QEMU's MPS2 ignores the writes, see
   * stack_usage.hpp). Reset_Handler paints it from __stack_bottom__ for the high-water mark. */
  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    __stack_bottom__ = .;
    . = . + WHEELLOAD_STACK_SIZE;
    . = ALIGN(8);
    __stack_top__ = .;
  } > RAM
  /* newlib's crt0 falls back to __stack when the debugger reports no stack (SYS_HEAPINFO). */
  __stack = __stack_top__;

  /* Initialised data: linked at its RAM address, stored in flash, copied by Reset_Handler. */
  .data :
  {
    . = ALIGN(4);
    __data_start__ = .;
    *(.data .data.* .gnu.linkonce.d.*)
    *(.tm_clone_table)
    . = ALIGN(4);
    __data_end__ = .;
  } > RAM AT > FLASH
  __data_load__ = LOADADDR(.data);

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    __bss_start__ = .;
    *(.bss .bss.* .gnu.linkonce.b.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end__ = .;
  } > RAM

  /* No heap: newlib's crt0 still wants to know where one would start. */
  . = ALIGN(8);
  end = .;
  __end__ = .;

  /* heap_guard.cpp puts malloc, free, _sbrk, operator new... here: any kept reference to them
   * is an error that names the caller. */
  /DISCARD/ :
  {
    *(.wheelload_heap_is_disabled)
  }
}

ASSERT(ADDR(.isr_vector) == 0, "mps2.ld: the vector table must be at address 0")
ASSERT(SIZEOF(.isr_vector) > 0, "mps2.ld: no vector table; link hal/mcu/startup_cortex_m.cpp as an object (wheelload_add_mcu_image does)")
ASSERT(DEFINED(wheelload_heap_guard_linked), "mps2.ld: hal/mcu/heap_guard.cpp is not linked, so the heap is not refused; use wheelload_add_mcu_image")
ASSERT(WHEELLOAD_STACK_SIZE % 8 == 0, "mps2.ld: WHEELLOAD_STACK_SIZE must be a multiple of 8 (AAPCS stack alignment)")
