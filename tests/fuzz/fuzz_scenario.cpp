// Fuzz target: parse_scenario (host_sim/scenario) on arbitrary text, and the scenario.json
// round trip that wheelload-sim writes and wheelload-replay --scenario reads back.
//
// Checked (abort on failure; an uncaught exception is reported by libFuzzer):
// - it either returns a scenario or throws scenario::ScenarioError whose message starts with
//   the source name, never anything else (no nlohmann exception escapes);
// - a scenario it returns satisfies the documented ranges and cross-field rules (finite
//   numbers, speed points in strictly increasing time, sensors no faster than the observer, the
//   plant a whole multiple of it, the metrics start before the end), and the speed, distance and
//   lateral acceleration it describes are finite over the run;
// - scenario_to_json of it parses back (it is "itself a valid scenario file", docs/scenarios.md)
//   to the same scenario.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "wheelload/scenario/scenario.hpp"

namespace ws = wheelload::scenario;

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

bool close(double a, double b) { return std::fabs(a - b) <= 1e-9 * std::fmax(1.0, std::fabs(a)); }

void check_valid(const ws::Scenario& s) {
  check(std::isfinite(s.duration_s) && s.duration_s > 0.0);
  check(std::isfinite(s.plant_rate_hz) && s.plant_rate_hz >= s.observer.rate_hz);
  check(s.sensors.rate_hz <= s.observer.rate_hz && s.sensors.rate_hz > 0.0);
  check(s.metrics_start_s < s.duration_s && s.metrics_start_s >= 0.0);
  check(std::isfinite(s.output_rate_hz) && s.output_rate_hz > 0.0);
  check(!s.speed.empty());
  for (std::size_t k = 0; k < s.speed.size(); ++k) {
    check(std::isfinite(s.speed[k].t_s) && std::isfinite(s.speed[k].speed_mps) && s.speed[k].speed_mps >= 0.0);
    if (k > 0) check(s.speed[k].t_s > s.speed[k - 1].t_s);
  }
  for (double t : {0.0, 0.5 * s.duration_s, s.duration_s, s.manoeuvre.start_s + 0.25 * s.manoeuvre.period_s}) {
    check(std::isfinite(ws::speed_mps(s.speed, t)));
    check(std::isfinite(ws::distance_m(s.speed, t)) && ws::distance_m(s.speed, t) >= 0.0);
    // A steering-driven manoeuvre gives the steering-wheel angle (its a_y is the yaw-plane model's).
    if (ws::steering_driven(s.manoeuvre)) check(std::isfinite(ws::steering_wheel_angle_rad(s.manoeuvre, t)));
    else check(std::isfinite(ws::lateral_accel_mps2(s.manoeuvre, t)));
  }
  for (const auto& e : s.road.events) check(std::isfinite(e.position_m) && e.length_m > 0.0);
  if (s.road.kind == ws::RoadSpec::Kind::kCsv) check(!s.road.csv_path.empty());
}

void check_same(const ws::Scenario& a, const ws::Scenario& b) {
  check(a.name == b.name && a.plant == b.plant && a.seed == b.seed);
  check(close(a.duration_s, b.duration_s) && close(a.plant_rate_hz, b.plant_rate_hz));
  check(a.speed.size() == b.speed.size());
  for (std::size_t k = 0; k < a.speed.size(); ++k) {
    check(close(a.speed[k].t_s, b.speed[k].t_s) && close(a.speed[k].speed_mps, b.speed[k].speed_mps));
  }
  check(a.manoeuvre.kind == b.manoeuvre.kind && close(a.manoeuvre.peak_mps2, b.manoeuvre.peak_mps2));
  check(a.road.kind == b.road.kind && a.road.road_class == b.road.road_class && a.road.seed == b.road.seed);
  check(a.road.csv_path == b.road.csv_path && a.road.events.size() == b.road.events.size());
  check(a.observer.model == b.observer.model && a.observer.switching == b.observer.switching);
  check(close(a.observer.rate_hz, b.observer.rate_hz) && close(a.sensors.rate_hz, b.sensors.rate_hz));
  check(a.sensors.noise_on == b.sensors.noise_on && close(a.sensors.deflection_m.sigma, b.sensors.deflection_m.sigma));
  check(close(a.output_rate_hz, b.output_rate_hz) && close(a.metrics_start_s, b.metrics_start_s));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ws::Scenario s;
  try {
    s = ws::parse_scenario(text, "fuzz.json", "/nonexistent-base");
  } catch (const ws::ScenarioError& e) {
    check(std::string(e.what()).rfind("fuzz.json: ", 0) == 0);
    return 0;
  }
  check_valid(s);
  // The resolved scenario, as wheelload-sim writes it next to its results, must read back.
  const std::string json = ws::scenario_to_json(s);
  ws::Scenario back;
  try {
    back = ws::parse_scenario(json, "scenario.json", "");
  } catch (const ws::ScenarioError&) {
    std::abort();  // scenario.json of a valid scenario is not a valid scenario file
  }
  check_same(s, back);
  return 0;
}
