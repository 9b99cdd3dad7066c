#pragma once
/// How many observer periods each step stands for: the firmware loop runs one step per tick_us
/// (or per sensor sample), but a step may come late, early or twice in a period. The road delay
/// line advances the travelled distance by these periods, and the missed ones are counted
/// (EcuCounters::missed_periods).
#include <cstdint>

#include "wheelload/protocol/protocol_table.hpp"

namespace wheelload::app {

class LoopSchedule {
 public:
  /// More periods than this since the last step (a clock jump, a stall): a new schedule.
  static constexpr std::uint32_t kMaxPeriodsPerStep = 1000;

  /// Observer periods that passed since the last step, counted against a schedule of steps one
  /// tick_us apart rather than from tick to tick: jitter counts nothing, a late tick counts
  /// every period it lost, and the periods summed over any stretch of steps equal the time
  /// elapsed to within half a period. The road delay line advances the travelled distance by
  /// them: a late step must move the road by the distance really travelled, or every axle would
  /// read the road that many periods behind until fresh preview reached it
  /// (docs/robustness.md). 0 when a step comes a second time in one period (after a jittered
  /// late one). 1 at the first step. Adds the periods lost (periods - 1 when above 1) to
  /// `missed`, which the caller zeroes.
  ///
  /// The schedule follows the loop's mean phase (1/64 of each step's deviation once settled):
  /// anchored to the first step alone, a first step that happened to be late would make every
  /// early one look like two periods. A clock that went back or jumped further than
  /// kMaxPeriodsPerStep starts a new schedule at this step. Divides only when late: on a
  /// Cortex-M a 64-bit division is a library call.
  std::uint32_t periods_since_last_step(std::uint64_t now_us, std::uint32_t tick_us, std::uint32_t& missed) {
    const std::uint64_t tick = tick_us;
    if (!have_stepped_ || now_us + tick / 2 < schedule_us_) {
      have_stepped_ = true;
      schedule_us_ = now_us;
      phase_weight_ = 1;
      return 1;
    }
    const std::uint64_t since = now_us + tick / 2 - schedule_us_;  // half a period ahead: rounds
    std::uint64_t periods = since < tick ? 0 : (since < 2 * tick ? 1 : since / tick);
    if (periods > 1) missed = periods - 1 > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<std::uint32_t>(periods - 1);
    if (periods > kMaxPeriodsPerStep) {
      schedule_us_ = now_us;
      phase_weight_ = 1;
      return kMaxPeriodsPerStep;
    }
    schedule_us_ += periods * tick;
    // The mean of the deviations over the first 64 steps, then an exponential mean over 64. A
    // 32-bit division: the deviation is within half a period.
    const auto deviation_us = static_cast<std::int32_t>(static_cast<std::int64_t>(now_us - schedule_us_));
    if (phase_weight_ < 64) ++phase_weight_;
    schedule_us_ += static_cast<std::uint64_t>(static_cast<std::int64_t>(deviation_us / phase_weight_));
    return static_cast<std::uint32_t>(periods);
  }

 private:
  std::uint64_t schedule_us_ = 0;  ///< when this step was due on the schedule
  std::int32_t phase_weight_ = 1;  ///< steps averaged into the schedule's phase (up to 64)
  bool have_stepped_ = false;
};

/// In the sensor-synchronous loop the sensor's clock is the step's: with a sample counter in
/// this sample (`this_sample`) and the one before (`last_sample`, both -1 when absent), the
/// samples between them, each `ticks_per_sample` observer periods long (the road sample's
/// period over the tick: 10 for 100 Hz road frames and a 1 kHz observer), are the periods,
/// whatever the ECU's clock says (a clock stepped by NTP on a bench PC, a sample whose frame was
/// lost). Trusted only when the time roughly agrees (at most `periods` + 2 samples): a reordered
/// or repeated counter is not a quarter of a second of travel. Replaces `periods` and `missed`
/// (the periods of the samples that did not come) when trusted.
inline void periods_from_sample_counter(std::int16_t this_sample, std::int16_t last_sample, std::uint32_t ticks_per_sample,
                                        std::uint32_t& periods, std::uint32_t& missed) {
  if (this_sample < 0 || last_sample < 0) return;
  if (ticks_per_sample == 0) ticks_per_sample = 1;
  std::int32_t samples = this_sample - last_sample;
  if (samples <= 0) samples += protocol::kSampleCounterModulo;
  const std::uint32_t ticks = static_cast<std::uint32_t>(samples) * ticks_per_sample;
  if (ticks <= periods + 2u * ticks_per_sample) {
    periods = ticks;
    missed = ticks - ticks_per_sample;
  }
}

}  // namespace wheelload::app
