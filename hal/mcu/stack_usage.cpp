#include "wheelload/hal/mcu/stack_usage.hpp"

extern "C" {
extern std::uint32_t __stack_bottom__[];
extern std::uint32_t __stack_top__[];
}

namespace wheelload::hal::mcu {

void paint_stack() noexcept {
  std::uintptr_t sp = 0;
  __asm volatile("mov %0, sp" : "=r"(sp));
  // Volatile stores keep the compiler from turning the loop into a memset call, whose own frame
  // would sit in the very words being painted.
  for (volatile std::uint32_t* word = __stack_bottom__;
       reinterpret_cast<std::uintptr_t>(word) < sp; ++word) {
    *word = kStackPaint;
  }
}

std::size_t stack_size_bytes() noexcept {
  return static_cast<std::size_t>(__stack_top__ - __stack_bottom__) * sizeof(std::uint32_t);
}

std::size_t stack_used_bytes() noexcept {
  const volatile std::uint32_t* word = __stack_bottom__;
  while (word < __stack_top__ && *word == kStackPaint) {
    ++word;
  }
  return static_cast<std::size_t>(__stack_top__ - word) * sizeof(std::uint32_t);
}

bool stack_overflowed() noexcept {
  return *static_cast<volatile const std::uint32_t*>(__stack_bottom__) != kStackPaint;
}

}  // namespace wheelload::hal::mcu
