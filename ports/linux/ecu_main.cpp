// wheelload-ecu: the firmware application on Linux, against a SocketCAN interface (can0 on an
// ECU running Linux, vcan0 on a PC or in the VM tests). This file is the Linux port: the only
// place where the firmware meets a clock, signals and the socket.
#include <poll.h>
#include <signal.h>

#include <cstdio>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "wheelload/app/ecu_app.hpp"
#include "wheelload/cli/ecu_options.hpp"
#include "wheelload/cli/files.hpp"
#include "wheelload/common/atomic_file.hpp"
#include "wheelload/cli/numbers.hpp"
#include "wheelload/cli/tool.hpp"
#include "wheelload/hal/socketcan/monotonic_clock.hpp"
#include "wheelload/hal/socketcan/socketcan_bus.hpp"
#include "wheelload/vehicle/vehicle_file.hpp"

namespace {

namespace cli = wheelload::cli;
constexpr const char* kTool = "wheelload-ecu";

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// Written atomically (wheelload/common/atomic_file.hpp), so a reader never sees half a file.
// Returns false (and says why) when the file cannot be written.
bool write_stats(const std::string& path, const wheelload::app::EcuCounters& c, bool converged) {
  const nlohmann::ordered_json j = cli::ecu_counters_json(c, converged);
  try {
    wheelload::common::write_file_atomically(path, j.dump(2) + "\n");
  } catch (const std::runtime_error& e) {
    std::cerr << kTool << ": --stats-json: " << e.what() << "\n";
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app_cli{"wheelload-ecu: the wheel-load observer firmware on a SocketCAN interface"};
  std::string iface;
  std::string tick_mode = "timer";
  cli::EcuOptions ecu_options;  // --rate-hz, --start-offset-mm, --road, --stuck-timeout-ms
  double duration_s = 0.0;
  double idle_exit_s = 0.0;
  std::string stats_path;
  std::string vehicle_path;
  bool diagnostics = false;
  app_cli.add_option("--can", iface, "CAN interface (can0, vcan0)")->required();
  app_cli.add_option("--tick", tick_mode,
                 "timer: fixed-rate loop on the monotonic clock; sensor: one step per sensor sample "
                 "(lockstep with a simulator or a replay), with a timer fallback when samples stop")
      ->check(CLI::IsMember({"timer", "sensor"}))
      ->capture_default_str();
  ecu_options.add_to(app_cli);
  // At most about 115 days, so that the microsecond arithmetic below stays exact.
  app_cli.add_option("--duration", duration_s, "stop after this many seconds (0: run until Ctrl-C)")
      ->check(cli::Real(0.0, 1e7));
  app_cli.add_option("--exit-when-idle", idle_exit_s, "stop once no frame has arrived for this many seconds (0: never)")
      ->check(cli::Real(0.0, 1e7));
  app_cli.add_option("--stats-json", stats_path, "write the counters to this file on exit");
  app_cli.add_option("--vehicle", vehicle_path,
                     "vehicle description file (docs/vehicles.md) the firmware runs on; default: the reference vehicle");
  app_cli.add_flag("--diagnostics", diagnostics,
                   "send the diagnostics (WL_RATES_A/B, WL_STATE_A/B) with every load frame set (a bench's "
                   "setting: on a truck's bus they go out on request only)");
  cli::add_standard_options(app_cli, kTool);
  if (const auto rc = cli::parse(app_cli, kTool, argc, argv)) return *rc;
  if (!stats_path.empty()) {
    try {
      cli::check_distinct_files({}, {{"--stats-json", stats_path}});
    } catch (const cli::UsageError& e) {
      return cli::fail(kTool, cli::Exit::kUsage, e.what());
    }
  }

  wheelload::observer::VehicleDescription vehicle;
  try {
    vehicle = wheelload::vehicle::vehicle_or_reference(vehicle_path);
  } catch (const wheelload::vehicle::VehicleFileError& e) {
    return cli::fail(kTool, e.io ? cli::Exit::kIo : cli::Exit::kBadData, std::string("--vehicle: ") + e.what());
  }

  wheelload::app::EcuConfig cfg = wheelload::app::default_ecu_config();
  ecu_options.apply(cfg);
  cfg.sync_to_sensor = tick_mode == "sensor";
  cfg.periodic_diagnostics = diagnostics;

  if (const char* problem = wheelload::app::config_problem(cfg)) {
    return cli::fail(kTool, cli::Exit::kUsage, std::string("the firmware cannot run with these options: ") + problem);
  }

  std::unique_ptr<wheelload::hal::socketcan::SocketCanBus> bus;
  try {
    bus = std::make_unique<wheelload::hal::socketcan::SocketCanBus>(iface);
  } catch (const std::exception& e) {
    return cli::fail(kTool, cli::Exit::kIo, std::string("--can ") + iface + ": " + e.what());
  }
  static wheelload::app::EcuApp<float> app(cfg, vehicle, *bus);

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::cerr << "wheelload-ecu: running on " << iface << " at " << 1e6 / cfg.tick_us << " Hz (" << tick_mode << " tick, "
            << (cfg.road_mode == wheelload::app::RoadMode::kPerWheel ? "wheel" : "preview") << " road); Ctrl-C stops\n";

  using wheelload::hal::socketcan::monotonic_now_us;
  const std::uint64_t start_us = monotonic_now_us();
  const std::uint64_t period_us = cfg.tick_us;
  std::uint64_t next_us = start_us + period_us;
  std::uint64_t last_rx_count = 0, last_rx_change_us = start_us;
  // Sensor-synchronous time: one period per sample, wall time only while samples are missing,
  // so a lockstep peer may run slower or faster than real time without "missed periods".
  std::uint64_t virtual_us = 0, last_step_wall_us = start_us;
  // A sample stands for its road period (the pacing frame's: the seed's suspension pair every
  // tick, WL_ROAD_PREVIEW every 10 ms on j1939-500k): its frames are stamped with its own time.
  const std::uint64_t sample_us =
      cfg.estimator == wheelload::app::EstimatorKind::kSeed8Dof ? cfg.tick_us
                                                                : wheelload::app::sample_counter_ticks(cfg) * std::uint64_t{cfg.tick_us};
  // Long enough that a peer stalled by its scheduler (a slow VM) is not taken for silent sensors.
  constexpr std::uint64_t kSilenceUs = 1000000;

  while (!g_stop) {
    const std::uint64_t now = monotonic_now_us();
    if (duration_s > 0.0 && now - start_us > static_cast<std::uint64_t>(duration_s * 1e6)) break;
    if (bus->counters().frames_received != last_rx_count) {
      last_rx_count = bus->counters().frames_received;
      last_rx_change_us = now;
    }
    if (idle_exit_s > 0.0 && last_rx_count > 0 && now - last_rx_change_us > static_cast<std::uint64_t>(idle_exit_s * 1e6)) break;
    if (!cfg.sync_to_sensor) {
      if (now < next_us) {
        wheelload::hal::socketcan::sleep_until_us(next_us);
        continue;
      }
      app.tick(now - start_us);
      next_us += period_us;
      if (now > next_us + period_us) next_us = now + period_us;  // far behind: resynchronise (missed periods are counted)
      continue;
    }
    pollfd pfd{bus->native_handle(), POLLIN, 0};
    poll(&pfd, 1, static_cast<int>(2 * period_us / 1000 + 1));
    app.receive(virtual_us + sample_us);
    const std::uint64_t wall = monotonic_now_us();
    if (app.sample_ready()) {
      virtual_us += sample_us;
      app.step(virtual_us);
      last_step_wall_us = wall;
    } else if (wall - last_step_wall_us >= kSilenceUs) {
      // No sample for a long time: the sensors (or the peer) have stopped. Step on wall time so
      // the input timeouts see the silence and the status frame says so. A peer that is merely
      // slower than real time never gets here.
      virtual_us += wall - last_step_wall_us;
      app.step(virtual_us);
      last_step_wall_us = wall;
    }
  }

  const auto& c = app.counters();
  std::cerr << "wheelload-ecu: stopped after " << c.observer_steps << " observer steps; frames received "
            << c.frames_received << ", rejected " << c.rejected_total() << " (dlc " << c.rejected_dlc << ", value "
            << c.rejected_value << ", source " << c.rejected_source << ", format " << c.rejected_format
            << "), ignored " << c.frames_ignored << ", sent " << c.frames_sent << ", missed periods " << c.missed_periods
            << "\n";
  if (!stats_path.empty() && !write_stats(stats_path, c, app.converged())) return static_cast<int>(cli::Exit::kIo);
  return 0;
}
