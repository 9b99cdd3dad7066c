// Reset and exception entry for the Cortex-M4F / M7 images (mps2-an386, mps2-an500 under QEMU).
//
// Boot order: the core loads SP and PC from the vector table at 0, Reset_Handler prepares RAM and
// the FPU and hands over to newlib's _mainCRTStartup (rdimon-crt0.o from -specs=rdimon.specs),
// which runs the static constructors, main() and exit(). Two of crt0's hooks are replaced: the
// stack set-up (_stack_init, below) and the stdio set-up (initialise_monitor_handles, in
// runtime_stubs.cpp).

#include "wheelload/hal/mcu/semihost.hpp"
#include "wheelload/hal/mcu/stack_usage.hpp"
#include "wheelload/hal/mcu/text.hpp"

#include <cstdint>
#include <cstring>

// Symbols from mps2.ld.
extern "C" {
extern std::uint32_t __data_load__[];
extern std::uint32_t __data_start__[];
extern std::uint32_t __data_end__[];
extern std::uint32_t __bss_start__[];
extern std::uint32_t __bss_end__[];
extern std::uint32_t __stack_bottom__[];
extern std::uint32_t __stack_top__[];

void _mainCRTStartup();  // newlib: static constructors, main(), exit()

[[noreturn]] void Reset_Handler();
void Default_Handler() noexcept;
void _stack_init() noexcept;
[[noreturn]] void wheelload_fault_report(const std::uint32_t* frame);
}

namespace {

using Handler = void (*)();

// System control block registers (ARMv7-M ARM, B3.2).
volatile std::uint32_t& reg(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
constexpr std::uintptr_t kCpacr = 0xE000ED88;  // coprocessor access control
constexpr std::uintptr_t kCfsr = 0xE000ED28;   // configurable fault status
constexpr std::uintptr_t kHfsr = 0xE000ED2C;   // hard fault status
constexpr std::uintptr_t kMmfar = 0xE000ED34;  // memory-manage fault address
constexpr std::uintptr_t kBfar = 0xE000ED38;   // bus fault address

// The ARMv7-M vector table: the initial main stack pointer, then handler addresses.
struct VectorTable {
  const void* initial_stack_pointer;
  Handler reset;
  Handler system[14];  // exceptions 2..15
  Handler irq[32];     // the MPS2 FPGA images wire 32 external interrupts (CMSDK UARTs, timers...)
};

}  // namespace

// Every handler is weak so that a driver or the application can take it over by defining a
// function of the same name (for example the RX interrupt of a CAN controller).
#define WHEELLOAD_WEAK_HANDLER(name) \
  extern "C" void name() noexcept __attribute__((weak, alias("Default_Handler")))
WHEELLOAD_WEAK_HANDLER(NMI_Handler);
WHEELLOAD_WEAK_HANDLER(HardFault_Handler);
WHEELLOAD_WEAK_HANDLER(MemManage_Handler);
WHEELLOAD_WEAK_HANDLER(BusFault_Handler);
WHEELLOAD_WEAK_HANDLER(UsageFault_Handler);
WHEELLOAD_WEAK_HANDLER(SVC_Handler);
WHEELLOAD_WEAK_HANDLER(DebugMon_Handler);
WHEELLOAD_WEAK_HANDLER(PendSV_Handler);
WHEELLOAD_WEAK_HANDLER(SysTick_Handler);
WHEELLOAD_WEAK_HANDLER(Irq_Handler);
#undef WHEELLOAD_WEAK_HANDLER

// Placed at address 0 by mps2.ld (KEEP(*(.isr_vector))); built from address constants only, so it
// is constant-initialised and lives in flash, not filled in at run time.
extern "C" const VectorTable wheelload_vector_table __attribute__((section(".isr_vector"), used)) = {
    __stack_top__,
    Reset_Handler,
    {
        NMI_Handler,         // 2
        HardFault_Handler,   // 3
        MemManage_Handler,   // 4
        BusFault_Handler,    // 5
        UsageFault_Handler,  // 6
        nullptr,             // 7..10 reserved
        nullptr,
        nullptr,
        nullptr,
        SVC_Handler,       // 11
        DebugMon_Handler,  // 12
        nullptr,           // 13 reserved
        PendSV_Handler,    // 14
        SysTick_Handler,   // 15
    },
    {Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler,
     Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler,
     Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler,
     Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler,
     Irq_Handler, Irq_Handler, Irq_Handler, Irq_Handler},
};
static_assert(sizeof(VectorTable) == (16 + 32) * sizeof(void*), "vector table layout");

extern "C" [[noreturn]] void Reset_Handler() {
  // The FPU goes on first: with -mfloat-abi=hard the compiler may move data through VFP
  // registers anywhere, including in the copy loops below, and a VFP instruction with CP10/CP11
  // disabled is a UsageFault (NOCP). DSB/ISB make the new access rights visible before the next
  // instruction (ARMv7-M ARM B3.2.20).
  reg(kCpacr) |= 0xFu << 20;
  __asm volatile("dsb\n\tisb" ::: "memory");

  // .data has its load image in flash (AT> FLASH in mps2.ld); QEMU loads the ELF exactly like a
  // flash programmer would, so this copy is exercised on the emulated boards too.
  std::memcpy(__data_start__, __data_load__,
              static_cast<std::size_t>(__data_end__ - __data_start__) * sizeof(std::uint32_t));
  std::memset(__bss_start__, 0,
              static_cast<std::size_t>(__bss_end__ - __bss_start__) * sizeof(std::uint32_t));

  wheelload::hal::mcu::paint_stack();

  _mainCRTStartup();
  // exit() does not return; should main's caller ever come back, stop loudly.
  wheelload::hal::mcu::semihost::exit(wheelload::hal::mcu::semihost::kStatusFault);
}

// newlib's crt0 asks the debugger (semihosting SYS_HEAPINFO) where the stack should be and moves
// SP there; QEMU answers with the top of the board's largest RAM (0x22000000 on mps2-an386,
// 0x61000000 on mps2-an500), which would leave the painted, size-checked stack region of
// mps2.ld unused. crt0 then calls the weak hook _stack_init with nothing on the stack yet, so this
// override puts SP back at the top of our region before anything is pushed.
extern "C" __attribute__((naked)) void _stack_init() noexcept {
  __asm volatile(
      "ldr r3, =__stack_top__\n\t"
      "mov sp, r3\n\t"
      "bx lr\n\t"
      ".ltorg");
}

// Reports which exception fired and where, then ends the run with a failure status, so that a
// crash under QEMU fails its ctest at once instead of hanging until the timeout.
extern "C" [[noreturn]] __attribute__((used)) void wheelload_fault_report(
    const std::uint32_t* frame) {
  namespace mcu = wheelload::hal::mcu;
  std::uint32_t ipsr = 0;
  __asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  const std::uint32_t exception = ipsr & 0x1FFu;
  static const char* const kNames[] = {"thread", "reset",      "NMI",       "HardFault",
                                       "MemManage", "BusFault", "UsageFault"};
  mcu::TextBuffer line;
  line.append("fault: ");
  if (exception < sizeof(kNames) / sizeof(kNames[0])) {
    line.append(kNames[exception]);
  } else {
    line.append("unexpected exception ").append_uint(exception);
  }
  // Exception frame (ARMv7-M B1.5.6): r0-r3, r12, lr, pc, xpsr.
  line.append(" pc=").append_hex(frame[6]).append(" lr=").append_hex(frame[5]);
  line.append(" cfsr=").append_hex(reg(kCfsr)).append(" hfsr=").append_hex(reg(kHfsr));
  line.append(" mmfar=").append_hex(reg(kMmfar)).append(" bfar=").append_hex(reg(kBfar));
  line.append('\n');
  mcu::semihost::write(line.c_str());
  mcu::semihost::exit(mcu::semihost::kStatusFault);
}

// Every exception and interrupt without its own handler lands here. It passes the stacked frame
// (MSP or PSP, per EXC_RETURN bit 2) to the reporter.
extern "C" __attribute__((naked)) void Default_Handler() noexcept {
  __asm volatile(
      "tst lr, #4\n\t"
      "ite eq\n\t"
      "mrseq r0, msp\n\t"
      "mrsne r0, psp\n\t"
      "b wheelload_fault_report\n\t");
}
