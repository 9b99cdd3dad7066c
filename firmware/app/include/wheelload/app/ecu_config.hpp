#pragma once
/// The firmware application's configuration (EcuConfig: loop, inputs, timeouts, observer
/// tuning) and its validation (config_problem). A port fills an EcuConfig, checks it with
/// config_problem() and hands it to EcuApp, which keeps its own copy.
#include <cmath>
#include <cstdint>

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
  std::uint32_t road_timeout_us = 20000;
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
  /// The truck sensor frames: a group (the three ride-height frames; ARI and ACCS; the
  /// semitrailer IMU) older than its timeout stops the estimate like a missing deflection.
  std::uint32_t ride_height_timeout_us = 50000;
  std::uint32_t imu_timeout_us = 50000;
  bool semitrailer_imu = true;  ///< the optional semitrailer IMU is fitted and required
  /// How old a reading is when its frame arrives (the sensor's filter and message delay).
  std::uint32_t ride_height_latency_us = 10000;
  std::uint32_t imu_latency_us = 5000;
  std::uint32_t sensor_period_us = 10000;  ///< period of the truck sensor frames
  /// The sensors' one-sigma noise the filter is designed for (docs/sensors.md).
  float ride_height_sigma_m = 3e-4f;
  float gyro_sigma_radps = 1.75e-3f;
  float accel_sigma_mps2 = 0.02f;
  /// Process noise: white acceleration densities on body heave, body angles, wheel stations.
  float body_heave_psd = 1e-3f;
  float body_angle_psd = 1e-4f;
  float wheel_psd = 0.1f;
  /// Integrity (observer/integrity_monitor.hpp): LoadsValid needs the windowed mean of the
  /// whitened innovations squared below integrity_limit (1 while the model holds).
  std::uint16_t integrity_window = 20;          ///< sensor periods (0.2 s at 100 Hz)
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
  if (c.sensor_period_us < c.tick_us || c.sensor_period_us % c.tick_us != 0 || c.sensor_period_us / c.tick_us > 100)
    return "sensor_period_us not a whole multiple (1..100) of tick_us";
  if (c.ride_height_latency_us > 16 * c.tick_us || c.imu_latency_us > 16 * c.tick_us)
    return "a sensor latency above 16 ticks (the estimator's measurement history)";
  if (!finite(c.ride_height_sigma_m) || c.ride_height_sigma_m <= 0.0f || !finite(c.gyro_sigma_radps) ||
      c.gyro_sigma_radps <= 0.0f || !finite(c.accel_sigma_mps2) || c.accel_sigma_mps2 <= 0.0f)
    return "a sensor sigma not positive";
  if (!finite(c.payload_force_psd) || c.payload_force_psd <= 0.0f || !finite(c.payload_moment_psd) ||
      c.payload_moment_psd <= 0.0f)
    return "a payload psd not positive";
  if (c.payload_learn_us < c.sensor_period_us || c.payload_learn_us > 60000000u) return "payload_learn_us not in one sensor period..60 s";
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
  return nullptr;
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
