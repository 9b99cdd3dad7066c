#include "wheelload/harness/summary_json.hpp"

#include <cmath>
#include <utility>

#include <nlohmann/json.hpp>

#include "wheelload/common/atomic_file.hpp"

namespace wheelload::harness {

std::string summary_to_json(const Summary& s) {
  nlohmann::ordered_json j;
  const auto arr = [](const auto& a) {
    nlohmann::json v = nlohmann::json::array();
    for (double x : a) v.push_back(x);
    return v;
  };
  // With no estimate scored, an error statistic is not a measurement: null, never a made-up 0.
  const bool scored = s.scored_samples > 0;
  const auto err_arr = [&](const auto& a) { return scored ? arr(a) : nlohmann::json(nullptr); };
  const auto err = [&](double x) { return scored ? nlohmann::json(x) : nlohmann::json(nullptr); };
  const auto maybe = [](const std::optional<double>& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); };
  const auto names = [](const auto& a) {
    nlohmann::json v = nlohmann::json::array();
    for (const char* n : a) v.push_back(n);
    return v;
  };
  j["scenario"] = s.scenario;
  j["plant"] = s.plant;
  j["estimator"] = s.estimator;
  j["duration_s"] = s.duration_s;
  j["observer_rate_hz"] = s.observer_rate_hz;
  j["plant_rate_hz"] = s.plant_rate_hz;
  j["metrics_start_s"] = s.metrics_start_s;
  // The order of the per-wheel, per-axle and 8-element arrays below, with the units.
  j["wheel_names"] = names(kWheelNames);
  j["axle_names"] = names(kAxleNames);
  j["state_names"] = names(kStateNames);
  j["rate_names"] = names(kRateNames);
  j["static_load_N"] = arr(s.static_load_N);
  j["wheel_load_rms_error_N"] = err_arr(s.wheel_load_rms_error_N);
  j["wheel_load_rms_error_pct"] = err_arr(s.wheel_load_rms_error_pct);
  j["wheel_load_max_abs_error_N"] = err_arr(s.wheel_load_max_abs_error_N);
  j["direct_load_rms_error_pct"] = err_arr(s.direct_load_rms_error_pct);
  // The reported load bands: null for a wheel without one, the whole key null when no wheel had.
  const auto maybe_arr = [&](const std::array<std::optional<double>, 6>& a) {
    nlohmann::json v = nlohmann::json::array();
    bool any = false;
    for (const auto& x : a) {
      v.push_back(maybe(x));
      any = any || x.has_value();
    }
    return any ? v : nlohmann::json(nullptr);
  };
  j["load_sigma_coverage"] = maybe_arr(s.load_sigma_coverage);
  j["load_sigma_coverage_min"] = maybe(s.load_sigma_coverage_min);
  j["load_sigma_mean_pct"] = maybe_arr(s.load_sigma_mean_pct);
  j["axle_ltr_rms_error"] = err_arr(s.axle_ltr_rms_error);
  j["ltr_rms_error"] = err(s.ltr_rms_error);
  j["ltr_max_abs_error"] = err(s.ltr_max_abs_error);
  j["ltr_true_max_abs"] = s.ltr_true_max_abs;
  j["settling_time_s"] = maybe(s.settling_time_s);
  j["stays_in_band_after_s"] = maybe(s.stays_in_band_after_s);
  j["first_estimate_s"] = maybe(s.first_estimate_s);
  j["first_wheel_lift_s"] = maybe(s.first_wheel_lift_s);
  j["rolled_over_at_s"] = maybe(s.rolled_over_at_s);
  j["first_sustained_wheel_lift_s"] = maybe(s.first_sustained_wheel_lift_s);
  {
    // [t_s, warning level, baseline trigger] rows: compact, and each change is one.
    nlohmann::json ev = nlohmann::json::array();
    for (const RolloverEvent& e : s.rollover_events) ev.push_back({e.t_s, e.warning_level, e.baseline_triggered});
    j["rollover_events"] = std::move(ev);
    j["rollover_events_dropped"] = s.rollover_events_dropped;
  }
  j["estimate_availability"] = s.estimate_availability;
  j["scored_samples"] = s.scored_samples;
  j["convergence_band"] = arr(std::array<double, 8>{s.noise_band[0], s.noise_band[1], s.noise_band[2], s.noise_band[3],
                                                    s.noise_band[4], s.noise_band[5], s.noise_band[6], s.noise_band[7]});
  j["state_rms_error"] = err_arr(s.state_rms_error);
  j["rate_rms_error"] = err_arr(s.rate_rms_error);
  j["chattering_rms"] = arr(s.chattering_rms);
  j["chattering_rms_true"] = arr(s.chattering_rms_true);
  j["observer_steps"] = s.observer_steps;
  j["wall_time_s"] = s.wall_time_s;
  return j.dump(2) + "\n";
}

void write_summary_json(const std::string& path, const Summary& s) {
  common::write_file_atomically(path, summary_to_json(s));
}

}  // namespace wheelload::harness
