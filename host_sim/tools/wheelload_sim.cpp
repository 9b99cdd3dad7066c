// wheelload-sim: runs a scenario (the plant, its road and sensors) against the observer and
// writes timeseries.csv, summary.json and the resolved scenario.json into --out.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "wheelload/baselines/baselines.hpp"
#include "wheelload/hal/candump_log/candump_log_writer.hpp"
#include "wheelload/hal/socketcan/socketcan_bus.hpp"
#include "wheelload/harness/record_bus.hpp"
#include "wheelload/harness/simulation.hpp"
#include "wheelload/road/road_profile.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace {

namespace fs = std::filesystem;
using wheelload::harness::Summary;

wheelload::scenario::Scenario resolve_scenario(const std::string& arg) {
  for (const auto& name : wheelload::scenario::builtin_scenario_names()) {
    if (arg == name) return wheelload::scenario::builtin_scenario(name);
  }
  if (fs::exists(arg)) return wheelload::scenario::load_scenario_file(arg);
  return wheelload::scenario::builtin_scenario(arg);  // throws, listing the built-in names
}

void print_summary(const Summary& s) {
  static const char* kWheel[6] = {"front left ", "front right", "rear left  ", "rear right ", "trailer L  ", "trailer R  "};
  fmt::print("wheelload-sim: scenario '{}', plant {}, estimator {}, {:.1f} s at {:.0f} Hz ({:.2f} s wall)\n",
             s.scenario, s.plant, s.estimator, s.duration_s, s.observer_rate_hz, s.wall_time_s);
  if (s.scored_samples == 0) {
    fmt::print("  no valid estimate after {:.2f} s: nothing scored (summary.json has null errors)\n", s.metrics_start_s);
  } else {
    fmt::print("  wheel load RMS error (after {:.2f} s):\n", s.metrics_start_s);
    for (int i = 0; i < 6; ++i) {
      fmt::print("    {}  {:8.0f} N  {:6.2f} % of {:7.0f} N static   (direct eq. 5 on raw q: {:6.2f} %)\n", kWheel[i],
                 s.wheel_load_rms_error_N[i], s.wheel_load_rms_error_pct[i], s.static_load_N[i],
                 s.direct_load_rms_error_pct[i]);
    }
    fmt::print("  vehicle LTR error: RMS {:.4f}, max {:.4f} (true |LTR| up to {:.3f})\n", s.ltr_rms_error,
               s.ltr_max_abs_error, s.ltr_true_max_abs);
  }
  if (s.first_estimate_s > 0.0) {
    fmt::print("  first estimate at {:.3f} s (the road under every axle had to be known first)\n", s.first_estimate_s);
  }
  if (s.convergence_time_s >= 0.0) {
    fmt::print("  convergence: every |x~1| inside its noise band {:.3f} s after the first estimate\n", s.convergence_time_s);
  } else {
    fmt::print("  convergence: NOT reached (|x~1| still outside its noise band at the end)\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"wheelload-sim: simulate a tractor-semitrailer on a road and score the wheel-load observer"};
  std::string scenario_arg = "default";
  std::string out_dir;
  std::string plant_override;
  double duration_override = 0.0;
  long long seed_override = -1;
  bool quiet = false;
  bool list = false;
  std::string estimator_kind = "ecu";
  std::string can_iface;
  double can_timeout_s = 2.0;
  app.add_option("--scenario", scenario_arg, "built-in scenario name or path to a scenario .json file")
      ->capture_default_str();
  app.add_option("--out", out_dir, "output folder (created if missing)");
  app.add_option("--plant", plant_override, "override the scenario's plant")->check(CLI::IsMember({"8dof", "10dof"}));
  app.add_option("--duration", duration_override, "override the scenario's duration (s)")->check(CLI::Range(0.01, 3600.0));
  app.add_option("--seed", seed_override, "override the sensor-noise seed")->check(CLI::NonNegativeNumber);
  app.add_option("--estimator", estimator_kind,
                 "ecu: the firmware application (float) behind the in-memory CAN bus; "
                 "observer: the observer alone in double, on the scenario's observer.model; "
                 "ekf, direct: the baselines (an EKF on the 8-dof model; eq. 5 on the raw measured q)")
      ->check(CLI::IsMember({"ecu", "observer", "ekf", "direct"}))
      ->capture_default_str();
  app.add_option("--can", can_iface,
                 "drive a wheelload-ecu (started with --tick sensor) over this SocketCAN interface instead of "
                 "the in-process firmware, and score what comes back over the bus");
  app.add_option("--can-timeout", can_timeout_s, "seconds to wait for the ECU's answer to an output period")
      ->check(CLI::Range(0.01, 60.0))
      ->capture_default_str();
  std::string record_dir;  // --record: docs/replay.md
  app.add_option("--record", record_dir,
                 "also write DIR/bus.log (every sensor frame sent, candump -l format, simulated time from "
                 "1700000000 s), DIR/truth.csv and DIR/scenario.json, for wheelload-replay (firmware estimators only)");
  app.add_flag("--quiet", quiet, "print nothing but errors");
  app.add_flag("--list", list, "list the built-in scenarios and exit");
  CLI11_PARSE(app, argc, argv);

  if (list) {
    for (const auto& n : wheelload::scenario::builtin_scenario_names()) std::cout << n << "\n";
    return 0;
  }
  if (out_dir.empty()) {
    std::cerr << "wheelload-sim: --out DIR is required (where timeseries.csv and summary.json go)\n";
    return 2;
  }
  try {
    wheelload::scenario::Scenario s = resolve_scenario(scenario_arg);
    if (!plant_override.empty()) s.plant = plant_override;
    if (duration_override > 0.0) {
      s.duration_s = duration_override;
      if (s.metrics_start_s >= s.duration_s) s.metrics_start_s = 0.0;
    }
    if (seed_override >= 0) s.seed = static_cast<std::uint64_t>(seed_override);

    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec || !fs::is_directory(out_dir)) {
      std::cerr << "wheelload-sim: --out " << out_dir << ": cannot create the folder"
                << (ec ? ": " + ec.message() : std::string()) << "\n";
      return 1;
    }
    const auto params = wheelload::observer::reference_vehicle();
    if (estimator_kind == "ecu" && s.observer.model != "8dof") {
      std::cerr << "wheelload-sim: the firmware runs the seed's 8-dof observer; observer.model '" << s.observer.model
                << "' needs --estimator observer\n";
      return 2;
    }
    std::unique_ptr<wheelload::harness::AtomicOutputFile> record_file;        // --record: bus.log
    std::unique_ptr<wheelload::hal::candump_log::CandumpLogWriter> recorder;  // (a failed run leaves no bus.log)
    if (!record_dir.empty()) {
      if (can_iface.empty() && estimator_kind != "ecu") {
        std::cerr << "wheelload-sim: --record records the frames sent to the firmware: it needs --estimator ecu or --can\n";
        return 2;
      }
      fs::create_directories(record_dir, ec);
      if (ec || !fs::is_directory(record_dir)) {
        std::cerr << "wheelload-sim: --record " << record_dir << ": cannot create the folder\n";
        return 1;
      }
      record_file = std::make_unique<wheelload::harness::AtomicOutputFile>((fs::path(record_dir) / "bus.log").string());
      recorder = std::make_unique<wheelload::hal::candump_log::CandumpLogWriter>(record_file->stream(),
                                                                                 wheelload::harness::kRecordInterface);
    }
    std::unique_ptr<wheelload::hal::socketcan::SocketCanBus> bus;
    std::unique_ptr<wheelload::harness::Estimator> estimator;
    if (!can_iface.empty()) {
      if (s.observer.model != "8dof") {
        std::cerr << "wheelload-sim: --can drives the firmware, which runs the 8-dof observer\n";
        return 2;
      }
      try {
        bus = std::make_unique<wheelload::hal::socketcan::SocketCanBus>(can_iface);
      } catch (const std::exception& e) {
        std::cerr << "wheelload-sim: --can " << can_iface << ": " << e.what() << "\n";
        return 1;
      }
      estimator = wheelload::harness::make_remote_ecu_estimator(s, *bus, can_timeout_s, recorder.get());
    } else if (estimator_kind == "ecu") {
      estimator = wheelload::harness::make_inprocess_ecu_estimator(s, params, recorder.get());
    } else if (estimator_kind == "ekf") {
      estimator = wheelload::baselines::make_ekf_estimator(s, params);
    } else if (estimator_kind == "direct") {
      estimator = wheelload::baselines::make_direct_estimator(s, params);
    } else {
      estimator = wheelload::harness::make_observer_estimator(s, params);
    }
    const bool show_progress = !quiet && isatty(STDERR_FILENO);
    const auto progress = [&](double t, double total) {
      if (show_progress) fmt::print(stderr, "\r  simulating: {:5.1f} / {:.1f} s", t, total);
      else if (!quiet) fmt::print(stderr, "  simulating: {:5.1f} / {:.1f} s\n", t, total);
    };
    const auto result = wheelload::harness::run(s, params, *estimator, progress);
    if (show_progress) fmt::print(stderr, "\r{:40}\r", "");
    if (result.summary.scored_samples == 0) {
      fmt::print(stderr, "wheelload-sim: warning: no valid estimate after {:.2f} s: nothing scored, the errors in "
                         "summary.json are null\n", s.metrics_start_s);
    }
    // The results appear only once complete: each file is written to a temporary name first.
    wheelload::harness::write_file_atomically((fs::path(out_dir) / "scenario.json").string(),
                                              wheelload::scenario::scenario_to_json(s));
    wheelload::harness::write_timeseries_csv((fs::path(out_dir) / "timeseries.csv").string(), result.rows);
    wheelload::harness::write_summary_json((fs::path(out_dir) / "summary.json").string(), result.summary);
    if (recorder) {
      if (!recorder->close()) throw std::runtime_error("--record: " + recorder->last_error());
      record_file->commit();
      wheelload::harness::write_truth_csv((fs::path(record_dir) / "truth.csv").string(), result.rows);
      wheelload::harness::write_file_atomically((fs::path(record_dir) / "scenario.json").string(),
                                                wheelload::scenario::scenario_to_json(s));
      if (!quiet) fmt::print("  recorded {} sensor frames: {}/bus.log, truth.csv, scenario.json\n",
                             recorder->counters().lines_written, record_dir);
    }
    if (!quiet) {
      print_summary(result.summary);
      fmt::print("  wrote {}/timeseries.csv, summary.json, scenario.json\n", out_dir);
    }
    return 0;
  } catch (const wheelload::scenario::ScenarioError& e) {
    std::cerr << "wheelload-sim: bad scenario: " << e.what() << "\n";
    return 2;
  } catch (const wheelload::road::ProfileError& e) {
    std::cerr << "wheelload-sim: bad road profile: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "wheelload-sim: " << e.what() << "\n";
    return 1;
  }
}
