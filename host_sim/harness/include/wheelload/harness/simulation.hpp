#pragma once
/// The host harness: runs a scenario's plant, road, manoeuvre and sensors, feeds an estimator
/// (the observer in-process, or later the firmware over a CAN bus) and scores its estimates
/// against the truth. The outputs are `timeseries.csv` and `summary.json` (docs/outputs.md).
#include <array>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "wheelload/common/atomic_file.hpp"
#include "wheelload/harness/estimators.hpp"
#include "wheelload/harness/setup.hpp"
#include "wheelload/harness/summary_json.hpp"
#include "wheelload/observer/vehicle_description.hpp"
#include "wheelload/harness/types.hpp"
#include "wheelload/observer/vehicle_params.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace wheelload::harness {

struct RunResult {
  Summary summary;
  /// Every output row (decimated to the scenario's output rate) only when the caller asked with
  /// RunOptions::keep_rows; empty otherwise. A 3600 s run at 200 Hz is about 1 GB of rows.
  std::vector<Row> rows;
};

/// Called about once per wall-clock second with the simulated time reached.
using Progress = std::function<void(double t_s, double duration_s)>;
/// Called with each output row as the run produces it, in time order.
using RowSink = std::function<void(const Row&)>;

struct RunOptions {
  Progress progress;       ///< optional
  RowSink on_row;          ///< optional: streams the rows (wheelload-sim writes them to the CSVs)
  bool keep_rows = false;  ///< also keep every row in RunResult::rows (tests that compare rows)
  /// The truck plant's real axles, spring spacings, pitch inertias, fifth-wheel height and IMU
  /// positions from this description (plant::details_from); nullptr: the reference truck's.
  /// The run's `p` should be its `vehicle` (wheelload-sim --vehicle).
  const observer::VehicleDescription* plant_vehicle = nullptr;
};

/// Runs the scenario against the estimator. Throws scenario::ScenarioError or
/// road::ProfileError for bad inputs (before any row is produced), std::runtime_error when the
/// plant's state stops being finite, and whatever on_row throws (the run stops there).
RunResult run(const scenario::Scenario& s, const observer::VehicleParams& p, Estimator& estimator,
              const RunOptions& options = {});

/// The parameters of the simulated truck: `p` itself, or `p` off by the scenario's
/// vehicle.parameter_error_pct (scenario::VehicleMismatch), reproducibly from its seed. The
/// estimators keep `p`.
observer::VehicleParams plant_parameters(const scenario::Scenario& s, const observer::VehicleParams& p);

/// Writes timeseries.csv atomically (wheelload/common/atomic_file.hpp). Throws std::runtime_error.
void write_timeseries_csv(const std::string& path, const std::vector<Row>& rows);
/// timeseries.csv piece by piece, for a stream the caller makes atomic (AtomicOutputFile): the
/// header line, then one line per row (the same text write_timeseries_csv writes).
void write_timeseries_csv_header(std::ostream& out);
void write_timeseries_csv_row(std::ostream& out, const Row& r);
using common::write_file_atomically;

}  // namespace wheelload::harness
