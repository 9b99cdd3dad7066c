#pragma once
/// The Linux main loop's clock and sleep: CLOCK_MONOTONIC in microseconds. The firmware never
/// calls these; the port's loop reads the clock and hands the time to the firmware's tick.
#include <cstdint>

#include "wheelload/hal/can_bus.hpp"

namespace wheelload::hal::socketcan {

/// CLOCK_MONOTONIC in microseconds since an unspecified start (boot on Linux). Never goes back;
/// does not jump with the wall clock. The same clock SocketCanBus stamps frames on by default.
class MonotonicClock final : public Clock {
 public:
  std::uint64_t now_us() override;
};

/// CLOCK_MONOTONIC now, in microseconds (what MonotonicClock::now_us() returns).
std::uint64_t monotonic_now_us() noexcept;

/// Sleeps until CLOCK_MONOTONIC reaches `deadline_us` (absolute, so a loop that adds its period
/// to the last deadline does not drift). Returns at once when the deadline has passed; resumes
/// the sleep after a signal interrupts it.
void sleep_until_us(std::uint64_t deadline_us) noexcept;

}  // namespace wheelload::hal::socketcan
