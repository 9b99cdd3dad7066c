// wheelload-sim: runs a scenario (the plant, its road and sensors) against the observer and
// writes timeseries.csv, summary.json and the resolved scenario.json into --out.
#include <unistd.h>

#include <climits>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "wheelload/vehicle/vehicle_file.hpp"
#include "wheelload/baselines/baselines.hpp"
#include "wheelload/cli/files.hpp"
#include "wheelload/cli/numbers.hpp"
#include "wheelload/cli/tool.hpp"
#include "wheelload/hal/candump_log/candump_log_writer.hpp"
#include "wheelload/hal/socketcan/socketcan_bus.hpp"
#include "wheelload/harness/record_bus.hpp"
#include "wheelload/harness/simulation.hpp"
#include "wheelload/road/road_profile.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace {

namespace fs = std::filesystem;
namespace cli = wheelload::cli;
using wheelload::harness::Summary;
constexpr const char* kTool = "wheelload-sim";

// A built-in name, else a file (which must be a readable file: a missing, folder or unreadable
// one is an I/O error naming it), else a usage error listing the built-in names. Anything that
// looks like a path (a '/', a .json ending) is a file.
wheelload::scenario::Scenario resolve_scenario(const std::string& arg) {
  for (const auto& name : wheelload::scenario::builtin_scenario_names()) {
    if (arg == name) return wheelload::scenario::builtin_scenario(name);
  }
  std::error_code ec;
  const bool looks_like_path = arg.find('/') != std::string::npos || fs::path(arg).extension() == ".json";
  if (looks_like_path || fs::exists(arg, ec)) {
    cli::require_input_file({"--scenario", arg});
    return wheelload::scenario::load_scenario_file(arg);
  }
  try {
    return wheelload::scenario::builtin_scenario(arg);
  } catch (const wheelload::scenario::ScenarioError& e) {
    throw cli::UsageError(std::string("--scenario: ") + e.what());
  }
}

// The road file a scenario names must be there before anything is written.
void require_road_file(const wheelload::scenario::Scenario& s) {
  if (s.road.kind != wheelload::scenario::RoadSpec::Kind::kCsv) return;
  std::string prefix = wheelload::harness::scenario_field_prefix(s, "road.path");
  prefix.pop_back();  // "FILE: road.path:" + " PATH: what"
  cli::require_input_file({prefix, s.road.csv_path});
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
  if (!s.first_estimate_s) {
    fmt::print("  first estimate: no estimate in {:.2f} s (no settling time either)\n", s.duration_s);
    return;
  }
  fmt::print("  first estimate at {:.3f} s{}\n", *s.first_estimate_s,
             *s.first_estimate_s > 0.0 ? " (the road under every axle had to be known first)" : "");
  if (s.settling_time_s) {
    fmt::print("  settling time: every |x~1| inside its noise band {:.3f} s after the first estimate\n", *s.settling_time_s);
  } else {
    fmt::print("  settling time: NOT reached (some |x~1| outside its noise band at every estimate)\n");
  }
  if (s.stays_in_band_after_s) {
    fmt::print("  inside the band until the end: from {:.3f} s after the first estimate\n", *s.stays_in_band_after_s);
  } else {
    fmt::print("  inside the band until the end: no (some |x~1| is outside its noise band at the end)\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"wheelload-sim: simulate a tractor-semitrailer on a road and score the wheel-load observer"};
  cli::add_standard_options(app, kTool);
  std::string scenario_arg = "default";
  std::string out_dir;
  std::string plant_override;
  double duration_override_s = 0.0;
  long long seed_override = 0;
  bool quiet = false;
  bool list = false;
  std::string estimator_kind = "ecu";
  std::string can_iface;
  double can_timeout_s = 2.0;
  app.add_option("--scenario", scenario_arg, "built-in scenario name or path to a scenario .json file")
      ->capture_default_str();
  app.add_option("--out", out_dir, "output folder (created if missing)");
  app.add_option("--plant", plant_override, "override the scenario's plant")->check(CLI::IsMember({"truck", "10dof", "8dof"}));
  CLI::Option* duration_opt = app.add_option("--duration", duration_override_s, "override the scenario's duration (s)")
                                  ->check(cli::Real(0.01, 3600.0));
  CLI::Option* seed_opt =
      app.add_option("--seed", seed_override, "override the sensor-noise seed")->check(cli::Integer(0, LLONG_MAX));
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
      ->check(cli::Real(0.01, 60.0))
      ->capture_default_str();
  std::string record_dir;  // --record: docs/replay.md
  app.add_option("--record", record_dir,
                 "also write DIR/bus.log (every sensor frame sent, candump -l format, simulated time from "
                 "1700000000 s), DIR/truth.csv and DIR/scenario.json, for wheelload-replay (firmware estimators only)");
  std::string vehicle_path;
  app.add_option("--vehicle", vehicle_path,
                 "vehicle description file (docs/vehicles.md): the truck simulated and the one the estimators are "
                 "given; default: the reference vehicle");
  std::string bus_profile;
  app.add_option("--bus-profile", bus_profile,
                 "override the scenario's bus profile (truck plant only; docs/scenarios.md, bus.profile)")
      ->check(CLI::IsMember(wheelload::scenario::bus_profile_names()));
  app.add_flag("--quiet", quiet, "print nothing but errors");
  app.add_flag("--list", list, "list the built-in scenarios and exit");
  if (auto rc = cli::parse(app, kTool, argc, argv)) return *rc;

  if (list) {
    for (const auto& n : wheelload::scenario::builtin_scenario_names()) std::cout << n << "\n";
    return 0;
  }
  try {
    if (out_dir.empty()) throw cli::UsageError("--out DIR is required (where timeseries.csv and summary.json go)");
    wheelload::scenario::Scenario s = resolve_scenario(scenario_arg);
    const wheelload::observer::VehicleDescription vehicle_desc = wheelload::vehicle::vehicle_or_reference(vehicle_path);
    if (!plant_override.empty()) {
      s.plant = plant_override;
      // A legacy plant has no bus profile (the seed's 1 kHz bench feed); the truck plant its default.
      if (s.plant != "truck") s.bus_profile.clear();
      else if (s.bus_profile.empty()) s.bus_profile = "j1939-500k";
    }
    if (!bus_profile.empty()) {
      try {
        wheelload::scenario::set_bus_profile(s, bus_profile, "--bus-profile");
      } catch (const wheelload::scenario::ScenarioError& e) {
        throw cli::UsageError(e.what());
      }
    }
    if (duration_opt->count() > 0) {
      s.duration_s = duration_override_s;
      if (s.metrics_start_s >= s.duration_s) s.metrics_start_s = 0.0;
    }
    if (seed_opt->count() > 0) s.seed = static_cast<std::uint64_t>(seed_override);
    if (estimator_kind == "ecu" && can_iface.empty() && s.observer.model != "8dof") {
      throw cli::UsageError("the firmware runs the seed's 8-dof observer; observer.model '" + s.observer.model +
                            "' needs --estimator observer");
    }
    if (!can_iface.empty() && s.observer.model != "8dof") {
      throw cli::UsageError("--can drives the firmware, which runs the 8-dof observer");
    }
    if (!record_dir.empty() && can_iface.empty() && estimator_kind != "ecu") {
      throw cli::UsageError("--record records the frames sent to the firmware: it needs --estimator ecu or --can");
    }
    require_road_file(s);
    for (const auto& w : s.load_warnings) {
      if (!quiet) fmt::print(stderr, "wheelload-sim: warning: {}\n", w);
    }

    // No output may be an input (a scenario file run into its own folder, a road file named
    // timeseries.csv): every input is read before the run, the outputs written after it.
    const fs::path out(out_dir), rec(record_dir);
    std::vector<cli::NamedPath> inputs{{"--scenario", s.source}};
    if (s.road.kind == wheelload::scenario::RoadSpec::Kind::kCsv) inputs.push_back({"road.path", s.road.csv_path});
    std::vector<cli::NamedPath> outputs{{"--out", (out / "timeseries.csv").string()},
                                        {"--out", (out / "summary.json").string()},
                                        {"--out", (out / "scenario.json").string()}};
    if (!record_dir.empty()) {
      outputs.push_back({"--record", (rec / "bus.log").string()});
      outputs.push_back({"--record", (rec / "truth.csv").string()});
    }
    cli::check_distinct_files(inputs, outputs);

    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec || !fs::is_directory(out)) {
      throw cli::IoError("--out " + out_dir + ": cannot create the folder" + (ec ? ": " + ec.message() : std::string()));
    }
    if (!record_dir.empty()) {
      fs::create_directories(rec, ec);
      if (ec || !fs::is_directory(rec)) {
        throw cli::IoError("--record " + record_dir + ": cannot create the folder" +
                           (ec ? ": " + ec.message() : std::string()));
      }
    }
    // Streamed outputs go to "<name>.partial" while the run goes on and are renamed into place
    // only when it is complete: a failed run leaves the previous results as they were.
    const auto open_partial = [](const fs::path& p) {
      try {
        return std::make_unique<wheelload::common::AtomicOutputFile>(p.string());
      } catch (const std::exception& e) {
        throw cli::IoError(e.what());
      }
    };
    const auto commit = [](wheelload::common::AtomicOutputFile& f) {
      try {
        f.commit();
      } catch (const std::exception& e) {
        throw cli::IoError(e.what());
      }
    };
    const auto write_atomically = [](const fs::path& p, const std::string& text) {
      try {
        wheelload::common::write_file_atomically(p.string(), text);
      } catch (const std::exception& e) {
        throw cli::IoError(e.what());
      }
    };
    auto timeseries = open_partial(out / "timeseries.csv");
    wheelload::harness::write_timeseries_csv_header(timeseries->stream());
    std::unique_ptr<wheelload::common::AtomicOutputFile> record_file, truth_file;  // --record
    std::unique_ptr<wheelload::hal::candump_log::CandumpLogWriter> recorder;
    if (!record_dir.empty()) {
      record_file = open_partial(rec / "bus.log");
      recorder = std::make_unique<wheelload::hal::candump_log::CandumpLogWriter>(record_file->stream(),
                                                                                 wheelload::harness::kRecordInterface);
      truth_file = open_partial(rec / "truth.csv");
      wheelload::harness::write_truth_csv_header(truth_file->stream());
    }

    // --vehicle: the truck simulated and the one the estimators are given (docs/vehicles.md).
    const wheelload::observer::VehicleDescription& vehicle = vehicle_desc;
    const auto params = wheelload::observer::calibrated_vehicle(vehicle);
    std::unique_ptr<wheelload::hal::socketcan::SocketCanBus> bus;
    std::unique_ptr<wheelload::harness::Estimator> estimator;
    if (!can_iface.empty()) {
      try {
        bus = std::make_unique<wheelload::hal::socketcan::SocketCanBus>(can_iface);
      } catch (const std::exception& e) {
        return cli::fail(kTool, cli::Exit::kRuntime, "--can " + can_iface + ": " + e.what());
      }
      estimator = wheelload::harness::make_remote_ecu_estimator(s, *bus, can_timeout_s, recorder.get());
    } else if (estimator_kind == "ecu") {
      estimator = wheelload::harness::make_inprocess_ecu_estimator(s, vehicle, recorder.get());
    } else if (estimator_kind == "ekf") {
      estimator = wheelload::baselines::make_ekf_estimator(s, params);
    } else if (estimator_kind == "direct") {
      estimator = wheelload::baselines::make_direct_estimator(s, params);
    } else {
      estimator = wheelload::harness::make_observer_estimator(s, params);
    }
    const bool show_progress = !quiet && isatty(STDERR_FILENO);
    wheelload::harness::RunOptions options;
    options.progress = [&](double t, double total) {
      if (show_progress) fmt::print(stderr, "\r  simulating: {:5.1f} / {:.1f} s", t, total);
      else if (!quiet) fmt::print(stderr, "  simulating: {:5.1f} / {:.1f} s\n", t, total);
    };
    // The rows go to the files as the run makes them: memory does not grow with the duration.
    options.on_row = [&](const wheelload::harness::Row& r) {
      wheelload::harness::write_timeseries_csv_row(timeseries->stream(), r);
      if (truth_file) wheelload::harness::write_truth_csv_row(truth_file->stream(), r);
      if (!timeseries->stream() || (truth_file && !truth_file->stream())) {
        throw cli::IoError("--out " + out_dir + ": cannot write the results (disk full?)");
      }
    };
    options.plant_vehicle = &vehicle;
    const auto result = wheelload::harness::run(s, vehicle.vehicle, *estimator, options);
    if (show_progress) fmt::print(stderr, "\r{:40}\r", "");
    if (result.summary.scored_samples == 0) {
      fmt::print(stderr, "wheelload-sim: warning: no valid estimate after {:.2f} s: nothing scored, the errors in "
                         "summary.json are null\n", s.metrics_start_s);
    }
    // The results appear only once complete: each file is written to a temporary name first.
    write_atomically(out / "scenario.json", wheelload::scenario::scenario_to_json(s, out.string()));
    commit(*timeseries);
    write_atomically(out / "summary.json", wheelload::harness::summary_to_json(result.summary));
    if (recorder) {
      if (!recorder->close()) throw cli::IoError("--record: " + recorder->last_error());
      commit(*record_file);
      commit(*truth_file);
      write_atomically(rec / "scenario.json", wheelload::scenario::scenario_to_json(s, rec.string()));
      if (!quiet) fmt::print("  recorded {} sensor frames: {}/bus.log, truth.csv, scenario.json\n",
                             recorder->counters().lines_written, record_dir);
    }
    if (!quiet) {
      print_summary(result.summary);
      fmt::print("  wrote {}/timeseries.csv, summary.json, scenario.json\n", out_dir);
    }
    return 0;
  } catch (const cli::UsageError& e) {
    return cli::fail(kTool, cli::Exit::kUsage, e.what());
  } catch (const cli::IoError& e) {
    return cli::fail(kTool, cli::Exit::kIo, e.what());
  } catch (const wheelload::scenario::ScenarioError& e) {
    return cli::fail(kTool, cli::Exit::kBadData, std::string("bad scenario: ") + e.what());
  } catch (const wheelload::road::ProfileError& e) {
    return cli::fail(kTool, cli::Exit::kBadData, std::string("bad road profile: ") + e.what());
  } catch (const wheelload::vehicle::VehicleFileError& e) {
    return cli::fail(kTool, e.io ? cli::Exit::kIo : cli::Exit::kBadData, std::string("--vehicle: ") + e.what());
  } catch (const std::exception& e) {
    return cli::fail(kTool, cli::Exit::kRuntime, e.what());
  }
}
