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

#include "wheelload/app/ecu_app.hpp"
#include "wheelload/hal/can_bus.hpp"
#include "wheelload/observer/load_estimator.hpp"
#include "wheelload/observer/vehicle_params.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace wheelload::harness {

using Vec8 = Eigen::Matrix<double, 8, 1>;
using observer::WheelVector;

/// What the vehicle's sensors deliver at one sample instant.
struct SensorSample {
  double t_s = 0.0;
  Vec8 y = Vec8::Zero();                       ///< measured q = [q1..q6, z, theta] (m, m, rad)
  /// Semitrailer heave (m) and roll (rad), measured with the heave/roll sensor specification;
  /// only the remedy observer (observer.model = "10dof") uses them.
  double semitrailer_heave_m = 0.0;
  double semitrailer_roll_rad = 0.0;
  WheelVector<double> road_m = WheelVector<double>::Zero();  ///< road elevation under each wheel
  /// Road rate: a central difference over one observer period, which a previewed road allows
  /// (the profile ahead of each axle is known before the axle reaches it).
  WheelVector<double> road_rate_mps = WheelVector<double>::Zero();
  double lateral_accel_mps2 = 0.0;             ///< measured
  double speed_mps = 0.0;
  /// Road elevation at the preview sensor, kPreviewDistance_m ahead of the front axle.
  double preview_left_m = 0.0;
  double preview_right_m = 0.0;
  long long step = 0;                          ///< observer period index (t = step / rate)
};

/// Where the simulated road-profile sensor looks: ahead of the front axle (the firmware's
/// EcuConfig::preview_distance_m default).
inline constexpr double kPreviewDistance_m = 2.0;

/// What an estimator reports for one instant.
struct Estimate {
  bool fresh = true;   ///< a new estimate for this instant (a bus ECU reports only every output period)
  bool valid = true;   ///< loads are available (the firmware flags them when an input is missing)
  Vec8 q = Vec8::Zero();
  Vec8 qd = Vec8::Zero();
  observer::LoadEstimate<double> loads;
};

/// The thing under test. Each tick the harness asks for the estimate valid at the sample's
/// time (built from samples up to the previous tick: at most one period of latency), then
/// hands it the new sample.
class Estimator {
 public:
  virtual ~Estimator() = default;
  virtual std::string name() const = 0;
  /// Called once with the first sample, before any estimate is asked for.
  virtual void start(const SensorSample& first) = 0;
  virtual Estimate estimate(const SensorSample& now) = 0;
  virtual void update(const SensorSample& now, double dt_s) = 0;
  /// How many observer periods lie between two fresh estimates (a bus ECU reports every 10 ms).
  virtual int report_every_steps() const { return 1; }
};

/// The sliding-mode observer in this process, tuned by the rule of docs/model.md from the
/// scenario's sensor specification and started with its initial error: on the seed's 8-dof
/// model (observer.model = "8dof"), or on the 10-dof model with measured semitrailer heave
/// and roll (observer.model = "10dof", the remedy for the semitrailer's own roll).
std::unique_ptr<Estimator> make_observer_estimator(const scenario::Scenario& s, const observer::VehicleParams& p);

/// The firmware application (float, as on the Cortex-M4F) in this process behind the in-memory
/// CAN bus: the sensor frames go in, the load frames come out and are scored. What the demo runs.
/// With a `sensor_frame_sink`, every sensor frame sent also goes there, stamped with
/// kRecordEpochUs + the simulated time (record_bus.hpp; wheelload-sim --record).
std::unique_ptr<Estimator> make_inprocess_ecu_estimator(const scenario::Scenario& s, const observer::VehicleParams& p,
                                                        hal::CanBus* sensor_frame_sink = nullptr);

/// The firmware on the far end of `bus` (a wheelload-ecu on vcan0 or can0). The harness sends
/// each sample's frames and, on output periods, waits (up to timeout_s of wall time) for the
/// ECU's load frames, so the run is in lockstep with a sensor-synchronous ECU at any speed.
/// `sensor_frame_sink`: as for make_inprocess_ecu_estimator (only frames the bus accepted).
std::unique_ptr<Estimator> make_remote_ecu_estimator(const scenario::Scenario& s, hal::CanBus& bus, double timeout_s,
                                                     hal::CanBus* sensor_frame_sink = nullptr);

/// The ECU configuration the harness expects the firmware to run for scenario `s` (tick,
/// observer tuning from the sensor specification, start offsets from the initial errors).
app::EcuConfig ecu_config_for(const scenario::Scenario& s);

/// One row of timeseries.csv.
struct Row {
  bool est_valid;  ///< false: the estimator flagged its estimate (written as empty cells)
  double t_s, speed_mps, lateral_accel_mps2;
  WheelVector<double> road_m;
  Vec8 q_true, q_est, qd_true, qd_est, y_meas;
  WheelVector<double> wheel_disp_true_m, wheel_disp_est_m;
  WheelVector<double> load_true_N, load_est_N, load_direct_N;
  std::array<double, 3> axle_ltr_true, axle_ltr_est;
  double ltr_true, ltr_est;
  double semitrailer_heave_m, semitrailer_roll_rad;
};

/// Scores of one run (the keys of summary.json).
struct Summary {
  std::string scenario;
  std::string plant;
  std::string estimator;
  double duration_s = 0.0;
  double observer_rate_hz = 0.0;
  double plant_rate_hz = 0.0;
  double metrics_start_s = 0.0;
  std::array<double, 6> static_load_N{};
  std::array<double, 6> wheel_load_rms_error_N{};
  std::array<double, 6> wheel_load_rms_error_pct{};
  std::array<double, 6> wheel_load_max_abs_error_N{};
  std::array<double, 6> direct_load_rms_error_pct{};  ///< baseline: eq. (5) on the raw measured q
  std::array<double, 3> axle_ltr_rms_error{};
  double ltr_rms_error = 0.0;
  double ltr_max_abs_error = 0.0;
  double ltr_true_max_abs = 0.0;
  /// Settling time: from the first estimate to the first fresh estimate with every |x~1_i|
  /// inside its noise band (0 when the first estimate already is); empty if that never happens.
  /// How long the initial error takes to die out: the figure a reader means by "convergence".
  std::optional<double> settling_time_s;
  /// The strict criterion: from the first estimate to the output step after the last excursion
  /// of any |x~1_i| outside its band, i.e. the time from which the estimate stays inside until
  /// the end of the run; empty if it is outside at the end (or there was no estimate). One
  /// excursion late in a run (a bump, a lane change) moves it there.
  std::optional<double> stays_in_band_after_s;
  std::optional<double> first_estimate_s;  ///< when the estimator first gave valid loads; empty: never
  double estimate_availability = 1.0;  ///< share of scored instants with valid loads
  long long scored_samples = 0;        ///< instants that entered the error statistics
  Vec8 noise_band = Vec8::Zero();   ///< the band each |x~1_i| must stay under
  std::array<double, 8> state_rms_error{};  ///< x~1 RMS per coordinate after metrics_start_s
  std::array<double, 8> rate_rms_error{};   ///< x~2 RMS per coordinate after metrics_start_s
  /// Chattering: RMS per velocity coordinate of the high-frequency part of the estimated q',
  /// i.e. q'^(t) minus its centred moving average over 20 ms (2 k + 1 fresh estimates with
  /// k = round(10 ms / report period), at least 1), over the scored instants after
  /// metrics_start_s (the window restarts after a flagged estimate). Units of q' (m/s, rad/s).
  std::array<double, 8> chattering_rms{};
  /// The same measure on the true q' at the same instants: what the road itself puts into that
  /// band, the floor an estimate that tracks perfectly would show.
  std::array<double, 8> chattering_rms_true{};
  double wall_time_s = 0.0;
  long long observer_steps = 0;
};

/// The names of the wheels in the order of every per-wheel array (Summary, summary.json's
/// `wheel_names`, the 1..6 of timeseries.csv's columns): the seed's order.
inline constexpr std::array<const char*, 6> kWheelNames = {"front_left", "front_right", "rear_left",
                                                           "rear_right", "trailer_left", "trailer_right"};
/// The axles in the order of the per-axle arrays (summary.json's `axle_names`).
inline constexpr std::array<const char*, 3> kAxleNames = {"front", "rear", "trailer"};
/// The measured coordinates with their units, in the order of the 8-element state arrays
/// (state_rms_error, convergence_band; summary.json's `state_names`), as in timeseries.csv.
inline constexpr std::array<const char*, 8> kStateNames = {"q1_m", "q2_m", "q3_m", "q4_m",
                                                           "q5_m", "q6_m", "z_m",  "theta_rad"};
/// Their rates with units, in the order of the 8-element rate arrays (rate_rms_error,
/// chattering_rms, chattering_rms_true; summary.json's `rate_names`).
inline constexpr std::array<const char*, 8> kRateNames = {"q1d_mps", "q2d_mps", "q3d_mps", "q4d_mps",
                                                          "q5d_mps", "q6d_mps", "zd_mps",  "thetad_radps"};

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
};

/// Runs the scenario against the estimator. Throws scenario::ScenarioError or
/// road::ProfileError for bad inputs (before any row is produced), std::runtime_error when the
/// plant's state stops being finite, and whatever on_row throws (the run stops there).
RunResult run(const scenario::Scenario& s, const observer::VehicleParams& p, Estimator& estimator,
              const RunOptions& options = {});

/// The bands that define convergence: max(3 sigma_actual, quantum, floor) per coordinate,
/// floor 0.1 mm / 0.1 mrad so that a noise-free run has a meaningful band.
Vec8 convergence_band(const scenario::SensorSpec& sensors);
/// The observer's boundary layer (the nominal sensor's 3 sigma, at least its quantum): the
/// observer is designed for the datasheet, whatever the run's noise switch says.
Vec8 observer_boundary_layer(const scenario::SensorSpec& sensors);

/// Writes timeseries.csv / summary.json atomically: a temporary file in the same folder is
/// renamed over the target only once it is complete. Throws std::runtime_error on failure.
void write_timeseries_csv(const std::string& path, const std::vector<Row>& rows);
/// timeseries.csv piece by piece, for a stream the caller makes atomic (AtomicOutputFile): the
/// header line, then one line per row (the same text write_timeseries_csv writes).
void write_timeseries_csv_header(std::ostream& out);
void write_timeseries_csv_row(std::ostream& out, const Row& r);
void write_summary_json(const std::string& path, const Summary& s);
/// summary.json's text (docs/outputs.md). A statistic that was not measured (no scored
/// estimate, no estimate at all, never settled) is null, never a made-up number.
std::string summary_to_json(const Summary& s);

/// "FILE: FIELD: " for an error about scenario field `field` ("observer.bandwidth_hz") of `s`,
/// FILE being the file it was read from (Scenario::source) or "scenario 'NAME'" for a built-in.
std::string scenario_field_prefix(const scenario::Scenario& s, const std::string& field);
/// The message for a configuration the firmware refuses (app::config_problem() said `problem`)
/// when it was built from `s` by ecu_config_for(): names the scenario field that set the
/// firmware's field, where one did ("s.json: observer.bandwidth_hz: the firmware cannot run
/// with it: bandwidth_hz not in ...").
std::string config_problem_message(const scenario::Scenario& s, const std::string& problem);
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace wheelload::harness
