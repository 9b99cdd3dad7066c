#pragma once
/// Scenarios: what the simulated truck drives over, how, with which sensors and observer.
/// A scenario is built in (`default`) or read from a JSON file (comments allowed) whose fields
/// are documented in docs/scenarios.md. Every field has a default; unknown fields are errors
/// (a typo must not silently fall back to a default).
#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "wheelload/road/road_profile.hpp"

namespace wheelload::scenario {

/// A bad scenario file or option. what() is "SOURCE: a.b.c: what is wrong" (the file and the
/// full path of the field), or "SOURCE: what is wrong" about the file as a whole.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Speed over time: piecewise linear between points, held after the last one.
struct SpeedPoint {
  double t_s;
  double speed_mps;
};

/// The drive. Two families (docs/scenarios.md, "manoeuvre"):
/// - a_y-driven (straight, steady_turn, single_lane_change, double_lane_change): the lateral
///   acceleration is given (lateral_accel_mps2()); the harness derives the yaw rate and the
///   steering-wheel angle from it kinematically.
/// - steering-driven (steer_ramp, j_turn, fishhook, steer_lane_change): the steering-wheel angle
///   is given (steering_wheel_angle_rad()); the harness's yaw-plane model
///   (plant/yaw_plane.hpp) turns it into each body's lateral acceleration and yaw rate.
/// Angles are of the steering wheel, + = to the left (as J1939 VDC2 SteeringWheelAngle).
struct Manoeuvre {
  enum class Kind : std::uint8_t {
    kStraight,
    kSteadyTurn,
    kSingleLaneChange,
    kDoubleLaneChange,
    kSteerRamp,        ///< the steering wheel ramped at rate_radps to amplitude_rad, then held
    kJTurn,            ///< a steer step at rate_radps to amplitude_rad, then held
    kFishhook,         ///< to amplitude_rad, hold_s, at rate_radps to -counter_amplitude_rad, held
    kSteerLaneChange,  ///< amplitude_rad sin(2 pi t / period_s); with sines 2, gap_s, then mirrored
  };
  Kind kind = Kind::kStraight;
  double start_s = 0.0;
  double period_s = 3.0;    ///< lane change: one full sine period of lateral acceleration (or steering)
  double gap_s = 2.0;       ///< double lane change: straight running between the two changes
  double ramp_s = 2.0;      ///< steady turn: linear ramp to the steady value
  double peak_mps2 = 2.0;   ///< peak (lane change) or steady (turn) lateral acceleration, + = left
  // The steering-driven kinds' parameters (the a_y-driven ones ignore them).
  double amplitude_rad = 0.0;          ///< steering-wheel angle held (ramp, J-turn, fishhook) or the sine's peak
  double rate_radps = 0.0;             ///< steering-wheel rate of the ramps (> 0)
  double hold_s = 0.0;                 ///< fishhook: held at amplitude_rad before the counter-steer
  double counter_amplitude_rad = 0.0;  ///< fishhook: the counter-steer's magnitude (to the other side)
  int sines = 1;                       ///< steer_lane_change: 1 single, 2 double (sine, gap_s, mirrored sine)
};

/// Whether `m` is a steering-driven kind (its lateral acceleration comes from the yaw-plane model).
bool steering_driven(const Manoeuvre& m);

/// One measured channel: y = quantise(truth + bias + N(0, sigma^2)).
struct ChannelNoise {
  double sigma = 0.0;
  double quantum = 0.0;  ///< 0: no quantisation
  double bias = 0.0;
};

/// One channel of the truck's own sensors (harness/truck_sensors.hpp): internal samples every
/// 1 ms, truth(t_j - latency_s) + N(0, sigma^2) (sigma is the 1 kHz one); at each output instant
/// t_k at rate_hz the mean of the period's internal samples plus bias, quantised, held until the
/// next one. In the channel's unit (m, rad, rad/s, m/s^2, m/s).
struct TruckChannelSpec {
  double sigma = 0.0;
  double bias = 0.0;
  double quantum = 0.0;  ///< 0: no quantisation
  /// The output rate. Where the bus profile carries the channel (ride height, angular rate,
  /// specific force, road preview) and the scenario does not give it (rate_given false), the
  /// harness takes the profile's (harness::truck_sensors_for(), docs/sensors.md).
  double rate_hz = 100.0;
  double latency_s = 0.0;
  bool rate_given = false;  ///< rate_hz was set by the scenario (JSON sensors.truck.X.rate_hz)
};

/// The sensors a real truck has, at the positions of plant::SensorLayout (docs/sensors.md names
/// each default's source). Every sigma is multiplied by SensorSpec::noise_scale, and is 0 when
/// SensorSpec::noise_on is false; biases and quanta always apply.
struct TruckSensorSpec {
  /// Ride height at each wheel station's spring (Hall-effect angle sensor on a lever).
  TruckChannelSpec ride_height_m{3e-4, 0.0, 1e-4, 100.0, 0.010};
  /// Tractor (and semitrailer) IMU angular rates, roll, pitch and yaw (automotive MEMS gyro).
  TruckChannelSpec angular_rate_radps{1.75e-3, 0.0, 3.14159265358979 / 180.0 / 128.0, 100.0, 0.005};
  /// IMU specific force, x, y and z (automotive MEMS accelerometer).
  TruckChannelSpec specific_force_mps2{0.02, 0.0, 0.01, 100.0, 0.005};
  /// Slope sensor: tractor roll and pitch against gravity (inclinometer).
  TruckChannelSpec attitude_rad{8.7e-4, 0.0, 0.002 * 3.14159265358979 / 180.0, 100.0, 0.010};
  /// Steering-wheel angle sensor.
  TruckChannelSpec steering_wheel_angle_rad{1.75e-3, 0.0, 0.1 * 3.14159265358979 / 180.0, 100.0, 0.010};
  /// Wheel-based vehicle speed (ABS wheel-speed sensors through the brake controller).
  TruckChannelSpec wheel_speed_mps{0.03, 0.0, 1.0 / 256.0 / 3.6, 100.0, 0.020};
  /// Road-profile sensor ahead of the front axle, each wheel path.
  TruckChannelSpec road_preview_m{1e-3, 0.0, 1e-5, 1000.0, 0.001};
  bool semitrailer_imu = true;  ///< fit the optional semitrailer IMU (WL_SEMITRAILER_IMU)
  /// The semitrailer IMU's output rate (its noise and latency: angular_rate and specific_force);
  /// from the bus profile unless given (JSON sensors.truck.semitrailer_imu_rate_hz).
  double semitrailer_imu_rate_hz = 100.0;
  bool semitrailer_imu_rate_given = false;
};

/// The bus profiles a scenario may name (JSON bus.profile; protocol/bus_profiles.hpp holds
/// their periods): "j1939-500k" (the truck plant's default), "j1939-250k", "j1939-fd".
std::vector<std::string> bus_profile_names();

struct SensorSpec {
  double rate_hz = 1000.0;  ///< sample-and-hold rate of every sensor (<= observer rate)
  bool noise_on = true;
  double noise_scale = 1.0;  ///< multiplies every sigma (the accuracy matrix's "doubled")
  ChannelNoise deflection_m{3e-4, 5e-5, 0.0};
  ChannelNoise heave_m{5e-4, 5e-5, 0.0};
  ChannelNoise roll_rad{3e-4, 5e-5, 0.0};
  ChannelNoise lateral_accel_mps2{0.05, 1.0 / 2048.0, 0.0};
  TruckSensorSpec truck;  ///< the truck plant's sensor set (JSON: sensors.truck)
};

struct ObserverSpec {
  double rate_hz = 1000.0;
  double bandwidth_hz = 15.0;   ///< omega / 2 pi of the tuning rule (docs/model.md, "Gains")
  double damping = 1.0;         ///< zeta of the tuning rule
  std::string switching = "saturation";  ///< "saturation" (boundary layer) or "sign" (the seed's)
  /// "8dof": the seed's model and measurements; "10dof": adds the semitrailer's heave and roll,
  /// measured (the remedy for the semitrailer's own roll, docs/results.md).
  std::string model = "8dof";
  /// The firmware's estimator (EcuConfig::estimator) for the ECU estimators: "pitch-ekf",
  /// "pitch-smo", "seed-8dof", or "auto": pitch-ekf on the truck plant (whose sensor set it
  /// reads), seed-8dof on the legacy plants (which have no ride heights or IMU to read).
  std::string ecu_estimator = "auto";
  double initial_deflection_error_m = 0.010;
  double initial_heave_error_m = 0.010;
  double initial_roll_error_rad = 0.005;
};

struct RoadSpec {
  enum class Kind : std::uint8_t { kIso8608, kCsv, kFlat };
  Kind kind = Kind::kIso8608;
  road::Iso8608Class road_class = road::Iso8608Class::C;
  std::uint64_t seed = 1;
  /// The CSV road file. In a scenario file a relative `road.path` is relative to that file's
  /// folder (docs/scenarios.md); here it is that path joined to the folder as the file was named
  /// (so relative to the working directory when the file was named relatively).
  std::string csv_path;
  std::vector<road::RoadEvent> events;
  /// Constant road grade (+ = uphill) and cross-slope (+ = left side higher), in percent (rise
  /// per 100 m run). Only the truck plant feels them (the legacy plants have no gravity tilt).
  double grade_pct = 0.0;
  double cross_slope_pct = 0.0;
};

/// How far the simulated truck is from the vehicle description the estimators are given: each
/// physical parameter of the plant (masses, inertias, CG heights and positions, spring, damper,
/// tyre and fifth-wheel rates, the roll-axis height) scaled by its own factor drawn uniformly
/// from [1 - error, 1 + error] (seeded); the axle positions and tracks, which a tape measure
/// gives, stay exact. 0: the plant is the description.
struct VehicleMismatch {
  double parameter_error_pct = 0.0;
  std::uint64_t seed = 1;
};

/// The truck plant's semitrailer payload (JSON: plant.payload, or plant.payload_fraction). Each
/// field not given is the design payload's (the vehicle description's, observer::PayloadParams),
/// so nothing given is the design payload; harness::resolve_payload() fills them in and checks
/// them against the description (rated mass, the bed).
struct PayloadSpec {
  std::optional<double> mass_kg, cg_x_m, cg_y_m, cg_height_m, roll_inertia_kgm2, pitch_inertia_kgm2;
  /// Instead of a payload object: this share of the design payload (its mass and inertias
  /// scaled, its CG kept): 0 empty, 1 the design payload, up to max_payload_kg over it.
  std::optional<double> fraction;
  bool given() const {
    return mass_kg || cg_x_m || cg_y_m || cg_height_m || roll_inertia_kgm2 || pitch_inertia_kgm2 || fraction;
  }
};

/// Ride-height sensors of the truck plant: one per real axle and side (docs/sensors.md).
inline constexpr int kRideHeightSensorCount = 12;

struct Scenario {
  std::string name = "default";
  double duration_s = 30.0;
  /// "truck" (the reference plant: its own formulation with pitch, six real axles and a hinged
  /// fifth wheel, host_sim/plant/truck_plant.hpp), or the legacy variants built on the observer's
  /// model code: "10dof" (semitrailer with its own heave and roll) and "8dof" (the seed's model).
  std::string plant = "truck";
  /// The truck plant's payload (JSON: plant.payload / plant.payload_fraction, with "plant" an
  /// object whose "model" is the plant above); the legacy plants carry the design payload.
  PayloadSpec payload;
  /// Each ride-height sensor's error against its calibrated datum (m, + reads high; JSON:
  /// plant.ride_height_offset_error_m), added to its reading by harness::TruckSensorSuite.
  std::array<double, kRideHeightSensorCount> ride_height_offset_error_m{};
  double plant_rate_hz = 10000.0;
  /// The bus profile the truck's nodes and the ECU speak (JSON bus.profile): one of
  /// bus_profile_names() on the truck plant (default "j1939-500k"); empty on the legacy plants,
  /// which keep the seed's 1 kHz bench feed (WL_SUSPENSION_A/B and the road frame every sample).
  std::string bus_profile = "j1939-500k";
  std::uint64_t seed = 1;  ///< sensor noise
  std::vector<SpeedPoint> speed{{0.0, 80.0 / 3.6}};
  Manoeuvre manoeuvre{Manoeuvre::Kind::kDoubleLaneChange, 8.0, 3.0, 2.0, 2.0, 2.0};
  RoadSpec road;
  SensorSpec sensors;
  ObserverSpec observer;
  VehicleMismatch vehicle;
  /// Settings of the firmware's rollover monitor (JSON "rollover": {"<RolloverConfig field>":
  /// number, ...}), by name: the ECU estimators start from the firmware's defaults and
  /// set these (harness::ecu_config_for, which refuses a name the firmware does not have, and
  /// the firmware's config_problem() a value it cannot run with). Empty: the defaults.
  std::vector<std::pair<std::string, double>> rollover;
  double output_rate_hz = 200.0;   ///< rows of timeseries.csv per second
  double metrics_start_s = 0.5;    ///< error statistics start here (after the initial transient)
  /// Where it was read from (the file as named), empty for a built-in; for messages only, not
  /// part of the scenario (scenario_to_json leaves it out).
  std::string source;
  /// What the loader had to assume, for the tools to print as warnings (e.g. a road path that
  /// only resolves against the working directory, as scenario.json files written before the
  /// paths were relative to the file did).
  std::vector<std::string> load_warnings;
};

/// The built-in scenarios by name: "default" (ISO 8608 class C, 80 km/h, 30 s, double lane
/// change peaking at 2 m/s^2, sensor noise on, observer started 10 mm off).
std::vector<std::string> builtin_scenario_names();
/// Throws ScenarioError for an unknown name.
Scenario builtin_scenario(const std::string& name);

/// Reads a scenario file; fields not given keep the values of `default`. Throws ScenarioError
/// naming the file when it cannot be opened or is a folder, and naming the file and the field
/// for bad content. A relative road.path is resolved against the file's folder; if nothing is
/// there but the path names a file relative to the working directory, that one is used and a
/// load_warnings entry says so (scenario.json files written before the rule).
Scenario load_scenario_file(const std::string& path);
/// Parses scenario text; `source` names it in error messages, `base_dir` resolves CSV paths
/// (joined in front of a relative road.path; "" leaves it as written).
Scenario parse_scenario(const std::string& text, const std::string& source, const std::string& base_dir);
/// The resolved scenario as JSON text (written next to the results, for reproducibility): a
/// scenario file that gives the same run wherever it is run from. `written_to_dir` is the
/// folder the text is written into: the road CSV's path is written relative to it (as the
/// loader resolves it); without it, absolute.
std::string scenario_to_json(const Scenario& s, const std::string& written_to_dir = "");

/// Sets the bus profile (wheelload-sim --bus-profile): `name` one of bus_profile_names().
/// Throws ScenarioError naming `option` ("--bus-profile", "bus.profile") for an unknown name or
/// a legacy plant (which has no bus profile: the seed's 1 kHz bench feed).
void set_bus_profile(Scenario& s, const std::string& name, const std::string& option = "--bus-profile");

/// Distance travelled by the front axle (m) at time t under the speed profile, exact for the
/// piecewise-linear profile.
double distance_m(const std::vector<SpeedPoint>& speed, double t_s);
double speed_mps(const std::vector<SpeedPoint>& speed, double t_s);
/// Lateral acceleration (m/s^2) of an a_y-driven manoeuvre at time t; NaN for a steering-driven
/// one (the harness's yaw-plane model gives it).
double lateral_accel_mps2(const Manoeuvre& m, double t_s);
/// Steering-wheel angle (rad, + left) of a steering-driven manoeuvre at time t; 0 for an
/// a_y-driven one (the harness derives that one from the lateral acceleration).
double steering_wheel_angle_rad(const Manoeuvre& m, double t_s);

}  // namespace wheelload::scenario
