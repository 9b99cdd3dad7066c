// wheelload-replay: feeds a candump -l log (from candump, a bench logger or wheelload-sim
// --record) to the firmware application (EcuApp<float>, as on the ECU) through the log backend
// (hal/candump_log's ReplayCanBus), in the log's time, and writes every frame the firmware sends
// as a candump -l log (optionally decoded as CSV, and scored against a recorded truth.csv).
// The same log gives a byte-identical output log on every run. docs/replay.md has the details.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "wheelload/app/ecu_app.hpp"
#include "wheelload/vehicle/vehicle_file.hpp"
#include "wheelload/cli/ecu_options.hpp"
#include "wheelload/cli/files.hpp"
#include "wheelload/cli/numbers.hpp"
#include "wheelload/cli/tool.hpp"
#include "wheelload/hal/candump_log/candump_log_reader.hpp"
#include "wheelload/hal/candump_log/candump_log_writer.hpp"
#include "wheelload/hal/candump_log/replay_can_bus.hpp"
#include "wheelload/common/atomic_file.hpp"
#include "wheelload/harness/bus_frames.hpp"
#include "wheelload/harness/scorer.hpp"
#include "wheelload/harness/setup.hpp"
#include "wheelload/harness/summary_json.hpp"
#include "wheelload/harness/truth_csv.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace {

namespace fs = std::filesystem;
namespace cl = wheelload::hal::candump_log;
namespace harness = wheelload::harness;
using wheelload::hal::CanBus;
using wheelload::hal::CanFrame;
using wheelload::hal::CanStatus;

namespace cli = wheelload::cli;
constexpr const char* kTool = "wheelload-replay";
/// Malformed lines printed as they are met (all are counted).
constexpr std::size_t kShownErrors = 10;
/// A timestamp this far behind the latest is a clock step (a logger's clock set back), not a
/// reordering: the time goes on from the latest and the later stamps are shifted by the step.
constexpr std::uint64_t kClockStepUs = 1000000;
/// A gap: no sensor sample for longer than the suspension timeout. The replay then steps on
/// the timer through it, as a timer-driven ECU would, for at most this long per gap (longer
/// than every input timeout), so the outputs show the silence without filling hours of log.
constexpr std::uint64_t kGapFillMaxUs = 1000000;

// ------------------------------------------------------------------ the firmware's bus
// Hands the firmware the one frame the replay loop put in (so each frame is received at its own
// time); sends go to the output log and to the decoded report.
class ReplayAppBus final : public CanBus {
 public:
  explicit ReplayAppBus(cl::CandumpLogWriter& out) : out_(out) {}

  void put(const CanFrame& f) {
    slot_ = f;
    full_ = true;
  }
  CanStatus receive(CanFrame& f) override {
    if (!full_) return CanStatus::kEmpty;
    f = slot_;
    full_ = false;
    return CanStatus::kOk;
  }
  CanStatus send(const CanFrame& f) override {
    const CanStatus s = out_.send(f);
    harness::absorb_ecu_frame(f, report);
    return s;
  }

  harness::EcuReport report;

 private:
  cl::CandumpLogWriter& out_;
  CanFrame slot_;
  bool full_ = false;
};

// ------------------------------------------------------------------ scoring (--truth)
// Scored by harness::Scorer, as harness::run scores, so that a replay of a recorded log
// reproduces wheelload-sim's summary.json (test replay_reproduces-sim): the firmware's answer
// through harness::estimate_from_report, as the harness's ECU estimators take it.
harness::ScoringTruth scoring_truth_of(const harness::TruthRow& row) {
  return {row.q, row.qd, row.load_N, row.direct_load_N, row.axle_ltr, row.ltr};
}

// ------------------------------------------------------------------ outputs
std::string csv_header() {
  std::string h = "t_s,log_time,answered_sample,loads_valid";
  for (int i = 1; i <= 6; ++i) h += fmt::format(",load{}_N", i);
  h += ",ltr_axle1,ltr_axle2,ltr_axle3,ltr_vehicle";
  h += ",converged,deflection_fresh,speed_fresh,lateral_fresh,road_fresh,status_loads_valid,deflection_plausible,"
       "rejected_frames,missed_periods,observer_restarts\n";
  return h;
}

void csv_row(std::ostream& o, std::uint64_t rel_us, std::uint64_t abs_us, const harness::EcuReport& r) {
  fmt::memory_buffer b;
  auto it = std::back_inserter(b);
  fmt::format_to(it, "{}.{:06},{}.{:06},", rel_us / 1000000, rel_us % 1000000, abs_us / 1000000, abs_us % 1000000);
  if (r.answered_sample >= 0) fmt::format_to(it, "{}", r.answered_sample);
  fmt::format_to(it, ",{}", r.loads_valid ? 1 : 0);
  // "Not available" is an empty cell, never a made-up number.
  const auto put = [&](double v) {
    if (std::isfinite(v)) fmt::format_to(it, ",{:.10g}", v);
    else b.push_back(',');
  };
  for (double v : r.load_N) put(v);
  for (double v : r.axle_ltr) put(v);
  put(r.vehicle_ltr);
  if (r.have_status) {
    fmt::format_to(it, ",{},{},{},{},{},{},{},{},{},{}", r.converged, r.deflection_fresh, r.speed_fresh, r.lateral_fresh,
                   r.road_fresh, r.status_loads_valid, r.deflection_plausible, r.rejected_frames, r.missed_periods,
                   r.restarts);
  } else {
    fmt::format_to(it, ",,,,,,,,,,");
  }
  b.push_back('\n');
  o.write(b.data(), static_cast<std::streamsize>(b.size()));
}

wheelload::scenario::Scenario resolve_scenario(const std::string& arg) {
  for (const auto& name : wheelload::scenario::builtin_scenario_names()) {
    if (arg == name) return wheelload::scenario::builtin_scenario(name);
  }
  if (fs::exists(arg)) {
    cli::require_input_file({"--scenario", arg});
    return wheelload::scenario::load_scenario_file(arg);
  }
  return wheelload::scenario::builtin_scenario(arg);  // throws, listing the built-in names
}

std::string seconds(std::uint64_t us) { return fmt::format("{}.{:06}", us / 1000000, us % 1000000); }

// The median of the intervals between completed sensor samples: the log's sample period.
std::uint64_t median_us(std::vector<std::uint64_t> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app_cli{"wheelload-replay: replay a candump -l log into the wheel-load firmware and log its answers"};
  std::string in_path, out_path, csv_path, truth_path, summary_path, stats_path, scenario_arg, iface_filter, out_iface;
  bool realtime = false, strict = false, quiet = false;
  double metrics_start_s = 0.0;
  cli::EcuOptions ecu_options;
  app_cli.add_option("--in", in_path, "the input log (candump -l format; - for standard input, read once as a stream)")->required();
  app_cli.add_option("--out", out_path, "the output log: every frame the firmware sent, candump -l format")->required();
  app_cli.add_option("--csv", csv_path, "also write the firmware's outputs decoded, one row per fast-frame set");
  auto* truth_opt = app_cli.add_option("--truth", truth_path, "score the outputs against this truth.csv (wheelload-sim --record)")
                        ;
  app_cli.add_option("--summary", summary_path, "with --truth: write the scores as wheelload-sim's summary.json")
      ->needs(truth_opt);
  app_cli.add_flag("--realtime", realtime, "pace the replay by the log's timestamps (default: as fast as possible)");
  app_cli.add_flag("--strict", strict, "stop at the first malformed line (exit status 3; no output is kept)");
  app_cli.add_option("--scenario", scenario_arg,
                 "configure the firmware as wheelload-sim does for this scenario (name or .json, e.g. the "
                 "scenario.json of --record) and score with its metrics start and bands; default: the "
                 "firmware's own defaults, as wheelload-ecu runs");
  ecu_options.add_to(app_cli, "1000, or the scenario's");
  auto* metrics_opt = app_cli.add_option("--metrics-start", metrics_start_s,
                                     "with --truth: scores start at this time (s; default: the scenario's, 0.5)")
                          ->check(cli::Real(0.0, 1e6));
  app_cli.add_option("--interface", iface_filter, "replay only the frames logged on this interface (default: all)");
  app_cli.add_option("--out-interface", out_iface, "interface name written in the output log (default: the input's first)");
  app_cli.add_option("--stats-json", stats_path, "write the counts of the run to this file");
  std::string vehicle_path;
  app_cli.add_option("--vehicle", vehicle_path,
                     "vehicle description file (docs/vehicles.md) the firmware runs on; default: the reference vehicle");
  app_cli.add_flag("--quiet", quiet, "print only errors and warnings");
  cli::add_standard_options(app_cli, kTool);
  if (const auto rc = cli::parse(app_cli, kTool, argc, argv)) return *rc;

  try {
    // ---------------------------------------------------------------- files
    // Refused before anything is opened for writing: an output that is an input or another
    // output would be lost or interleaved (device + inode, so links and /dev/stdin count too).
    cli::require_input_file({"--in", in_path});
    if (!truth_path.empty()) cli::require_input_file({"--truth", truth_path});
    std::vector<cli::NamedPath> inputs{{"--in", in_path}, {"--truth", truth_path}};
    if (!scenario_arg.empty() && fs::exists(scenario_arg)) inputs.push_back({"--scenario", scenario_arg});
    cli::check_distinct_files(
        inputs, {{"--out", out_path}, {"--csv", csv_path}, {"--summary", summary_path}, {"--stats-json", stats_path}});
    if (in_path == "-" && realtime && isatty(STDIN_FILENO)) {
      throw cli::UsageError("--in -: standard input is a terminal; pipe a log in or name a file");
    }

    // ---------------------------------------------------------------- configuration
    std::optional<wheelload::scenario::Scenario> scen;
    if (!scenario_arg.empty()) scen = resolve_scenario(scenario_arg);
    wheelload::app::EcuConfig cfg = scen ? harness::ecu_config_for(*scen) : wheelload::app::default_ecu_config();
    double observer_rate_hz = scen ? scen->observer.rate_hz : 1000.0;
    ecu_options.apply(cfg);  // each option given overrides the scenario's (or the default) value
    if (ecu_options.rate_given()) observer_rate_hz = ecu_options.rate_hz();
    cfg.sync_to_sensor = true;  // one step per completed sensor sample
    if (const char* problem = wheelload::app::config_problem(cfg)) {
      throw cli::UsageError(std::string("the firmware cannot run with these options: ") + problem);
    }
    wheelload::observer::VehicleDescription vehicle;
    try {
      vehicle = wheelload::vehicle::vehicle_or_reference(vehicle_path);
    } catch (const wheelload::vehicle::VehicleFileError& e) {
      if (e.io) throw cli::IoError(std::string("--vehicle: ") + e.what());
      throw cli::DataError(std::string("--vehicle: ") + e.what());
    }
    const auto params = wheelload::observer::calibrated_vehicle(vehicle);

    std::vector<harness::TruthRow> truth;
    if (!truth_path.empty()) {
      try {
        truth = harness::read_truth_csv(truth_path);
      } catch (const std::runtime_error& e) {
        throw cli::DataError(e.what());
      }
    }

    // ---------------------------------------------------------------- the replay
    // The output lines carry --out-interface, else the filter, else the interface of the first
    // frame replayed (learnt as the log streams by: it is read once, and may be a pipe).
    const bool learn_iface = out_iface.empty() && iface_filter.empty();
    if (out_iface.empty()) out_iface = !iface_filter.empty() ? iface_filter : harness::kRecordInterface;
    cl::CandumpReaderOptions ropt;
    ropt.strict = strict;
    std::unique_ptr<cl::CandumpLogReader> reader_ptr;
    try {
      reader_ptr = in_path == "-" ? std::make_unique<cl::CandumpLogReader>(std::cin, "<stdin>", ropt)
                                  : std::make_unique<cl::CandumpLogReader>(in_path, ropt);
    } catch (const std::runtime_error& e) {
      throw cli::IoError(std::string("--in: ") + e.what());
    }
    cl::CandumpLogReader& reader = *reader_ptr;
    cl::ReplayOptions popt;
    popt.interface_filter = iface_filter;
    cl::ReplayCanBus replay(reader, popt);
    std::unique_ptr<wheelload::common::AtomicOutputFile> out_file, csv_file;
    try {
      out_file = std::make_unique<wheelload::common::AtomicOutputFile>(out_path);
      if (!csv_path.empty()) csv_file = std::make_unique<wheelload::common::AtomicOutputFile>(csv_path);
    } catch (const std::runtime_error& e) {
      throw cli::IoError(e.what());
    }
    if (csv_file) csv_file->stream() << csv_header();
    cl::CandumpLogWriter writer(out_file->stream(), out_iface);
    ReplayAppBus bus(writer);
    auto app = std::make_unique<wheelload::app::EcuApp<float>>(cfg, vehicle, bus);

    std::optional<harness::Scorer> scorer;
    harness::Summary base;  // what the scores are written into
    if (!truth_path.empty()) {
      base.scenario = scen ? scen->name : in_path == "-" ? std::string("stdin") : fs::path(in_path).stem().string();
      base.plant = scen ? scen->plant : "unknown";
      base.estimator = "ecu-float-replay";
      base.observer_rate_hz = observer_rate_hz;
      base.plant_rate_hz = scen ? scen->plant_rate_hz : 0.0;
      const wheelload::scenario::Scenario ref = scen ? *scen : wheelload::scenario::Scenario{};
      base.metrics_start_s = metrics_opt->count() > 0 ? metrics_start_s : ref.metrics_start_s;
      base.noise_band = harness::convergence_band(ref.sensors);
      const wheelload::observer::VehicleModel<double, 1> model(params);
      for (int i = 0; i < 6; ++i) base.static_load_N[static_cast<std::size_t>(i)] = model.static_load_N(i);
      const double dt = 1.0 / observer_rate_hz;
      const long long report_every = std::max(1LL, static_cast<long long>(std::llround(0.01 * observer_rate_hz)));
      scorer.emplace(base.noise_band, base.metrics_start_s, dt * static_cast<double>(report_every));
    }

    const auto wall_start = std::chrono::steady_clock::now();
    // Two time lines: `raw` is a frame's stamp in the file; `eff` is the replay's time, raw plus
    // the clock steps taken out (offset), never going back. The firmware's time is eff - t0.
    bool started = false;
    std::uint64_t t0 = 0, now_eff = 0, offset = 0;
    bool have_step = false;
    std::uint64_t last_step_eff = 0;
    long long samples = 0, steps = 0, outputs = 0, unmatched_truth = 0, scorer_answers = 0;
    std::uint64_t frames_to_firmware = 0, remote_skipped = 0, error_skipped = 0;
    std::uint64_t out_of_order = 0, max_backwards_us = 0, clock_steps = 0, largest_clock_step_us = 0;
    bool in_gap = false;
    std::uint64_t gap_start_eff = 0, gap_fill_left = 0, longest_gap_us = 0;
    long long gaps = 0, gap_steps = 0;
    std::size_t truth_index = 0, shown_errors = 0;
    std::uint64_t last_sample_eff = 0;
    bool iface_learnt = !learn_iface;
    std::vector<std::uint64_t> sample_intervals_us;
    const bool show_progress = realtime && !quiet && isatty(STDERR_FILENO);
    auto next_progress = wall_start + std::chrono::seconds(1);

    const auto show_new_errors = [&]() {
      const auto& errs = reader.errors();
      while (shown_errors < errs.size() && shown_errors < kShownErrors) {
        std::cerr << "wheelload-replay: " << errs[shown_errors].message << (strict ? "" : " (line skipped)") << "\n";
        ++shown_errors;
        if (shown_errors == kShownErrors && !strict) {
          std::cerr << "wheelload-replay: further malformed lines are counted, not shown\n";
        }
      }
    };
    const auto pace = [&](std::uint64_t eff) {
      if (!realtime) return;
      std::this_thread::sleep_until(wall_start + std::chrono::microseconds(eff - t0));
      if (show_progress && std::chrono::steady_clock::now() >= next_progress) {
        next_progress += std::chrono::seconds(1);
        fmt::print(stderr, "\r  replaying: log time {:.1f} s, {} samples, {} output sets", 1e-6 * static_cast<double>(eff - t0),
                   samples, outputs);
      }
    };
    // A gap: no pacing sample for longer than the input that paces the steps times out after
    // (the seed's suspension pair; the pitch estimators' road frame).
    const std::uint64_t gap_after_us =
        cfg.estimator == wheelload::app::EstimatorKind::kSeed8Dof ? cfg.deflection_timeout_us : cfg.road_timeout_us;
    // One firmware step at replay time `eff`; its frames are stamped with the log's clock there.
    harness::RolloverEventLog rollover_log;  // WL_ROLLOVER's changes (summary.json's rollover_events)
    const auto step_at = [&](std::uint64_t eff, bool sample) {
      const std::uint64_t stamp = eff - offset;
      writer.set_time_us(stamp);
      const long before = bus.report.load_frames;
      app->step(eff - t0);
      ++steps;
      have_step = true;
      last_step_eff = eff;
      // Each change of the warning level or the baseline's trigger at the step that sent it, as
      // harness::run records them (a change goes out at once, not with the loads).
      if (scorer) {
        rollover_log.note(base, 1e-6 * static_cast<double>(eff - t0), bus.report.warning_level,
                          bus.report.baseline_triggered);
      }
      if (bus.report.load_frames == before) return;
      ++outputs;
      const std::uint64_t rel = eff - t0;
      if (csv_file) csv_row(csv_file->stream(), rel, stamp, bus.report);
      if (scorer && sample) {
        ++scorer_answers;
        // The truth row of this instant (rows are in time order, as the answers).
        while (truth_index < truth.size() && std::llround(truth[truth_index].t_s * 1e6) < static_cast<long long>(rel))
          ++truth_index;
        if (truth_index < truth.size() && std::llround(truth[truth_index].t_s * 1e6) == static_cast<long long>(rel)) {
          const harness::TruthRow& row = truth[truth_index];
          scorer->add(row.t_s, harness::estimate_from_report(bus.report, true), scoring_truth_of(row));
        } else {
          ++unmatched_truth;
        }
      }
    };

    // The log backend hands out every frame in file order, CAN FD ones included (other
    // interfaces and malformed lines already skipped); this loop owns the time.
    replay.set_time_us(std::numeric_limits<std::uint64_t>::max());
    for (;;) {
      CanFrame f;
      const CanStatus st = replay.receive(f);
      show_new_errors();
      if (st != CanStatus::kOk) break;  // kClosed: the end; kError: --strict stopped, or a read error
      const std::uint64_t raw = f.timestamp_us;
      if (!started) {
        started = true;
        t0 = now_eff = raw;
      }
      if (!iface_learnt) {
        iface_learnt = true;
        if (!replay.first_interface().empty()) writer.set_interface(replay.first_interface());
      }
      std::uint64_t t = raw + offset;
      if (t < now_eff) {
        const std::uint64_t back = now_eff - t;
        if (back > kClockStepUs) {
          ++clock_steps;
          largest_clock_step_us = std::max(largest_clock_step_us, back);
          offset += back;
        } else {
          ++out_of_order;
          max_backwards_us = std::max(max_backwards_us, back);
        }
        t = now_eff;  // file order is kept; the time never goes back
      }
      // No sample for longer than the suspension timeout: step on the timer through the silence
      // (at most kGapFillMaxUs), as a timer-driven ECU would, so the outputs show it.
      if (have_step && (in_gap || t > last_step_eff + gap_after_us)) {
        if (!in_gap) {
          in_gap = true;
          ++gaps;
          gap_start_eff = last_step_eff;
          gap_fill_left = kGapFillMaxUs / cfg.tick_us;
        }
        while (gap_fill_left > 0 && last_step_eff + cfg.tick_us < t) {
          const std::uint64_t ts = last_step_eff + cfg.tick_us;
          pace(ts);
          step_at(ts, false);
          --gap_fill_left;
          ++gap_steps;
        }
      }
      now_eff = t;
      pace(t);
      if (f.error) {  // a bus event, not data: skipped (the firmware's own handling is tested on vcan)
        ++error_skipped;
        continue;
      }
      if (f.remote) {
        ++remote_skipped;
        continue;
      }
      ++frames_to_firmware;
      bus.put(f);
      app->receive(t - t0);
      if (app->sample_ready()) {
        if (in_gap) {
          in_gap = false;
          longest_gap_us = std::max(longest_gap_us, t - gap_start_eff);
        }
        if (samples > 0) sample_intervals_us.push_back(t - last_sample_eff);
        last_sample_eff = t;
        ++samples;
        step_at(t, true);
      }
    }
    show_new_errors();
    if (show_progress) fmt::print(stderr, "\r{:70}\r", "");
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

    // A failed replay leaves every output as it was: the files below are written to .partial
    // names and only renamed into place once the whole run has succeeded.
    if (reader.read_failed()) throw cli::IoError(in_path + ": read error; no output written");
    if (reader.stopped_on_error()) {
      throw cli::DataError("--strict: stopped at line " + std::to_string(reader.last_error().line_number) +
                           "; no output written");
    }
    if (samples == 0) {
      throw cli::DataError(in_path + ": no complete sensor sample (WL_SUSPENSION_A and _B" +
                           (iface_filter.empty() ? std::string() : " on interface " + iface_filter) +
                           ") in the log: the firmware never stepped; no output written");
    }
    if (!writer.close()) throw std::runtime_error(out_path + ": " + writer.last_error());

    // Warnings: a replay that runs but does not fit its options.
    const std::uint64_t log_period_us = median_us(sample_intervals_us);
    if (log_period_us > 0) {
      // The pacing sample: the seed's suspension pair every tick; the pitch estimators' road
      // frame every road_period_us (the bus profile's, each step then running its ticks).
      const std::uint32_t expected_us = cfg.estimator == wheelload::app::EstimatorKind::kSeed8Dof ? cfg.tick_us : cfg.road_period_us;
      const double ratio = static_cast<double>(log_period_us) / static_cast<double>(expected_us);
      if (ratio < 0.95 || ratio > 1.05) {
        fmt::print(stderr,
                   "wheelload-replay: warning: the log's sensor samples come every {:.3f} ms ({:.1f} Hz) but the "
                   "firmware expects them every {:.3f} ms at {:.1f} Hz ({}): its observer steps with the wrong period\n",
                   1e-3 * static_cast<double>(log_period_us), 1e6 / static_cast<double>(log_period_us),
                   1e-3 * static_cast<double>(expected_us), observer_rate_hz,
                   ecu_options.rate_given() ? "--rate-hz" : scen ? "the scenario's rate" : "the default");
      }
    }

    // ---------------------------------------------------------------- report
    const auto& rc = reader.counters();
    const auto& pc = replay.counters();
    const auto& ec = app->counters();
    const std::uint64_t span_us = started ? now_eff - t0 : 0;
    const double speed = wall_s > 0.0 ? (static_cast<double>(span_us) * 1e-6) / wall_s : 0.0;
    std::optional<harness::Summary> summary;
    if (scorer) {
      const std::uint64_t rel_last = samples > 0 ? last_sample_eff - t0 : 0;
      const long long n = std::llround(static_cast<double>(rel_last) / cfg.tick_us);
      // As wheelload-sim: the duration is the number of periods times the period.
      const double duration = static_cast<std::uint64_t>(n) * cfg.tick_us == rel_last
                                  ? static_cast<double>(n) * (1.0 / observer_rate_hz)
                                  : static_cast<double>(rel_last) * 1e-6;
      summary = base;
      summary->duration_s = duration;
      summary->observer_steps = samples > 0 ? samples - 1 : 0;
      summary->wall_time_s = wall_s;
      scorer->finish(*summary);
      const long long answered = scorer_answers;
      if (answered > 0 && static_cast<double>(answered - unmatched_truth) < 0.9 * static_cast<double>(answered)) {
        fmt::print(stderr,
                   "wheelload-replay: warning: only {} of {} answers have a truth row at their time: is {} the truth "
                   "of this log?\n",
                   answered - unmatched_truth, answered, truth_path);
      }
      if (!truth.empty()) {
        const double truth_span_s = truth.back().t_s, log_span_s = 1e-6 * static_cast<double>(rel_last);
        if (std::abs(truth_span_s - log_span_s) > 0.05 + 0.01 * log_span_s) {
          fmt::print(stderr,
                     "wheelload-replay: warning: {} ends at {:.3f} s but the log's samples at {:.3f} s: the truth "
                     "does not match this log's duration\n",
                     truth_path, truth_span_s, log_span_s);
        }
      }
    }

    nlohmann::ordered_json j;
    j["input"] = in_path;
    j["lines"] = rc.lines;
    j["frames"] = rc.frames;
    j["comments"] = rc.comments;
    j["blank_lines"] = rc.blank_lines;
    j["malformed"] = rc.malformed;
    j["malformed_messages"] = nlohmann::json::array();
    for (const auto& e : reader.errors()) j["malformed_messages"].push_back(e.message);
    j["fd_frames"] = pc.fd_delivered;  // CAN FD frames replayed (given to the firmware)
    j["remote_skipped"] = remote_skipped;
    j["error_frames_skipped"] = error_skipped;
    j["other_interface_skipped"] = pc.skipped_interface;
    j["frames_to_firmware"] = frames_to_firmware;
    j["out_of_order"] = out_of_order;
    j["max_backwards_s"] = static_cast<double>(max_backwards_us) * 1e-6;
    j["clock_steps_back"] = clock_steps;
    j["largest_clock_step_s"] = static_cast<double>(largest_clock_step_us) * 1e-6;
    j["gaps"] = gaps;
    j["gap_timer_steps"] = gap_steps;
    j["longest_gap_s"] = static_cast<double>(longest_gap_us) * 1e-6;
    j["samples"] = samples;
    j["steps"] = steps;
    j["outputs"] = outputs;
    j["frames_written"] = writer.counters().lines_written;
    j["log_span_s"] = static_cast<double>(span_us) * 1e-6;
    j["wall_time_s"] = wall_s;
    j["speed_x_realtime"] = speed;
    j["truth_rows"] = truth.size();
    j["scored_outputs"] = scorer ? scorer->fresh_estimates() : 0;
    j["outputs_without_truth"] = unmatched_truth;
    j["ecu"] = cli::ecu_counters_json(ec, app->converged());
    // Everything is complete: now the outputs replace what was there.
    out_file->commit();
    if (csv_file) csv_file->commit();
    if (summary && !summary_path.empty()) harness::write_summary_json(summary_path, *summary);
    if (!stats_path.empty()) wheelload::common::write_file_atomically(stats_path, j.dump(2) + "\n");

    if (!quiet) {
      fmt::print("wheelload-replay: {} -> {}\n", in_path, out_path);
      fmt::print("  lines {}: frames {}, comments {}, blank {}, malformed {}\n", rc.lines, rc.frames, rc.comments,
                 rc.blank_lines, rc.malformed);
      for (std::size_t k = 0; k < reader.errors().size() && k < 3; ++k) fmt::print("    {}\n", reader.errors()[k].message);
      fmt::print("  CAN FD frames replayed: {}\n", pc.fd_delivered);
      fmt::print("  skipped: remote {}, error frames {}, other interfaces {}\n", remote_skipped, error_skipped,
                 pc.skipped_interface);
      fmt::print("  to the firmware: {} frames, {} ignored as other traffic, {} rejected (dlc {}, value {}, source {})\n",
                 frames_to_firmware, ec.frames_ignored, ec.rejected_total(), ec.rejected_dlc, ec.rejected_value,
                 ec.rejected_source);
      fmt::print("  time: {} s of log; {} out-of-order timestamps (held at the latest, up to {} s back); {} clock "
                 "steps back (largest {} s); {} gaps over {} ms (longest {} s, {} timer steps)\n",
                 seconds(span_us), out_of_order, seconds(max_backwards_us), clock_steps, seconds(largest_clock_step_us),
                 gaps, gap_after_us / 1000, seconds(longest_gap_us), gap_steps);
      fmt::print("  samples {}, steps {}, output sets {}, frames written {}; ECU: observer steps {}, restarts {}, "
                 "missed periods {}, {}\n",
                 samples, steps, outputs, writer.counters().lines_written, ec.observer_steps, ec.observer_restarts,
                 ec.missed_periods, app->converged() ? "converged" : "not converged");
      if (summary && summary->scored_samples == 0) {
        fmt::print("  scored nothing: no valid estimate with a truth row after {:.2f} s (summary.json has null errors)\n",
                   summary->metrics_start_s);
      } else if (summary) {
        const auto& s = *summary;
        fmt::print("  scored {} outputs against {} truth rows ({} without a truth row)\n", scorer->fresh_estimates(), truth.size(),
                   unmatched_truth);
        fmt::print("  wheel load RMS error % (after {:.2f} s): {:.2f} {:.2f} / {:.2f} {:.2f} / {:.2f} {:.2f}; LTR RMS {:.4f}\n",
                   s.metrics_start_s, s.wheel_load_rms_error_pct[0], s.wheel_load_rms_error_pct[1],
                   s.wheel_load_rms_error_pct[2], s.wheel_load_rms_error_pct[3], s.wheel_load_rms_error_pct[4],
                   s.wheel_load_rms_error_pct[5], s.ltr_rms_error);
      }
      fmt::print("  {:.3f} s wall: {:.0f}x real time{}\n", wall_s, speed, realtime ? " (--realtime)" : "");
    }
    return 0;
  } catch (const cli::UsageError& e) {
    return cli::fail(kTool, cli::Exit::kUsage, e.what());
  } catch (const cli::DataError& e) {
    return cli::fail(kTool, cli::Exit::kBadData, e.what());
  } catch (const cli::IoError& e) {
    return cli::fail(kTool, cli::Exit::kIo, e.what());
  } catch (const wheelload::scenario::ScenarioError& e) {
    return cli::fail(kTool, cli::Exit::kBadData, std::string("bad scenario: ") + e.what());
  } catch (const std::exception& e) {
    return cli::fail(kTool, cli::Exit::kRuntime, e.what());
  }
}
