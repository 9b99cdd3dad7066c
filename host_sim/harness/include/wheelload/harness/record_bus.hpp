#pragma once
/// Recording what the simulated truck puts on the bus (wheelload-sim --record, docs/replay.md):
/// a CanBus decorator that copies every sensor frame the bus accepted to a sink (normally a
/// hal::candump_log::CandumpLogWriter) stamped with the simulated time. The recorded files'
/// conventions and the truth file are in truth_csv.hpp (the replay reads them without the plant).
#include <array>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "wheelload/common/atomic_file.hpp"
#include "wheelload/hal/can_bus.hpp"
#include "wheelload/harness/simulation.hpp"
#include "wheelload/harness/truth_csv.hpp"

namespace wheelload::harness {

struct RecordingCounters {
  std::uint64_t frames_recorded = 0;  ///< frames the inner bus accepted and the sink took
  std::uint64_t sink_failures = 0;    ///< frames the inner bus accepted but the sink refused
  std::uint64_t not_sent = 0;         ///< frames the inner bus refused (kFull, ...): not recorded
};

/// Wraps the bus the sensor frames are sent on. send() forwards to `inner`; a frame the inner
/// bus accepted (kOk) is also handed to `sink` with timestamp_us = epoch_us + the time last set
/// with set_time_us() (the simulated time in microseconds). receive() is the inner bus's.
/// A frame the inner bus refused was not on the bus and is not recorded.
class RecordingCanBus final : public hal::CanBus {
 public:
  RecordingCanBus(hal::CanBus& inner, hal::CanBus& sink, std::uint64_t epoch_us = kRecordEpochUs)
      : inner_(inner), sink_(sink), epoch_us_(epoch_us) {}

  void set_time_us(std::uint64_t sim_time_us) noexcept { now_us_ = sim_time_us; }

  hal::CanStatus send(const hal::CanFrame& frame) override;
  hal::CanStatus receive(hal::CanFrame& out) override { return inner_.receive(out); }

  const RecordingCounters& counters() const noexcept { return counters_; }

 private:
  hal::CanBus& inner_;
  hal::CanBus& sink_;
  std::uint64_t epoch_us_;
  std::uint64_t now_us_ = 0;
  RecordingCounters counters_;
};

using common::AtomicOutputFile;

}  // namespace wheelload::harness
