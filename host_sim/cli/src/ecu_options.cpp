#include "wheelload/cli/ecu_options.hpp"

#include <cmath>
#include <cstdint>

#include "wheelload/cli/numbers.hpp"

namespace wheelload::cli {

void EcuOptions::add_to(CLI::App& app, const std::string& rate_default) {
  rate_opt_ = app.add_option("--rate-hz", rate_hz_, "observer rate (default " + rate_default + ")")
                  ->check(Real(50.0, 10000.0));
  offset_opt_ = app.add_option("--start-offset-mm", start_offset_mm_,
                               "test hook: start the observer this far from the first measurement (deflections and "
                               "heave, half as many mrad of roll), as the accuracy scenarios do")
                    ->check(Real(-1000.0, 1000.0));
  road_opt_ = app.add_option("--road", road_mode_,
                             "preview: road sensor ahead of the front axle (default); wheel: per-wheel road (bench)")
                  ->check(CLI::IsMember({"preview", "wheel"}));
  stuck_opt_ = app.add_option("--stuck-timeout-ms", stuck_timeout_ms_,
                              "flag a measured coordinate frozen this long while moving (default 100; 0: off, for "
                              "ideal, noiseless sensors)")
                   ->check(Real(0.0, 60000.0));
}

void EcuOptions::apply(app::EcuConfig& cfg) const {
  if (rate_given()) cfg.tick_us = static_cast<std::uint32_t>(std::llround(1e6 / rate_hz_));
  if (offset_opt_ != nullptr && offset_opt_->count() > 0) {
    cfg.start_offset_deflection_m = static_cast<float>(start_offset_mm_ * 1e-3);
    cfg.start_offset_heave_m = static_cast<float>(start_offset_mm_ * 1e-3);
    cfg.start_offset_roll_rad = static_cast<float>(start_offset_mm_ * 0.5e-3);
  }
  if (road_opt_ != nullptr && road_opt_->count() > 0) {
    cfg.road_mode = road_mode_ == "wheel" ? app::RoadMode::kPerWheel : app::RoadMode::kPreview;
  }
  if (stuck_opt_ != nullptr && stuck_opt_->count() > 0) {
    cfg.stuck_timeout_us = static_cast<std::uint32_t>(std::llround(stuck_timeout_ms_ * 1e3));
  }
}

nlohmann::ordered_json ecu_counters_json(const app::EcuCounters& c, bool converged) {
  nlohmann::ordered_json j;
  j["frames_received"] = c.frames_received;
  j["frames_ignored"] = c.frames_ignored;
  j["rejected_total"] = c.rejected_total();
  j["rejected_format"] = c.rejected_format;
  j["rejected_dlc"] = c.rejected_dlc;
  j["rejected_source"] = c.rejected_source;
  j["rejected_value"] = c.rejected_value;
  j["receive_budget_hits"] = c.receive_budget_hits;
  j["missed_periods"] = c.missed_periods;
  j["stuck_detections"] = c.stuck_detections;
  j["stale_frames"] = c.stale_frames;
  j["requests_answered"] = c.requests_answered;
  j["requests_nacked"] = c.requests_nacked;
  j["requests_dropped"] = c.requests_dropped;
  j["observer_steps"] = c.observer_steps;
  j["observer_restarts"] = c.observer_restarts;
  j["frames_sent"] = c.frames_sent;
  j["send_failures"] = c.send_failures;
  j["converged"] = converged;
  return j;
}

}  // namespace wheelload::cli
