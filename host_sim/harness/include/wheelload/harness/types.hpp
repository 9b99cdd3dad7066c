#pragma once
/// The harness's shared types, light enough for every part to include: what the sensors deliver
/// (SensorSample), what an estimator answers (Estimate, Estimator), one row of timeseries.csv
/// (Row) and the scores of a run (Summary, the keys of summary.json). No plant, no scenario, no
/// firmware application here: the scoring library (wheelload_scoring) needs only these.
#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "wheelload/harness/truck_readings.hpp"
#include "wheelload/observer/load_estimator.hpp"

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
  /// The road under each lumped wheel station as the mean over its group's real axles, and its
  /// rate (the truck plant's road; the in-process pitch estimators take it).
  WheelVector<double> group_road_m = WheelVector<double>::Zero();
  WheelVector<double> group_road_rate_mps = WheelVector<double>::Zero();
  /// Per lumped group: sum over its real axles and both sides of the axle's offset from the
  /// group centre times the road under it (m^2), and its rate (observer::AxleGroupRoad).
  std::array<double, observer::kAxleCount> group_road_moment_m2{}, group_road_moment_rate_m2ps{};
  double speed_mps = 0.0;
  /// Road elevation at the preview sensor, kPreviewDistance_m ahead of the front axle.
  double preview_left_m = 0.0;
  double preview_right_m = 0.0;
  long long step = 0;                          ///< observer period index (t = step / rate)
  /// The truck plant's own sensor set (harness/truck_sensors.hpp), when has_truck: the nodes
  /// then also send its frames (sensor_nodes.hpp).
  TruckReadings truck;
  bool has_truck = false;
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
  /// The static weight of each real axle the ECU last sent in VW (kg; NaN: not available, or none).
  std::array<double, 6> axle_weight_kg{{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()}};
  /// WL_ROLLOVER (issue 17; a bus ECU's last frame): the predicted LTR (NaN: not available), the
  /// time to rollover (NaN: none within the horizon, or n/a), the warning level (-1: n/a), the
  /// recommended speed (NaN: n/a), the baseline's trigger (-1: n/a).
  double ltr_predicted = std::numeric_limits<double>::quiet_NaN();
  double time_to_rollover_s = std::numeric_limits<double>::quiet_NaN();
  int warning_level = -1;
  double recommended_speed_mps = std::numeric_limits<double>::quiet_NaN();
  int baseline_triggered = -1;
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

/// A body rolled this far (20 degrees) has rolled over: past every roll the suspension stops (a
/// loaded semitrailer lifts its wheels at 4-7 degrees), the harness ends the run there.
inline constexpr double kRolledOverRoll_rad = 20.0 * 3.14159265358979323846 / 180.0;

/// A tyre off the road this long (50 ms) is a wheel lift, Summary::first_sustained_wheel_lift_s:
/// on a rough road a single tyre of a tri-axle group hops off for an instant far below the
/// rollover threshold (first_wheel_lift_s counts that instantaneous one).
inline constexpr double kSustainedLift_s = 0.05;

/// One change of the ECU's WL_ROLLOVER warning level or baseline trigger as the harness received
/// it (Summary::rollover_events).
struct RolloverEvent {
  double t_s;              ///< the observer step at which the changed value first reached the harness
  int warning_level;       ///< Estimate::warning_level (-1: not available)
  int baseline_triggered;  ///< Estimate::baseline_triggered (-1: not available)
};
/// At most this many RolloverEvents are kept in a Summary (the rest are counted).
inline constexpr std::size_t kMaxRolloverEvents = 4096;

/// One row of timeseries.csv.
struct Row {
  bool est_valid;  ///< false: the estimator flagged its estimate (written as empty cells)
  double t_s, speed_mps, lateral_accel_mps2;
  WheelVector<double> road_m;
  Vec8 q_true, q_est, qd_true, qd_est, y_meas;
  WheelVector<double> wheel_disp_true_m, wheel_disp_est_m;
  WheelVector<double> load_true_N;
  /// The truck plant's tyre load at each real axle's side (plant::station order: axle by axle,
  /// left before right; 0 = lifted); NaN on the legacy plants, which have no real axles.
  std::array<double, 12> station_load_true_N;
  /// The semitrailer's true lateral acceleration (m/s^2, + left): the yaw-plane model's on a
  /// steering-driven drive, the tractor's (lateral_accel_mps2) on an a_y-driven one.
  double semitrailer_lateral_accel_mps2;
  WheelVector<double> load_est_N, load_direct_N;
  WheelVector<double> load_sigma_N;  ///< the estimate's one-sigma load band per wheel (0: none reported)
  std::array<double, 3> axle_ltr_true, axle_ltr_est;
  double ltr_true, ltr_est;
  double semitrailer_heave_m, semitrailer_roll_rad;
  std::array<double, 6> axle_weight_kg;  ///< Estimate::axle_weight_kg (not written to the CSV)
  // Estimate's WL_ROLLOVER fields (issue 17; not written to the CSV).
  double ltr_predicted = std::numeric_limits<double>::quiet_NaN();
  double time_to_rollover_s = std::numeric_limits<double>::quiet_NaN();
  int warning_level = -1;
  double recommended_speed_mps = std::numeric_limits<double>::quiet_NaN();
  int baseline_triggered = -1;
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
  /// The reported one-sigma load bands (Estimate::loads.load_sigma_N), per wheel, over the
  /// scored instants at which that wheel's band was reported (sigma > 0): the share of them at
  /// which |load_est - load_true| <= 2 sigma, and the mean sigma in % of the static load. Empty
  /// for a wheel without any such instant (an estimator that reports no band).
  std::array<std::optional<double>, 6> load_sigma_coverage{};
  std::array<std::optional<double>, 6> load_sigma_mean_pct{};
  std::optional<double> load_sigma_coverage_min;  ///< the worst wheel's coverage; empty: none had a band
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
  /// The first observer instant at which any real axle side's tyre load is 0 (lifted), on the
  /// truck plant; empty if none did (and always on the legacy plants).
  std::optional<double> first_wheel_lift_s;
  /// The first observer instant from which, for kSustainedLift_s or longer, some real axle
  /// side's tyre load stayed 0 (any side, not necessarily the same one), on the truck plant; empty
  /// if that never happened. Measured at every observer step, not at the rows' output period.
  std::optional<double> first_sustained_wheel_lift_s;
  /// Every change of the estimator's warning level or baseline trigger (an ECU's WL_ROLLOVER),
  /// at the observer step it reached the harness, not only at the fresh load reports the rows
  /// are written at (a level change goes out at once, between two load bursts). Empty for an
  /// estimator without a rollover monitor. At most kMaxRolloverEvents; the rest are counted in
  /// rollover_events_dropped.
  std::vector<RolloverEvent> rollover_events;
  long long rollover_events_dropped = 0;
  /// When either body's roll passed kRolledOverRoll_rad: the run ended there with the rows so
  /// far (duration_s is then the time reached); empty if it did not.
  std::optional<double> rolled_over_at_s;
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

/// Records each change of an estimator's warning level or baseline trigger into a Summary's
/// rollover_events (harness::run and wheelload-replay, which must agree: replay_reproduces-sim).
class RolloverEventLog {
 public:
  /// The values received at `t_s`; a change from the last ones is an event.
  void note(Summary& sum, double t_s, int warning_level, int baseline_triggered) {
    if (warning_level == level_ && baseline_triggered == baseline_) return;
    level_ = warning_level;
    baseline_ = baseline_triggered;
    if (sum.rollover_events.size() < kMaxRolloverEvents) sum.rollover_events.push_back({t_s, level_, baseline_});
    else ++sum.rollover_events_dropped;
  }

 private:
  int level_ = -1, baseline_ = -1;  // as last received; -1 (not available) before the first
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

}  // namespace wheelload::harness
