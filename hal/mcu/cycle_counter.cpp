#include "wheelload/hal/mcu/cycle_counter.hpp"

namespace wheelload::hal::mcu {
namespace {

// SysTick registers (ARMv7-M ARM B3.3).
volatile std::uint32_t& reg(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
constexpr std::uintptr_t kSysTickCsr = 0xE000E010;
constexpr std::uintptr_t kSysTickRvr = 0xE000E014;
constexpr std::uintptr_t kSysTickCvr = 0xE000E018;
constexpr std::uint32_t kCsrEnableProcessorClock = 5;  // ENABLE | CLKSOURCE, TICKINT off

constexpr std::uint32_t kCalibrationIterations = 1000000;
constexpr std::uint32_t kInstructionsPerIteration = 2;  // subs + bne

__attribute__((noinline)) std::uint32_t timed_calls(void (*fn)(void*), void* context,
                                                    std::uint32_t repetitions) noexcept {
  const std::uint32_t begin = systick::now();
  for (std::uint32_t i = 0; i < repetitions; ++i) {
    fn(context);
  }
  return systick::elapsed_ticks(begin, systick::now());
}

__attribute__((noinline)) void empty_step(void*) noexcept { __asm volatile("" ::: "memory"); }

}  // namespace

namespace systick {

void start() noexcept {
  reg(kSysTickCsr) = 0;
  reg(kSysTickRvr) = kMaxTicks;
  reg(kSysTickCvr) = 0;  // any write clears the count; it reloads from RVR on the next tick
  reg(kSysTickCsr) = kCsrEnableProcessorClock;
}

std::uint32_t now() noexcept { return reg(kSysTickCvr); }

}  // namespace systick

std::uint32_t calibrate_instructions_per_tick() noexcept {
  systick::start();
  std::uint32_t counter = kCalibrationIterations;
  const std::uint32_t begin = systick::now();
  // A loop whose instruction count is fixed by construction, unlike compiled C++.
  __asm volatile(
      "1:\n\t"
      "subs %0, %0, #1\n\t"
      "bne 1b"
      : "+r"(counter)
      :
      : "cc");
  const std::uint32_t ticks = systick::elapsed_ticks(begin, systick::now());
  if (ticks == 0) {
    return 0;
  }
  const std::uint64_t instructions =
      std::uint64_t{kCalibrationIterations} * kInstructionsPerIteration;
  return static_cast<std::uint32_t>((instructions + ticks / 2) / ticks);
}

std::uint32_t instructions_per_call(void (*fn)(void*), void* context, std::uint32_t repetitions,
                                    std::uint32_t instructions_per_tick) noexcept {
  if (repetitions == 0) {
    return 0;
  }
  systick::start();
  const std::uint32_t base_ticks = timed_calls(empty_step, nullptr, repetitions);
  const std::uint32_t step_ticks = timed_calls(fn, context, repetitions);
  const std::int64_t net_instructions =
      (static_cast<std::int64_t>(step_ticks) - static_cast<std::int64_t>(base_ticks)) *
      static_cast<std::int64_t>(instructions_per_tick);
  if (net_instructions <= 0) {
    return 0;
  }
  return static_cast<std::uint32_t>((static_cast<std::uint64_t>(net_instructions) + repetitions / 2) /
                                    repetitions);
}

}  // namespace wheelload::hal::mcu
