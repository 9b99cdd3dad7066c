#pragma once
/// Timing with the SysTick timer, which every Cortex-M3/M4/M7 has.
///
/// SysTick runs free on the processor clock (CSR = 5: enable, processor clock, no interrupt),
/// counting down from RVR = 0xFFFFFF and wrapping, so an interval is the difference of two reads
/// modulo 2^24. On silicon a tick is one core clock cycle. Under QEMU with `-icount shift=0`
/// the virtual clock advances 1 ns per instruction and SysTick ticks at the board's system
/// clock, so a tick is a fixed number of *instructions* (not cycles): 40 on mps2-an386 and 40 on
/// mps2-an500 as well (QEMU 7.2 clocks both at 25 MHz; measured with
/// calibrate_instructions_per_tick(), and instructions_per_call() agreed to one instruction with
/// an instruction trace, `-singlestep -d exec`). Without -icount the ratio follows the host's
/// speed and the figures mean nothing.

#include <cstdint>

namespace wheelload::hal::mcu {

namespace systick {

/// Largest interval that can be measured: 2^24 - 1 ticks (about 671 million instructions under
/// QEMU at 40 instructions per tick). Longer intervals alias silently.
inline constexpr std::uint32_t kMaxTicks = 0x00FFFFFFu;

/// Starts SysTick as a free-running down-counter (RVR = 0xFFFFFF, CVR cleared, CSR = 5).
/// Restarting clears the current count.
void start() noexcept;

/// Current counter value; it counts *down*.
std::uint32_t now() noexcept;

/// Ticks from the read `earlier` to the later read `later`, modulo 2^24.
constexpr std::uint32_t elapsed_ticks(std::uint32_t earlier, std::uint32_t later) noexcept {
  return (earlier - later) & kMaxTicks;
}

}  // namespace systick

/// Instructions per SysTick tick, measured by timing a loop of known instruction count
/// (2 instructions x 1,000,000 iterations) and rounded to the nearest integer. Starts SysTick.
/// Only meaningful under QEMU with -icount shift=0; on silicon it returns how many loop
/// instructions retire per cycle, inverted (about 1 on an M4, less on the dual-issue M7).
std::uint32_t calibrate_instructions_per_tick() noexcept;

/// Average instruction count of one call of `fn(context)`, over `repetitions` calls
/// (repetitions > 0), minus the cost of the same loop calling an empty function, rounded to
/// the nearest instruction. Starts SysTick. `instructions_per_tick` comes from
/// calibrate_instructions_per_tick(). Both loops together must stay below systick::kMaxTicks
/// ticks (repetitions x (instructions per call + ~10) / instructions_per_tick < 2^24).
std::uint32_t instructions_per_call(void (*fn)(void*), void* context, std::uint32_t repetitions,
                                    std::uint32_t instructions_per_tick) noexcept;

/// Same for any callable: `step()` is called `repetitions` times through an out-of-line thunk,
/// so the count includes the thunk's prologue and epilogue (and everything it calls) but not
/// the bare call and return that the empty baseline also has.
/// Make `step` store its result somewhere the compiler cannot see through (a member, a
/// volatile), or the optimiser removes the work being measured.
template <typename Step>
std::uint32_t instructions_per_call(Step& step, std::uint32_t repetitions,
                                    std::uint32_t instructions_per_tick) noexcept {
  return instructions_per_call([](void* context) { (*static_cast<Step*>(context))(); }, &step,
                               repetitions, instructions_per_tick);
}

}  // namespace wheelload::hal::mcu
