#include "wheelload/hal/socketcan/monotonic_clock.hpp"

#include <cerrno>
#include <ctime>

namespace wheelload::hal::socketcan {

std::uint64_t monotonic_now_us() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000u +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

std::uint64_t MonotonicClock::now_us() { return monotonic_now_us(); }

void sleep_until_us(std::uint64_t deadline_us) noexcept {
  timespec deadline{};
  deadline.tv_sec = static_cast<time_t>(deadline_us / 1000000u);
  deadline.tv_nsec = static_cast<long>((deadline_us % 1000000u) * 1000u);
  // An absolute deadline survives EINTR unchanged: just sleep again.
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
  }
}

}  // namespace wheelload::hal::socketcan
