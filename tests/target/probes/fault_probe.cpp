// Faults on purpose: a load through a misaligned pointer with unaligned-access trapping on is a
// UsageFault, escalated to HardFault (fault handlers are not enabled separately), and the
// handler must report it and end the run with semihost::kStatusFault (139).
#include "wheelload/hal/mcu/semihost.hpp"

#include <cstdint>

int main() {
  wheelload::hal::mcu::semihost::write("fault_probe: about to fault\n");
  auto& ccr = *reinterpret_cast<volatile std::uint32_t*>(0xE000ED14);
  ccr = ccr | (1u << 3);  // UNALIGN_TRP
  __asm volatile("dsb\n\tisb" ::: "memory");
  static std::uint32_t words[2] = {1, 2};
  const auto address = reinterpret_cast<std::uintptr_t>(words) + 1;
  const std::uint32_t value = *reinterpret_cast<volatile const std::uint32_t*>(address);
  wheelload::hal::mcu::semihost::write(value != 0 ? "selftest: PASS (no fault?)\n" : "selftest: PASS\n");
  return 0;
}
