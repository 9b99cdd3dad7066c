#include "wheelload/harness/setup.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "wheelload/harness/bus_profile_inputs.hpp"
#include "wheelload/protocol/bus_profiles.hpp"

namespace wheelload::harness {

using observer::kWheelCount;

Vec8 observer_boundary_layer(const scenario::SensorSpec& sensors) {
  Vec8 b;
  const auto band = [](const scenario::ChannelNoise& c) { return std::max(3.0 * c.sigma, c.quantum); };
  for (int i = 0; i < kWheelCount; ++i) b[i] = band(sensors.deflection_m);
  b[6] = band(sensors.heave_m);
  b[7] = band(sensors.roll_rad);
  return b;
}

Vec8 convergence_band(const scenario::SensorSpec& sensors) {
  const double scale = sensors.noise_on ? sensors.noise_scale : 0.0;
  const auto band = [scale](const scenario::ChannelNoise& c, double floor) {
    return std::max({3.0 * scale * c.sigma, c.quantum, floor});
  };
  Vec8 b;
  for (int i = 0; i < kWheelCount; ++i) b[i] = band(sensors.deflection_m, 1e-4);
  b[6] = band(sensors.heave_m, 1e-4);
  b[7] = band(sensors.roll_rad, 1e-4);
  return b;
}

app::EcuConfig ecu_config_for(const scenario::Scenario& s) {
  app::EcuConfig c = app::default_ecu_config();
  c.tick_us = static_cast<std::uint32_t>(std::llround(1e6 / s.observer.rate_hz));
  const Vec8 band = observer_boundary_layer(s.sensors);
  c.deflection_band_m = static_cast<float>(band[0]);
  c.heave_band_m = static_cast<float>(band[6]);
  c.roll_band_rad = static_cast<float>(band[7]);
  c.bandwidth_hz = static_cast<float>(s.observer.bandwidth_hz);
  c.damping = static_cast<float>(s.observer.damping);
  c.switching = s.observer.switching == "sign" ? observer::SwitchFunction::kSign : observer::SwitchFunction::kSaturation;
  c.start_offset_deflection_m = static_cast<float>(s.observer.initial_deflection_error_m);
  c.start_offset_heave_m = static_cast<float>(s.observer.initial_heave_error_m);
  c.start_offset_roll_rad = static_cast<float>(s.observer.initial_roll_error_rad);
  c.preview_distance_m = static_cast<float>(kPreviewDistance_m);
  const std::string& est = s.observer.ecu_estimator;
  if (est == "pitch-smo") c.estimator = app::EstimatorKind::kPitchSlidingMode;
  else if (est == "seed-8dof" || (est == "auto" && s.plant != "truck")) c.estimator = app::EstimatorKind::kSeed8Dof;
  else c.estimator = app::EstimatorKind::kPitchKalman;
  // The pitch estimators are designed for the truck sensor set's noise (a floor of the quantum
  // for ideal sensors, so the filter never trusts a reading beyond its resolution).
  // The truck's sensors as the scenario's bus profile has them (the rates the nodes send at).
  const scenario::SensorSpec rates = truck_sensors_for(s);
  // The filter's noise per sample at each channel's rate: the sensors average their internal
  // 1 kHz samples over their period (truck_sensors.hpp), so the 1 kHz sigma the scenario gives
  // shrinks with the square root of the rate (docs/sensors.md); never below the quantum's.
  // With a bus profile the estimator corrects each group at its period (apply_bus_profile: an FD
  // group averages fd_average_samples frames in the ECU, which shrinks the noise alike).
  const auto sigma = [&](const scenario::TruckChannelSpec& ch, double correction_rate_hz) {
    const double per_sample = std::sqrt(std::min(1.0, correction_rate_hz / 1000.0));
    const double sg = s.sensors.noise_on ? s.sensors.noise_scale * ch.sigma * per_sample : 0.0;
    return static_cast<float>(std::max(sg, ch.quantum / std::sqrt(12.0)));
  };
  c.semitrailer_imu = s.sensors.truck.semitrailer_imu;
  if (!s.bus_profile.empty()) {
    protocol::BusProfileId id{};
    if (!protocol::find_bus_profile(s.bus_profile.c_str(), id)) {
      throw scenario::ScenarioError("bus.profile: \"" + s.bus_profile + "\" is not a bus profile");
    }
    // The latencies the sensors really have: their own plus the boxcar's half period
    // (bus_profile_inputs.hpp). The estimator keeps 16 ticks of history: a longer latency is
    // taken as 16 ticks (the sample's own time stamp still places it).
    const auto clamp16 = [&](double us) {
      return static_cast<std::uint32_t>(std::min(std::llround(us), 16LL * c.tick_us));
    };
    c.ride_height_latency_us = clamp16(effective_latency_us(rates.truck.ride_height_m));
    c.imu_latency_us = clamp16(effective_latency_us(rates.truck.angular_rate_radps));
    c.road_latency_us = static_cast<std::uint32_t>(std::llround(effective_latency_us(rates.truck.road_preview_m)));
    app::apply_bus_profile(c, id);
  } else {
    // Without a profile the nodes send the road frame with every step (the 1 kHz bench feed).
    c.road_period_us = c.tick_us;
    c.road_latency_us = 0;  // and its preview sample is the step's own
  }
  c.ride_height_sigma_m = sigma(rates.truck.ride_height_m,
                                s.bus_profile.empty() ? rates.truck.ride_height_m.rate_hz : 1e6 / c.ride_height_period_us);
  c.gyro_sigma_radps = sigma(rates.truck.angular_rate_radps,
                             s.bus_profile.empty() ? rates.truck.angular_rate_radps.rate_hz : 1e6 / c.tractor_rate_period_us);
  c.accel_sigma_mps2 = sigma(rates.truck.specific_force_mps2,
                             s.bus_profile.empty() ? rates.truck.specific_force_mps2.rate_hz : 1e6 / c.tractor_accel_period_us);
  // The harness scores the estimated state too: it asks for the diagnostics with the loads.
  c.periodic_diagnostics = true;
  // Ideal sensors (noise off: only the 0.05 mm quantum) on a smooth road hold one value for more
  // than the stuck timeout, which the firmware rightly takes for a frozen sensor (docs/robustness.md):
  // the check is for real sensors, off for ideal ones.
  if (!s.sensors.noise_on) c.stuck_timeout_us = 0;
  // The scenario's rollover-monitor settings, by the firmware's own field names.
  for (const auto& [name, value] : s.rollover) {
    const app::RolloverSetting* found = app::find_rollover_setting(name.data(), name.size());
    if (found == nullptr) {
      throw scenario::ScenarioError(scenario_field_prefix(s, "rollover." + name) +
                                    "not a setting of the firmware's rollover monitor (docs/rollover.md, "
                                    "\"Thresholds and defaults\", lists them)");
    }
    c.rollover.*(found->field) = static_cast<float>(value);
  }
  if (const char* problem = app::config_problem(c)) {
    throw scenario::ScenarioError(config_problem_message(s, problem));
  }
  return c;
}

std::string scenario_field_prefix(const scenario::Scenario& s, const std::string& field) {
  return (s.source.empty() ? "scenario '" + s.name + "'" : s.source) + ": " + field + ": ";
}

std::string config_problem_message(const scenario::Scenario& s, const std::string& problem) {
  // The firmware's field (the first word of config_problem()'s message) -> the scenario field
  // ecu_config_for() set it from. The timeouts are the firmware's defaults and fail only
  // against a tick the observer rate set.
  struct Origin {
    const char* firmware_field;
    const char* scenario_field;
    bool judged_at_rate;  // the check depends on the observer rate too: say which it was
  };
  static const Origin kOrigins[] = {
      {"tick_us", "observer.rate_hz", false},
      {"deflection_timeout_us", "observer.rate_hz", false},
      {"road_timeout_us", "observer.rate_hz", false},
      {"lateral_timeout_us", "observer.rate_hz", false},
      {"speed_timeout_us", "observer.rate_hz", false},
      {"bandwidth_hz", "observer.bandwidth_hz", true},
      {"damping x bandwidth", "observer.damping", true},
      {"damping", "observer.damping", true},
      // the band is max(3 sigma, quantum) of the channel: both were 0
      {"deflection_band_m", "sensors.deflection", true},
      {"heave_band_m", "sensors.heave", true},
      {"roll_band_rad", "sensors.roll", true},
      {"a start_offset", "observer.initial_deflection_error_m", true},
      {"rollover", "rollover", false},
  };
  const Origin* origin = nullptr;
  for (const Origin& o : kOrigins) {
    if (problem.rfind(o.firmware_field, 0) == 0) {
      origin = &o;
      break;
    }
  }
  const std::string what = "the firmware cannot run with it: " + problem;
  if (origin == nullptr) return (s.source.empty() ? "scenario '" + s.name + "'" : s.source) + ": " + what;
  const std::string context = origin->judged_at_rate ? fmt::format(" (at observer.rate_hz {:g})", s.observer.rate_hz) : "";
  return scenario_field_prefix(s, origin->scenario_field) + what + context;
}

}  // namespace wheelload::harness
