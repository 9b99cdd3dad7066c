#pragma once
/// The firmware application's configuration (EcuConfig: loop, inputs, timeouts, observer
/// tuning) and its validation (config_problem). A port fills an EcuConfig, checks it with
/// config_problem() and hands it to EcuApp, which keeps its own copy.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "wheelload/app/rollover_monitor.hpp"
#include "wheelload/observer/sliding_mode_observer.hpp"
#include "wheelload/protocol/bus_profiles.hpp"
#include "wheelload/protocol/protocol_table.hpp"

namespace wheelload::app {

enum class RoadMode : std::uint8_t {
  kPreview,   ///< WL_ROAD_PREVIEW: elevation ahead of the front axle, delayed to each axle by distance
  kPerWheel,  ///< WL_ROAD_WHEEL_A/B: the road under each wheel (a bench with a known road)
};

/// Which estimator the application runs (docs/model.md section 14, docs/firmware.md).
enum class EstimatorKind : std::uint8_t {
  kPitchKalman,       ///< default: the steady-state EKF on the model with pitch, the truck's sensors
  kPitchSlidingMode,  ///< the seed's sliding-mode correction on the same model and sensors
  kSeed8Dof,          ///< the seed's observer and model (WL_SUSPENSION_A/B with a measured heave)
};

struct EcuConfig {
  EstimatorKind estimator = EstimatorKind::kPitchKalman;
  std::uint32_t tick_us = 1000;              ///< observer period
  std::uint16_t max_frames_per_receive = 48;
  bool sync_to_sensor = false;
  RoadMode road_mode = RoadMode::kPreview;
  float preview_distance_m = 2.0f;           ///< profile sensor ahead of the front axle
  std::uint32_t deflection_timeout_us = 20000;
  std::uint32_t road_timeout_us = 30000;       ///< 3 road periods of j1939-500k (apply_input_periods)
  std::uint32_t lateral_timeout_us = 50000;
  std::uint32_t speed_timeout_us = 300000;
  /// A measured coordinate (a deflection, the heave or the roll) that has not changed by one bit
  /// for this long while the truck moves at stuck_min_speed_mps or more is taken for a frozen
  /// sensor: the loads are flagged and DeflectionPlausible = 0. A moving truck's real sensor
  /// changes within milliseconds (docs/robustness.md). 0 switches the check off, for a bench or
  /// a simulation with ideal, noiseless sensors on a flat road, which look frozen.
  std::uint32_t stuck_timeout_us = 100000;
  float stuck_min_speed_mps = 5.0f;
  /// Least time between two status frames: a change of an input or validity flag sends one at
  /// once (not at the next 100 ms period), but never more often than this.
  std::uint32_t status_min_gap_us = 10000;
  std::uint8_t own_source = protocol::kSaWheelload;
  /// The bus profile (protocol/bus_profiles.hpp, issue 16): the output periods come from it
  /// (OutputEncoder: each message at the profile's period, 0 = only on request), and with it
  /// the frame set (j1939-fd: WL_OUTPUT_FD instead of WL_LOADS_A/B, WL_LTR, WL_LOAD_SIGMA).
  protocol::BusProfileId bus_profile = protocol::kDefaultBusProfile;
  /// Send the diagnostics (WL_RATES_A/B, WL_STATE_A/B) with the load frames, at their period,
  /// instead of on request only: for a bench or a simulation that scores the estimated state
  /// (the harness sets it), never on a truck's bus, whose budget (the profile) leaves them out.
  bool periodic_diagnostics = false;
  /// WL_SENSOR_FD (the j1939-fd profile): the ride heights and the tractor IMU are handed to the
  /// estimator as the mean of this many frames (10: 100 Hz corrections from a 1 kHz stream; the
  /// per-sample sigmas are then the 1 kHz ones over sqrt(10)); the road takes every frame.
  std::uint8_t fd_average_samples = 10;
  /// Source addresses accepted for each input message (up to 4; default: the table's).
  std::uint8_t allowed_sources[protocol::kMessageCount][4] = {};
  std::uint8_t allowed_count[protocol::kMessageCount] = {};
  // Observer tuning (docs/model.md, "Gains"): bandwidth, damping, the sensors' noise bands.
  float bandwidth_hz = 15.0f;
  float damping = 1.0f;
  observer::SwitchFunction switching = observer::SwitchFunction::kSaturation;
  float deflection_band_m = 9e-4f;
  float heave_band_m = 1.5e-3f;
  float roll_band_rad = 9e-4f;
  /// ObserverConverged (docs/firmware.md): set once, after a (re)start, every innovation's
  /// running RMS (observer/convergence_monitor.hpp) has been inside its band this many steps in
  /// a row; cleared by a restart or when some innovation's RMS has stayed above
  /// converged_lost_band_factor bands for converged_lost_steps steps in a row.
  std::uint16_t converged_dwell_steps = 50;
  float converged_lost_band_factor = 3.0f;
  std::uint16_t converged_lost_steps = 200;
  /// Offsets added to the first measurement when the observer (re)starts: a test hook to start it
  /// from a wrong state, as the accuracy scenarios do. 0 on a vehicle.
  float start_offset_deflection_m = 0.0f;
  float start_offset_heave_m = 0.0f;
  float start_offset_roll_rad = 0.0f;

  // ---- the pitch estimators (estimator kPitchKalman / kPitchSlidingMode)
  /// The truck sensor frames: a group (the three ride-height frames; ARI; ACCS; the semitrailer
  /// IMU) older than its timeout stops the estimate like a missing deflection. At least one
  /// period plus the latency (apply_bus_profile(): 3 periods + the latency, at least 50 ms).
  std::uint32_t ride_height_timeout_us = 50000;
  std::uint32_t imu_timeout_us = 69500;  ///< ARI, ACCS and the semitrailer IMU (3 x 20 ms + latency)
  bool semitrailer_imu = true;  ///< the optional semitrailer IMU is fitted and required
  /// How old a reading is when its frame arrives (the sensor's filter and message delay): a
  /// sample's instant is its frame's receive time minus this (docs/model.md "Multi-rate,
  /// time-stamped corrections"). At most 16 ticks.
  /// Defaults: the reference sensor set (docs/sensors.md) at j1939-500k: its own latency plus
  /// the half period of the boxcar over its 1 kHz internal samples.
  std::uint32_t ride_height_latency_us = 14500;
  std::uint32_t imu_latency_us = 9500;  ///< ARI, ACCS and the semitrailer IMU
  /// How old the road preview's reading is when its frame arrives: the sample is put into the
  /// delay line where the preview point was at its instant (receive time minus this), not where
  /// it is at the step, so a slower or filtered profile sensor does not shift the road along the
  /// path by speed x age (22 cm at 80 km/h for a 10 ms age). At most 100 ms.
  std::uint32_t road_latency_us = 5500;
  /// The period each sensor group sends at (whole multiples of tick_us, 1..200 ticks, their
  /// least common multiple at most 1000 ticks): the filter's gains are designed for this
  /// schedule; a sample at another instant is still used at its own time. Defaults: the
  /// j1939-500k bus profile (apply_bus_profile() sets them from a profile).
  std::uint32_t ride_height_period_us = 10000;   ///< WL_RIDE_HEIGHT_A/B/C (one sample)
  std::uint32_t tractor_rate_period_us = 10000;  ///< ARI
  std::uint32_t tractor_accel_period_us = 20000; ///< ACCS
  std::uint32_t trailer_imu_period_us = 20000;   ///< WL_SEMITRAILER_IMU
  std::uint32_t road_period_us = 10000;          ///< WL_ROAD_PREVIEW (or WL_ROAD_WHEEL_B)
  /// The sensors' one-sigma noise the filter is designed for, per sample at the group's period
  /// (docs/sensors.md: an averaging sensor at a lower rate has a smaller per-sample sigma).
  /// Defaults: the reference sensors' 1 kHz sigmas (0.3 mm, 1.75 mrad/s, 0.02 m/s^2) averaged
  /// over their j1939-500k periods (ride heights and gyros 10 ms, accelerometers 20 ms: / sqrt(n)).
  float ride_height_sigma_m = 9.48683301e-05f;
  float gyro_sigma_radps = 0.000553398568f;
  float accel_sigma_mps2 = 0.00447213603f;
  /// Process noise: white acceleration densities on body heave, body angles, wheel stations.
  float body_heave_psd = 1e-3f;
  float body_angle_psd = 1e-4f;
  float wheel_psd = 0.1f;
  /// Integrity (observer/integrity_monitor.hpp): LoadsValid needs the windowed mean of the
  /// whitened innovations squared below integrity_limit (1 while the model holds).
  std::uint16_t integrity_window = 20;          ///< ride-height periods (0.2 s at 100 Hz)
  float integrity_limit = 25.0f;
  std::uint16_t integrity_lost_corrections = 10;
  /// The one-sigma load band adds to the filter's own covariance what it cannot know: the
  /// declared uncertainty of the static loads (the vehicle description) and of the dynamic part.
  float load_sigma_static_fraction = 0.015f;
  float load_sigma_dynamic_fraction = 0.2f;
  /// The payload (issue 15, app/payload_monitor.hpp): estimated from the ride heights' static
  /// part (false: the description's design payload is assumed, as before issue 15), the payload
  /// states' random-walk densities, and when its estimate counts as settled.
  bool estimate_payload = true;
  float payload_force_psd = 1e6f;    ///< N^2/s on the extra weight
  float payload_moment_psd = 1e7f;   ///< (N m)^2/s on its roll and pitch moments
  std::uint32_t payload_learn_us = 300000;   ///< settled: moved less than payload_settle_kg over this
  float payload_settle_kg = 500.0f;
  float payload_jump_kg = 2000.0f;   ///< at standstill a static fit this far off is a trailer change
  float standstill_speed_mps = 0.5f;
  float weights_window_s = 60.0f;    ///< VW/CVW: mean of the static weights over up to this
  /// A three-axle group's middle ride height off the line through its outer two by more than
  /// this (1 s mean) is a sensor off its calibration: DeflectionPlausible = 0, loads flagged.
  float ride_height_line_limit_m = 0.004f;
  /// The rollover monitor (issue 17, app/rollover_monitor.hpp; docs/rollover.md "Thresholds and defaults").
  RolloverConfig rollover{};
};

/// The configuration with every input accepting its table default source address.
inline EcuConfig default_ecu_config() {
  EcuConfig c;
  for (int m = 0; m < protocol::kMessageCount; ++m) {
    c.allowed_sources[m][0] = protocol::kMessages[m].default_source;
    c.allowed_count[m] = 1;
  }
  return c;
}

/// The least common multiple of the sensor groups' periods in ticks (the schedule the gains are
/// designed over; the semitrailer IMU's only when fitted); 0 when a period is not a whole
/// multiple of tick_us.
inline std::uint32_t sensor_hyperperiod_ticks(const EcuConfig& c) {
  const std::uint32_t periods[4] = {c.ride_height_period_us, c.tractor_rate_period_us, c.tractor_accel_period_us,
                                    c.semitrailer_imu ? c.trailer_imu_period_us : c.ride_height_period_us};
  std::uint64_t h = 1;
  for (std::uint32_t p_us : periods) {
    if (c.tick_us == 0 || p_us < c.tick_us || p_us % c.tick_us != 0) return 0;
    std::uint64_t a = h, b = p_us / c.tick_us;
    while (b != 0) {
      const std::uint64_t r = a % b;
      a = b;
      b = r;
    }
    h = h / a * (p_us / c.tick_us);
    if (h > 0xFFFFFFFFu) return 0xFFFFFFFFu;
  }
  return static_cast<std::uint32_t>(h);
}

/// The longest sensor schedule accepted (ticks): the pitch estimator's design iterates over it
/// at start-up (observer::PitchEstimator::kMaxHyperperiodTicks).
inline constexpr std::uint32_t kMaxSensorHyperperiodTicks = 1000;

/// What is wrong with the sensor groups' and the road's periods; nullptr when they are usable.
inline const char* sensor_period_problem(const EcuConfig& c) {
  const struct {
    std::uint32_t period_us;
    const char* problem;
  } fields[5] = {
      {c.ride_height_period_us, "ride_height_period_us not a whole multiple (1..200) of tick_us"},
      {c.tractor_rate_period_us, "tractor_rate_period_us not a whole multiple (1..200) of tick_us"},
      {c.tractor_accel_period_us, "tractor_accel_period_us not a whole multiple (1..200) of tick_us"},
      {c.trailer_imu_period_us, "trailer_imu_period_us not a whole multiple (1..200) of tick_us"},
      {c.road_period_us, "road_period_us not a whole multiple (1..200) of tick_us"},
  };
  for (const auto& f : fields) {
    if (f.period_us < c.tick_us || f.period_us % c.tick_us != 0 || f.period_us / c.tick_us > 200) return f.problem;
  }
  if (sensor_hyperperiod_ticks(c) > kMaxSensorHyperperiodTicks)
    return "the sensor periods' least common multiple is above 1000 ticks (ride_height_period_us, tractor_rate_period_us, "
           "tractor_accel_period_us, trailer_imu_period_us: choose periods with a common schedule)";
  return nullptr;
}

/// What is wrong with a configuration, naming the field; nullptr when it is usable. A port
/// checks it before it starts (the Linux tools refuse to run with the message); EcuApp given a
/// bad one runs on the defaults with its loads never valid (config_error() says why), so a bad
/// calibration can neither crash the firmware nor put numbers on the bus.
inline const char* config_problem(const EcuConfig& c) {
  const auto finite = [](float v) { return std::isfinite(v); };
  if (c.tick_us < 50 || c.tick_us > 100000) return "tick_us outside 50..100000 (a 10 kHz to 10 Hz observer)";
  if (c.max_frames_per_receive == 0) return "max_frames_per_receive is 0: no frame would ever be read";
  if (static_cast<int>(c.bus_profile) >= protocol::kBusProfileCount) return "bus_profile not one of j1939-500k, j1939-250k, j1939-fd";
  if (c.deflection_timeout_us < c.tick_us) return "deflection_timeout_us shorter than one tick";
  if (c.road_timeout_us < c.tick_us) return "road_timeout_us shorter than one tick";
  if (c.lateral_timeout_us < c.tick_us) return "lateral_timeout_us shorter than one tick";
  if (c.speed_timeout_us < c.tick_us) return "speed_timeout_us shorter than one tick";
  for (int m = 0; m < protocol::kMessageCount; ++m) {
    if (c.allowed_count[m] > 4) return "allowed_count above 4 for some message";
  }
  // The observer's error in its linear boundary layer, stepped as the observer steps (x2 first,
  // then x1 with the new x2), has the step matrix's determinant 1 - 2 z w dt and trace
  // 2 - (w dt)^2 - 2 z w dt: stable while 2 z w dt < 2 and (w dt)^2 < 4 - 4 z w dt. Asking
  // w dt <= 1 and 2 z w dt <= 1 keeps it well inside, and the determinant >= 0: no mode that
  // flips its sign every step (ringing at half the step rate).
  const float w_dt = 6.2831853f * c.bandwidth_hz * static_cast<float>(c.tick_us) * 1e-6f;
  if (!finite(c.bandwidth_hz) || c.bandwidth_hz <= 0.0f || w_dt > 1.0f) return "bandwidth_hz not in (0, rate / (2 pi)]";
  if (!finite(c.damping) || c.damping <= 0.0f || c.damping > 10.0f) return "damping not in (0, 10]";
  if (2.0f * c.damping * w_dt > 1.0f) return "damping x bandwidth too high for the rate (2 zeta omega dt > 1)";
  if (!finite(c.deflection_band_m) || c.deflection_band_m <= 0.0f) return "deflection_band_m not positive";
  if (!finite(c.heave_band_m) || c.heave_band_m <= 0.0f) return "heave_band_m not positive";
  if (!finite(c.roll_band_rad) || c.roll_band_rad <= 0.0f) return "roll_band_rad not positive";
  // The road seen at the preview point must still be in the delay line when the last axle
  // (7.6 m behind the front one on the reference truck) gets there: 20 m of ring in all.
  if (!finite(c.preview_distance_m) || c.preview_distance_m < 0.0f || c.preview_distance_m > 10.0f)
    return "preview_distance_m not in [0, 10]";
  if (!finite(c.stuck_min_speed_mps) || c.stuck_min_speed_mps < 0.0f) return "stuck_min_speed_mps negative or not finite";
  if (c.converged_dwell_steps == 0) return "converged_dwell_steps is 0: the flag would say converged before any step";
  if (c.converged_lost_steps == 0) return "converged_lost_steps is 0";
  if (!finite(c.converged_lost_band_factor) || c.converged_lost_band_factor < 1.0f || c.converged_lost_band_factor > 100.0f)
    return "converged_lost_band_factor not in [1, 100]";
  if (!finite(c.start_offset_deflection_m) || !finite(c.start_offset_heave_m) || !finite(c.start_offset_roll_rad))
    return "a start_offset is not finite";
  if (c.estimator != EstimatorKind::kPitchKalman && c.estimator != EstimatorKind::kPitchSlidingMode &&
      c.estimator != EstimatorKind::kSeed8Dof)
    return "estimator not one of pitch-ekf, pitch-smo, seed-8dof";
  if (c.ride_height_timeout_us < c.tick_us || c.imu_timeout_us < c.tick_us) return "a truck sensor timeout shorter than one tick";
  if (const char* why = sensor_period_problem(c)) return why;
  if (c.road_latency_us > 100000u) return "road_latency_us above 100 ms";
  if (c.ride_height_latency_us > 16 * c.tick_us || c.imu_latency_us > 16 * c.tick_us)
    return "a sensor latency above 16 ticks (the estimator's measurement history)";
  if (c.ride_height_timeout_us < c.ride_height_period_us + c.ride_height_latency_us)
    return "ride_height_timeout_us shorter than ride_height_period_us + ride_height_latency_us (it would time out between samples)";
  if (c.imu_timeout_us < std::max({c.tractor_rate_period_us, c.tractor_accel_period_us,
                                   c.semitrailer_imu ? c.trailer_imu_period_us : 0u}) + c.imu_latency_us)
    return "imu_timeout_us shorter than an IMU period + imu_latency_us (it would time out between samples)";
  if (c.road_timeout_us < c.road_period_us) return "road_timeout_us shorter than road_period_us (it would time out between samples)";
  if (!finite(c.ride_height_sigma_m) || c.ride_height_sigma_m <= 0.0f || !finite(c.gyro_sigma_radps) ||
      c.gyro_sigma_radps <= 0.0f || !finite(c.accel_sigma_mps2) || c.accel_sigma_mps2 <= 0.0f)
    return "a sensor sigma not positive";
  if (!finite(c.payload_force_psd) || c.payload_force_psd <= 0.0f || !finite(c.payload_moment_psd) ||
      c.payload_moment_psd <= 0.0f)
    return "a payload psd not positive";
  if (c.payload_learn_us < c.ride_height_period_us || c.payload_learn_us > 60000000u)
    return "payload_learn_us not in one ride-height period..60 s";
  if (!finite(c.payload_settle_kg) || c.payload_settle_kg <= 0.0f) return "payload_settle_kg not positive";
  if (!finite(c.payload_jump_kg) || c.payload_jump_kg <= 0.0f) return "payload_jump_kg not positive";
  if (!finite(c.standstill_speed_mps) || c.standstill_speed_mps < 0.0f || c.standstill_speed_mps > 5.0f)
    return "standstill_speed_mps not in 0..5";
  if (!finite(c.ride_height_line_limit_m) || c.ride_height_line_limit_m <= 0.0f) return "ride_height_line_limit_m not positive";
  if (!finite(c.weights_window_s) || c.weights_window_s < 1.0f || c.weights_window_s > 600.0f) return "weights_window_s not in 1..600";
  if (!finite(c.body_heave_psd) || c.body_heave_psd <= 0.0f || !finite(c.body_angle_psd) || c.body_angle_psd <= 0.0f ||
      !finite(c.wheel_psd) || c.wheel_psd <= 0.0f)
    return "a process noise density not positive";
  if (c.integrity_window == 0 || c.integrity_lost_corrections == 0) return "integrity_window or integrity_lost_corrections is 0";
  if (!finite(c.integrity_limit) || c.integrity_limit <= 1.0f || c.integrity_limit > 1000.0f)
    return "integrity_limit not in (1, 1000]";
  if (!finite(c.load_sigma_static_fraction) || c.load_sigma_static_fraction < 0.0f || c.load_sigma_static_fraction > 1.0f ||
      !finite(c.load_sigma_dynamic_fraction) || c.load_sigma_dynamic_fraction < 0.0f || c.load_sigma_dynamic_fraction > 1.0f)
    return "a load_sigma fraction not in [0, 1]";
  if (const char* why = rollover_config_problem(c.rollover)) return why;
  return nullptr;
}

/// Sets the sensor groups' periods and the input timeouts from the periods the truck's nodes send
/// at: `period_ms[m]` for each input message m (a bus profile's table; 0: the message is not sent
/// on its own, its signals come in the FD sensor frame every `fd_sample_period_ms`). Timeouts:
/// a sensor group 3 periods plus its latency (at least 50 ms, the classic default), the road 3
/// periods (at least 20 ms). The noise sigmas stay: they are per sample at the group's rate and
/// the user's to set (docs/sensors.md). config_problem() judges the result.
inline void apply_input_periods(EcuConfig& c, const std::uint16_t (&period_ms)[protocol::kMessageCount],
                                std::uint16_t fd_sample_period_ms) {
  // A sensor group carried in the FD frame is corrected with the mean of fd_average_samples
  // frames (input_decoder.hpp): its period is theirs together; the road takes each frame.
  // std::uint32_t is unsigned long on arm-none-eabi: the return type is spelled out.
  const auto period_us = [&](protocol::MessageId id) -> std::uint32_t {
    if (period_ms[id] != 0) return period_ms[id] * 1000u;
    const std::uint32_t n = id == protocol::kMsgRoadPreview || c.fd_average_samples == 0 ? 1u : c.fd_average_samples;
    return fd_sample_period_ms * 1000u * n;
  };
  const auto at_least = [](std::uint32_t v, std::uint32_t floor) { return v > floor ? v : floor; };
  c.ride_height_period_us = period_us(protocol::kMsgRideHeightA);
  c.tractor_rate_period_us = period_us(protocol::kMsgAri);
  c.tractor_accel_period_us = period_us(protocol::kMsgAccs);
  c.trailer_imu_period_us = period_us(protocol::kMsgSemitrailerImu);
  c.road_period_us = period_us(protocol::kMsgRoadPreview);
  c.ride_height_timeout_us = at_least(3u * c.ride_height_period_us + c.ride_height_latency_us, 50000u);
  std::uint32_t imu = c.tractor_rate_period_us > c.tractor_accel_period_us ? c.tractor_rate_period_us : c.tractor_accel_period_us;
  if (c.semitrailer_imu && c.trailer_imu_period_us > imu) imu = c.trailer_imu_period_us;
  c.imu_timeout_us = at_least(3u * imu + c.imu_latency_us, 50000u);
  // A lost frame or two is no silence (at 100 Hz two in a row come some 3 times in 300 frames at
  // 10 % loss): the delay line interpolates over them (0.66 m at 80 km/h at most). A longer
  // hole is a timeout: interpolated over 0.9 m, the road under the axles gave valid loads 49 %
  // off when it got there (BusFaults, a 40 ms burst), so the estimator restarts instead.
  c.road_timeout_us = at_least(3u * c.road_period_us, 20000u);
}

/// The ticks one count of the SampleCounter stands for: the counter counts the frames of the
/// road message that carries it (WL_ROAD_PREVIEW, WL_ROAD_WHEEL_B or WL_SENSOR_FD), one per
/// road_period_us (docs/firmware.md "SampleCounter"); at least one.
inline std::uint32_t sample_counter_ticks(const EcuConfig& c) {
  if (c.tick_us == 0) return 1;
  const std::uint32_t t = (c.road_period_us + c.tick_us / 2) / c.tick_us;
  return t == 0 ? 1u : t;
}

/// The bus profile `id` (protocol/bus_profiles.hpp): the output periods (EcuConfig::bus_profile)
/// and the sensor periods and input timeouts from its input periods (apply_input_periods()).
inline void apply_bus_profile(EcuConfig& c, protocol::BusProfileId id) {
  c.bus_profile = id;
  const protocol::BusProfile& profile = protocol::bus_profile(id);
  apply_input_periods(c, profile.period_ms, profile.period_ms[protocol::kMsgSensorFd]);
}

/// The defaults, with the own address and road mode of `c` (both always usable): what EcuApp
/// runs on when config_problem(c) refuses `c`.
inline EcuConfig fallback_config(const EcuConfig& c) {
  EcuConfig d = default_ecu_config();
  d.own_source = c.own_source;
  d.road_mode = c.road_mode;
  d.estimator = c.estimator == EstimatorKind::kSeed8Dof ? EstimatorKind::kSeed8Dof : EstimatorKind::kPitchKalman;
  return d;
}

}  // namespace wheelload::app
