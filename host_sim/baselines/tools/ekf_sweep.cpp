// wheelload-ekf-sweep: the one-time choice of the EKF's process-noise knob (EkfTuning::
// process_bandwidth_hz). Runs a scenario (default: `default` on the 8-dof plant, sensor noise
// on) once per candidate value and prints one JSON object per line with the errors, so the
// choice and its sensitivity can be regenerated and read (scripts/accuracy-matrix.py).
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "wheelload/baselines/baselines.hpp"
#include "wheelload/harness/simulation.hpp"
#include "wheelload/scenario/scenario.hpp"

int main(int argc, char** argv) {
  CLI::App app{"wheelload-ekf-sweep: EKF process-noise sweep on one scenario"};
  std::string scenario_arg = "default";
  std::string plant = "8dof";
  std::vector<double> bandwidths{1, 2, 3, 5, 7, 10, 15, 20, 30, 50};
  double duration_s = 0.0;
  app.add_option("--scenario", scenario_arg, "built-in scenario name or scenario .json file")->capture_default_str();
  app.add_option("--plant", plant, "plant")->check(CLI::IsMember({"8dof", "10dof"}))->capture_default_str();
  app.add_option("--bandwidths", bandwidths, "candidate process bandwidths (Hz)")->delimiter(',');
  app.add_option("--duration", duration_s, "override the duration (s)")->check(CLI::Range(0.01, 3600.0));
  CLI11_PARSE(app, argc, argv);
  try {
    wheelload::scenario::Scenario s = scenario_arg == "default" ? wheelload::scenario::builtin_scenario("default")
                                                                : wheelload::scenario::load_scenario_file(scenario_arg);
    s.plant = plant;
    if (duration_s > 0.0) s.duration_s = duration_s;
    const auto params = wheelload::observer::reference_vehicle();
    for (double bw : bandwidths) {
      wheelload::baselines::EkfTuning t = wheelload::baselines::default_ekf_tuning();
      t.process_bandwidth_hz = bw;
      auto est = wheelload::baselines::make_ekf_estimator(s, params, t);
      const auto r = wheelload::harness::run(s, params, *est);
      const auto& m = r.summary;
      double mean = 0.0;
      for (double v : m.wheel_load_rms_error_pct) mean += v / 6.0;
      fmt::print("{{\"process_bandwidth_hz\": {}, \"plant\": \"{}\", \"mean_load_rms_pct\": {:.4f}, "
                 "\"wheel_load_rms_error_pct\": [{:.4f}], \"ltr_rms_error\": {:.5f}, \"ltr_max_abs_error\": {:.5f}, "
                 "\"settling_time_s\": {}, \"default_process_bandwidth_hz\": {}}}\n",
                 bw, plant, mean, fmt::join(m.wheel_load_rms_error_pct, ", "), m.ltr_rms_error, m.ltr_max_abs_error,
                 m.settling_time_s ? fmt::format("{:.4f}", *m.settling_time_s) : std::string("null"), wheelload::baselines::default_ekf_tuning().process_bandwidth_hz);
      std::fflush(stdout);
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "wheelload-ekf-sweep: " << e.what() << "\n";
    return 2;
  }
}
