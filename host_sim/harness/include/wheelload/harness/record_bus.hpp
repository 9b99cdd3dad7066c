#pragma once
/// Recording what the simulated truck puts on the bus (wheelload-sim --record, docs/replay.md):
/// a CanBus decorator that copies every sensor frame the bus accepted to a sink (normally a
/// hal::candump_log::CandumpLogWriter) stamped with the simulated time, and the truth file the
/// replay scores against.
#include <array>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "wheelload/hal/can_bus.hpp"
#include "wheelload/harness/simulation.hpp"

namespace wheelload::harness {

/// The epoch of recorded logs: simulated time 0 is written as 1700000000.000000 s since the
/// Unix epoch (2023-11-14 22:13:20 UTC), so a recorded log looks like any candump -l log and
/// its timestamps minus 1700000000 are the simulated time.
inline constexpr std::uint64_t kRecordEpochUs = 1700000000ull * 1000000ull;

/// The interface name written on every recorded line (canplayer maps it: vcan0=vcan0, can0=vcan0).
inline constexpr const char* kRecordInterface = "vcan0";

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

/// An output file written as "<path>.partial" and renamed to <path> by commit(), so <path> is
/// either the previous version or complete; without commit() (an exception, an early return) the
/// destructor removes the partial file. For outputs streamed while a run goes on (bus.log).
class AtomicOutputFile {
 public:
  /// Throws std::runtime_error when the file cannot be created.
  explicit AtomicOutputFile(std::string path);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;
  std::ostream& stream() { return out_; }
  /// Flushes, closes and renames into place. Throws std::runtime_error on a write or rename error.
  void commit();

 private:
  std::string path_, partial_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Writes truth.csv (atomically, like timeseries.csv) from harness::run's rows: one row per
/// row of timeseries.csv (the scenario's output rate, at instants with a fresh estimate), every
/// value in the shortest text that reads back to the same double, so a replay scores exactly as
/// the simulation did. Columns: t_s, true_load1_N..6, true_ltr_axle1..3, true_ltr,
/// true_q1_m..true_theta_rad, true_q1d_mps..true_thetad_radps (the measured coordinates' true
/// values and rates), direct_load1_N..6 (the eq. 5 baseline on the raw measured q).
void write_truth_csv(const std::string& path, const std::vector<Row>& rows);
/// truth.csv piece by piece, for a stream the caller makes atomic (AtomicOutputFile): the
/// header line, then one line per row (the same text write_truth_csv writes).
void write_truth_csv_header(std::ostream& out);
void write_truth_csv_row(std::ostream& out, const Row& r);

/// One row of truth.csv, read back.
struct TruthRow {
  double t_s = 0.0;
  std::array<double, 6> load_N{};
  std::array<double, 3> axle_ltr{};
  double ltr = 0.0;
  Vec8 q = Vec8::Zero();
  Vec8 qd = Vec8::Zero();
  std::array<double, 6> direct_load_N{};
};

/// Reads truth.csv. Throws std::runtime_error naming the file and line on a bad header, a short
/// row or a value that is not a number.
std::vector<TruthRow> read_truth_csv(const std::string& path);

}  // namespace wheelload::harness
