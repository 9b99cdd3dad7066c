#pragma once
/// What the tools that run the firmware application share (wheelload-ecu, wheelload-replay):
/// the options that configure it, turned into an app::EcuConfig in one place, and its counters
/// as JSON in one place (--stats-json).
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "wheelload/app/ecu_app.hpp"

namespace wheelload::cli {

/// --rate-hz, --start-offset-mm, --road, --stuck-timeout-ms. Each one that was given on the
/// command line overrides the configuration apply() is handed; the others leave it as it is
/// (the firmware's defaults for wheelload-ecu, a scenario's configuration for the replay).
class EcuOptions {
 public:
  /// Adds the options to `app`; `rate_default` is what --help shows for --rate-hz.
  void add_to(CLI::App& app, const std::string& rate_default = "1000");
  /// Overrides the fields of `cfg` that the given options set (tick from the rate, start
  /// offsets, road mode, stuck timeout). Does not check the result: app::config_problem() does.
  void apply(app::EcuConfig& cfg) const;
  bool rate_given() const { return rate_opt_ != nullptr && rate_opt_->count() > 0; }
  double rate_hz() const { return rate_hz_; }

 private:
  double rate_hz_ = 1000.0;
  double start_offset_mm_ = 0.0;
  double stuck_timeout_ms_ = 100.0;
  std::string road_mode_ = "preview";
  CLI::Option* rate_opt_ = nullptr;
  CLI::Option* offset_opt_ = nullptr;
  CLI::Option* road_opt_ = nullptr;
  CLI::Option* stuck_opt_ = nullptr;
};

/// The firmware's counters (and its converged flag) as the `--stats-json` object of
/// wheelload-ecu and the "ecu" object of wheelload-replay's stats: the same keys in both.
nlohmann::ordered_json ecu_counters_json(const app::EcuCounters& c, bool converged);

}  // namespace wheelload::cli
