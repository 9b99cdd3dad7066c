#pragma once
/// What wheelload-sim --record writes beside its bus.log and wheelload-replay --truth reads back
/// (docs/replay.md): the recorded logs' conventions and truth.csv.
#include <array>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "wheelload/harness/types.hpp"

namespace wheelload::harness {

/// The epoch of recorded logs: simulated time 0 is written as 1700000000.000000 s since the
/// Unix epoch (2023-11-14 22:13:20 UTC), so a recorded log looks like any candump -l log and
/// its timestamps minus 1700000000 are the simulated time.
inline constexpr std::uint64_t kRecordEpochUs = 1700000000ull * 1000000ull;

/// The interface name written on every recorded line (canplayer maps it: vcan0=vcan0, can0=vcan0).
inline constexpr const char* kRecordInterface = "vcan0";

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
