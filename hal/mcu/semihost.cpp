#include "wheelload/hal/mcu/semihost.hpp"

#include <cstdint>

namespace wheelload::hal::mcu::semihost {
namespace {

// Operation numbers and stop reasons from Arm's "Semihosting for AArch32 and AArch64" 2.0.
constexpr std::uint32_t kSysWrite0 = 0x04;
constexpr std::uint32_t kSysExit = 0x18;
constexpr std::uint32_t kSysExitExtended = 0x20;
constexpr std::uint32_t kAdpStoppedRunTimeErrorUnknown = 0x20023;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

std::uint32_t call(std::uint32_t operation, const void* argument) noexcept {
  std::uint32_t result = 0;
  // M-profile semihosting: r0 = operation, r1 = argument, BKPT 0xAB, result in r0.
  __asm volatile(
      "mov r0, %1\n\t"
      "mov r1, %2\n\t"
      "bkpt 0xAB\n\t"
      "mov %0, r0"
      : "=r"(result)
      : "r"(operation), "r"(argument)
      : "r0", "r1", "memory");
  return result;
}

}  // namespace

void write(const char* text) noexcept { call(kSysWrite0, text); }

void write(const char* data, std::size_t length) noexcept {
  char chunk[64];
  while (length > 0) {
    const std::size_t n = length < sizeof(chunk) - 1 ? length : sizeof(chunk) - 1;
    for (std::size_t i = 0; i < n; ++i) {
      chunk[i] = data[i];
    }
    chunk[n] = '\0';
    call(kSysWrite0, chunk);
    data += n;
    length -= n;
  }
}

void exit(int status) noexcept {
  if (status != kStatusSuccess) {
    // On 32-bit Arm, SYS_EXIT takes the reason itself in r1 and cannot carry a status;
    // SYS_EXIT_EXTENDED takes a {reason, status} block like the 64-bit SYS_EXIT.
    const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(status)};
    call(kSysExitExtended, block);
    call(kSysExit, reinterpret_cast<const void*>(std::uintptr_t{kAdpStoppedRunTimeErrorUnknown}));
  } else {
    call(kSysExit, reinterpret_cast<const void*>(std::uintptr_t{kAdpStoppedApplicationExit}));
  }
  // Only reached when no host services the call (for example a debugger that resumed).
  for (;;) {
    __asm volatile("wfi");
  }
}

}  // namespace wheelload::hal::mcu::semihost
