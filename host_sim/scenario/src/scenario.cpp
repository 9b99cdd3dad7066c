#include "wheelload/scenario/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

namespace wheelload::scenario {
namespace {

using nlohmann::json;
constexpr double kKmhToMps = 1.0 / 3.6;
constexpr double kPi = 3.14159265358979323846;

// Walks one JSON object, remembering its path for messages and which keys were used, so that
// unknown keys (typos) are reported instead of silently ignored.
class Fields {
 public:
  Fields(const json& j, std::string path, const std::string& source)
      : j_(j), path_(std::move(path)), source_(source) {
    if (!j_.is_object()) fail("", "expected an object, got " + type_name(j_));
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    const std::string field = key.empty() ? path_ : (path_.empty() ? key : path_ + "." + key);
    throw ScenarioError(source_ + ": " + (field.empty() ? "(top level)" : field) + ": " + what);
  }

  bool has(const std::string& key) const { return j_.contains(key); }

  double number(const std::string& key, double fallback, double lo, double hi) {
    if (!take(key)) return fallback;
    const json& v = j_.at(key);
    if (!v.is_number()) fail(key, "expected a number, got " + type_name(v));
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi) {
      std::ostringstream os;
      os << "value " << x << " is outside [" << lo << ", " << hi << "]";
      fail(key, os.str());
    }
    return x;
  }

  std::uint64_t integer(const std::string& key, std::uint64_t fallback) {
    if (!take(key)) return fallback;
    const json& v = j_.at(key);
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0)) {
      fail(key, "expected a non-negative integer, got " + v.dump());
    }
    return v.get<std::uint64_t>();
  }

  bool boolean(const std::string& key, bool fallback) {
    if (!take(key)) return fallback;
    const json& v = j_.at(key);
    if (!v.is_boolean()) fail(key, "expected true or false, got " + v.dump());
    return v.get<bool>();
  }

  std::string text(const std::string& key, const std::string& fallback, const std::vector<std::string>& allowed = {}) {
    if (!take(key)) return fallback;
    const json& v = j_.at(key);
    if (!v.is_string()) fail(key, "expected a string, got " + type_name(v));
    std::string s = v.get<std::string>();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + ("'" + a + "'");
      fail(key, "'" + s + "' is not one of " + list);
    }
    return s;
  }

  /// A nested object, or nullptr-equivalent (has() == false) when absent.
  Fields object(const std::string& key) {
    take(key);
    return Fields(j_.at(key), path_.empty() ? key : path_ + "." + key, source_);
  }

  const json& raw(const std::string& key) {
    take(key);
    return j_.at(key);
  }
  std::string child_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& source() const { return source_; }

  /// Call once every known key was read: any other key is an error.
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (used_.count(it.key()) == 0) fail(it.key(), "unknown field (see docs/scenarios.md)");
    }
  }

 private:
  bool take(const std::string& key) {
    used_.insert(key);
    return j_.contains(key) && !j_.at(key).is_null();
  }
  static std::string type_name(const json& v) { return v.type_name(); }

  const json& j_;
  std::string path_;
  const std::string& source_;
  std::set<std::string> used_;
};

ChannelNoise read_channel(Fields f, const std::string& unit, ChannelNoise c) {
  c.sigma = f.number("sigma_" + unit, c.sigma, 0.0, 1.0);
  c.quantum = f.number("quantum_" + unit, c.quantum, 0.0, 1.0);
  c.bias = f.number("bias_" + unit, c.bias, -1.0, 1.0);
  f.finish();
  return c;
}

TruckChannelSpec read_truck_channel(Fields f, const std::string& unit, TruckChannelSpec c) {
  c.sigma = f.number("sigma_" + unit, c.sigma, 0.0, 1.0);
  c.bias = f.number("bias_" + unit, c.bias, -1.0, 1.0);
  c.quantum = f.number("quantum_" + unit, c.quantum, 0.0, 1.0);
  if (f.has("rate_hz")) {
    c.rate_hz = f.number("rate_hz", c.rate_hz, 0.1, 1e5);
    c.rate_given = true;
  }
  c.latency_s = f.number("latency_s", c.latency_s, 0.0, 1.0);
  f.finish();
  return c;
}

// The truck's sensor set: each channel by its name with its unit (docs/scenarios.md).
TruckSensorSpec read_truck_sensors(Fields f, TruckSensorSpec t) {
  const auto channel = [&f](const char* name, const char* unit, TruckChannelSpec& c) {
    if (f.has(name)) c = read_truck_channel(f.object(name), unit, c);
  };
  channel("ride_height", "m", t.ride_height_m);
  channel("angular_rate", "radps", t.angular_rate_radps);
  channel("specific_force", "mps2", t.specific_force_mps2);
  channel("attitude", "rad", t.attitude_rad);
  channel("steering_wheel_angle", "rad", t.steering_wheel_angle_rad);
  channel("wheel_speed", "mps", t.wheel_speed_mps);
  channel("road_preview", "m", t.road_preview_m);
  t.semitrailer_imu = f.boolean("semitrailer_imu", t.semitrailer_imu);
  if (f.has("semitrailer_imu_rate_hz")) {
    t.semitrailer_imu_rate_hz = f.number("semitrailer_imu_rate_hz", t.semitrailer_imu_rate_hz, 0.1, 1e5);
    t.semitrailer_imu_rate_given = true;
  }
  f.finish();
  return t;
}

road::RoadEvent read_event(Fields f) {
  road::RoadEvent e;
  const std::string kind = f.text("kind", "bump", {"bump", "pothole", "step"});
  e.kind = kind == "bump" ? road::RoadEvent::Kind::Bump
                          : (kind == "pothole" ? road::RoadEvent::Kind::Pothole : road::RoadEvent::Kind::Step);
  const std::string track = f.text("track", "both", {"left", "right", "both"});
  e.track = track == "left" ? road::RoadEvent::Track::Left
                            : (track == "right" ? road::RoadEvent::Track::Right : road::RoadEvent::Track::Both);
  e.position_m = f.number("position_m", e.position_m, -1e6, 1e6);
  e.length_m = f.number("length_m", e.length_m, 1e-3, 1000.0);
  e.height_m = f.number("height_m", e.height_m, -0.5, 0.5);
  f.finish();
  return e;
}

// "plant" as an object: its model and the truck plant's loading and sensor calibration errors.
void read_plant(Fields f, Scenario& s, const std::vector<std::string>& plants) {
  s.plant = f.text("model", s.plant, plants);
  if (f.has("payload") && f.has("payload_fraction")) {
    f.fail("payload_fraction", "give either 'payload' or 'payload_fraction', not both");
  }
  if (f.has("payload")) {
    Fields p = f.object("payload");
    const auto opt = [&p](const char* key, double lo, double hi, std::optional<double>& into) {
      if (p.has(key)) into = p.number(key, 0.0, lo, hi);
    };
    // Ranges a payload can have on any semitrailer; the description's own limits (rated mass,
    // the bed's extent) are checked when the run resolves it (harness::resolve_payload).
    opt("mass_kg", 0.0, 1e5, s.payload.mass_kg);
    opt("cg_x_m", -100.0, 100.0, s.payload.cg_x_m);
    opt("cg_y_m", -5.0, 5.0, s.payload.cg_y_m);
    opt("cg_height_m", 0.0, 10.0, s.payload.cg_height_m);
    opt("roll_inertia_kgm2", 0.0, 1e8, s.payload.roll_inertia_kgm2);
    opt("pitch_inertia_kgm2", 0.0, 1e9, s.payload.pitch_inertia_kgm2);
    p.finish();
  }
  if (f.has("payload_fraction")) s.payload.fraction = f.number("payload_fraction", 1.0, 0.0, 10.0);
  if (f.has("ride_height_offset_error_m")) {
    const json& v = f.raw("ride_height_offset_error_m");
    const std::string path = f.child_path("ride_height_offset_error_m");
    constexpr double kMax_m = 0.2;  // the calibration record's own range (docs/calibration.md)
    const auto bad = [&](const std::string& where, const std::string& what) {
      throw ScenarioError(f.source() + ": " + where + ": " + what);
    };
    if (!v.is_array()) bad(path, "expected an array of 12 numbers or of {\"sensor\", \"offset_m\"} objects");
    s.ride_height_offset_error_m.fill(0.0);
    const bool numbers = std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_number(); });
    if (numbers) {
      if (v.size() != static_cast<std::size_t>(kRideHeightSensorCount)) {
        bad(path, "expected " + std::to_string(kRideHeightSensorCount) + " numbers (one per sensor), got " +
                      std::to_string(v.size()));
      }
      for (std::size_t k = 0; k < v.size(); ++k) {
        const double x = v[k].get<double>();
        if (!std::isfinite(x) || std::abs(x) > kMax_m) bad(path + "[" + std::to_string(k) + "]", "not within +-0.2 m");
        s.ride_height_offset_error_m[k] = x;
      }
    } else {
      for (std::size_t k = 0; k < v.size(); ++k) {
        Fields e(v[k], path + "[" + std::to_string(k) + "]", f.source());
        if (!e.has("sensor")) e.fail("sensor", "missing (0 .. 11: axle by axle, left before right)");
        const std::uint64_t i = e.integer("sensor", 0);
        if (i >= static_cast<std::uint64_t>(kRideHeightSensorCount)) e.fail("sensor", "must be 0 .. 11");
        s.ride_height_offset_error_m[i] = e.number("offset_m", 0.0, -kMax_m, kMax_m);
        e.finish();
      }
    }
  }
  f.finish();
}

void read_into(Scenario& s, const json& root, const std::string& source, const std::string& base_dir) {
  Fields top(root, "", source);
  s.name = top.text("name", s.name);
  s.duration_s = top.number("duration_s", s.duration_s, 0.01, 3600.0);
  const std::vector<std::string> plants = {"truck", "10dof", "8dof"};
  if (top.has("plant") && root.at("plant").is_object()) {
    read_plant(top.object("plant"), s, plants);
  } else {
    s.plant = top.text("plant", s.plant, plants);
  }
  s.plant_rate_hz = top.number("plant_rate_hz", s.plant_rate_hz, 100.0, 1e6);
  s.seed = top.integer("seed", s.seed);
  // The legacy plants have no bus profile (the seed's 1 kHz bench feed); the truck plant the
  // default one unless the file names another.
  s.bus_profile = s.plant == "truck" ? (s.bus_profile.empty() ? "j1939-500k" : s.bus_profile) : "";
  if (top.has("bus")) {
    Fields b = top.object("bus");
    if (b.has("profile")) {
      const std::vector<std::string> names = bus_profile_names();
      const std::string name = b.text("profile", "j1939-500k", names);
      if (s.plant != "truck") {
        b.fail("profile", "plant '" + s.plant + "' has no bus profile: the legacy plants send the seed's 1 kHz bench feed "
                          "(a bus profile needs plant 'truck')");
      }
      s.bus_profile = name;
    }
    b.finish();
  }

  if (top.has("speed")) {
    Fields sp = top.object("speed");
    if (sp.has("kmh") && sp.has("profile")) sp.fail("", "give either 'kmh' or 'profile', not both");
    if (sp.has("kmh")) {
      s.speed = {{0.0, sp.number("kmh", 80.0, 0.0, 200.0) * kKmhToMps}};
    } else if (sp.has("profile")) {
      const json& prof = sp.raw("profile");
      const std::string path = sp.child_path("profile");
      if (!prof.is_array() || prof.empty()) throw ScenarioError(source + ": " + path + ": expected a non-empty array");
      s.speed.clear();
      for (std::size_t k = 0; k < prof.size(); ++k) {
        Fields pt(prof[k], path + "[" + std::to_string(k) + "]", source);
        const double t = pt.number("t_s", 0.0, 0.0, 3600.0);
        const double v = pt.number("kmh", 0.0, 0.0, 200.0) * kKmhToMps;
        pt.finish();
        if (!s.speed.empty() && !(t > s.speed.back().t_s)) pt.fail("t_s", "times must increase strictly");
        s.speed.push_back({t, v});
      }
    }
    sp.finish();
  }

  if (top.has("manoeuvre")) {
    Fields m = top.object("manoeuvre");
    const std::string type = m.text("type", "double_lane_change",
                                    {"straight", "steady_turn", "single_lane_change", "double_lane_change", "steer_ramp",
                                     "j_turn", "fishhook", "steer_lane_change"});
    Manoeuvre& mv = s.manoeuvre;
    mv.kind = type == "straight"             ? Manoeuvre::Kind::kStraight
              : type == "steady_turn"        ? Manoeuvre::Kind::kSteadyTurn
              : type == "single_lane_change" ? Manoeuvre::Kind::kSingleLaneChange
              : type == "double_lane_change" ? Manoeuvre::Kind::kDoubleLaneChange
              : type == "steer_ramp"         ? Manoeuvre::Kind::kSteerRamp
              : type == "j_turn"             ? Manoeuvre::Kind::kJTurn
              : type == "fishhook"           ? Manoeuvre::Kind::kFishhook
                                             : Manoeuvre::Kind::kSteerLaneChange;
    mv.start_s = m.number("start_s", mv.start_s, 0.0, 3600.0);
    mv.period_s = m.number("period_s", mv.period_s, 0.1, 60.0);
    mv.gap_s = m.number("gap_s", mv.gap_s, 0.0, 60.0);
    mv.ramp_s = m.number("ramp_s", mv.ramp_s, 0.0, 60.0);
    mv.peak_mps2 = m.number("peak_mps2", mv.peak_mps2, -6.0, 6.0);
    // A heavy truck's steering wheel turns about 2.5 turns from the centre to each lock: 16 rad.
    mv.amplitude_rad = m.number("amplitude_rad", mv.amplitude_rad, -16.0, 16.0);
    mv.rate_radps = m.number("rate_radps", mv.rate_radps, 0.0, 30.0);
    mv.hold_s = m.number("hold_s", mv.hold_s, 0.0, 60.0);
    // The counter-steer's magnitude: the amplitude's unless given (NHTSA's fishhook is symmetric).
    mv.counter_amplitude_rad = m.number("counter_amplitude_rad", std::abs(mv.amplitude_rad), 0.0, 16.0);
    mv.sines = static_cast<int>(m.integer("sines", static_cast<std::uint64_t>(mv.sines)));
    if (mv.sines < 1 || mv.sines > 2) m.fail("sines", "must be 1 (single) or 2 (double), is " + std::to_string(mv.sines));
    const bool ramps = mv.kind == Manoeuvre::Kind::kSteerRamp || mv.kind == Manoeuvre::Kind::kJTurn ||
                       mv.kind == Manoeuvre::Kind::kFishhook;
    if (ramps && !(mv.rate_radps > 0.0)) m.fail("rate_radps", "a " + type + " needs a steering-wheel rate above 0");
    if (steering_driven(mv) && mv.amplitude_rad == 0.0) m.fail("amplitude_rad", "a " + type + " needs an amplitude other than 0");
    m.finish();
  }

  if (top.has("road")) {
    Fields r = top.object("road");
    const std::string type = r.text("type", "iso8608", {"iso8608", "csv", "flat"});
    s.road.kind = type == "iso8608" ? RoadSpec::Kind::kIso8608 : (type == "csv" ? RoadSpec::Kind::kCsv : RoadSpec::Kind::kFlat);
    if (r.has("class")) {
      const std::string cls = r.text("class", "C");
      try {
        s.road.road_class = road::parse_iso8608_class(cls);
      } catch (const std::exception&) {
        r.fail("class", "'" + cls + "' is not an ISO 8608 class (A to H)");
      }
    }
    s.road.seed = r.integer("seed", s.road.seed);
    if (r.has("path")) {
      const std::filesystem::path p(r.text("path", ""));
      s.road.csv_path = (p.is_absolute() || base_dir.empty()) ? p.string() : (std::filesystem::path(base_dir) / p).string();
    }
    if (s.road.kind == RoadSpec::Kind::kCsv && s.road.csv_path.empty()) r.fail("path", "a csv road needs a 'path'");
    // 30 % is beyond any public road (mountain passes reach 20-25 %) and far inside the statics.
    s.road.grade_pct = r.number("grade_pct", s.road.grade_pct, -30.0, 30.0);
    s.road.cross_slope_pct = r.number("cross_slope_pct", s.road.cross_slope_pct, -15.0, 15.0);
    if (r.has("events")) {
      const json& ev = r.raw("events");
      const std::string path = r.child_path("events");
      if (!ev.is_array()) throw ScenarioError(source + ": " + path + ": expected an array");
      for (std::size_t k = 0; k < ev.size(); ++k) s.road.events.push_back(read_event(Fields(ev[k], path + "[" + std::to_string(k) + "]", source)));
    }
    r.finish();
  }

  if (top.has("sensors")) {
    Fields se = top.object("sensors");
    s.sensors.rate_hz = se.number("rate_hz", s.sensors.rate_hz, 1.0, 1e5);
    s.sensors.noise_on = se.boolean("noise", s.sensors.noise_on);
    s.sensors.noise_scale = se.number("noise_scale", s.sensors.noise_scale, 0.0, 100.0);
    if (se.has("deflection")) s.sensors.deflection_m = read_channel(se.object("deflection"), "m", s.sensors.deflection_m);
    if (se.has("heave")) s.sensors.heave_m = read_channel(se.object("heave"), "m", s.sensors.heave_m);
    if (se.has("roll")) s.sensors.roll_rad = read_channel(se.object("roll"), "rad", s.sensors.roll_rad);
    if (se.has("lateral_accel"))
      s.sensors.lateral_accel_mps2 = read_channel(se.object("lateral_accel"), "mps2", s.sensors.lateral_accel_mps2);
    if (se.has("truck")) s.sensors.truck = read_truck_sensors(se.object("truck"), s.sensors.truck);
    se.finish();
  }

  if (top.has("observer")) {
    Fields o = top.object("observer");
    ObserverSpec& ob = s.observer;
    ob.rate_hz = o.number("rate_hz", ob.rate_hz, 10.0, 1e5);
    ob.bandwidth_hz = o.number("bandwidth_hz", ob.bandwidth_hz, 0.1, 1000.0);
    ob.damping = o.number("damping", ob.damping, 0.05, 10.0);
    ob.switching = o.text("switching", ob.switching, {"saturation", "sign"});
    ob.model = o.text("model", ob.model, {"8dof", "10dof", "pitch-ekf", "pitch-smo"});
    ob.ecu_estimator = o.text("ecu_estimator", ob.ecu_estimator, {"auto", "pitch-ekf", "pitch-smo", "seed-8dof"});
    ob.initial_deflection_error_m = o.number("initial_deflection_error_m", ob.initial_deflection_error_m, -0.2, 0.2);
    ob.initial_heave_error_m = o.number("initial_heave_error_m", ob.initial_heave_error_m, -0.2, 0.2);
    ob.initial_roll_error_rad = o.number("initial_roll_error_rad", ob.initial_roll_error_rad, -0.2, 0.2);
    o.finish();
  }

  if (top.has("rollover")) {
    // Names are the firmware's (harness::ecu_config_for checks them): here, numbers only.
    const json& raw = root.at("rollover");
    Fields r = top.object("rollover");
    for (auto it = raw.begin(); it != raw.end(); ++it) {
      s.rollover.emplace_back(it.key(), r.number(it.key(), 0.0, -1e6, 1e6));
    }
    r.finish();
  }

  if (top.has("vehicle")) {
    Fields v = top.object("vehicle");
    s.vehicle.parameter_error_pct = v.number("parameter_error_pct", s.vehicle.parameter_error_pct, 0.0, 50.0);
    s.vehicle.seed = v.integer("seed", s.vehicle.seed);
    v.finish();
  }

  if (top.has("output")) {
    Fields out = top.object("output");
    s.output_rate_hz = out.number("rate_hz", s.output_rate_hz, 0.1, 1e5);
    s.metrics_start_s = out.number("metrics_start_s", s.metrics_start_s, 0.0, 3600.0);
    out.finish();
  }
  top.finish();

  // Cross-field checks, named after the field a user would change.
  if (s.sensors.rate_hz > s.observer.rate_hz) top.fail("sensors.rate_hz", "sensors cannot sample faster than the observer runs");
  if (s.plant_rate_hz < s.observer.rate_hz) top.fail("plant_rate_hz", "the plant must run at least as fast as the observer");
  const double ratio = s.plant_rate_hz / s.observer.rate_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9) top.fail("plant_rate_hz", "must be a whole multiple of observer.rate_hz");
  if (s.metrics_start_s >= s.duration_s) top.fail("output.metrics_start_s", "must be before duration_s");
}

// Byte offset -> "line L, column C" for nlohmann's parse errors.
std::string position_of(const std::string& text, std::size_t byte) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

}  // namespace

std::vector<std::string> builtin_scenario_names() { return {"default"}; }

Scenario builtin_scenario(const std::string& name) {
  if (name == "default") return Scenario{};
  std::string list;
  for (const auto& n : builtin_scenario_names()) list += (list.empty() ? "" : ", ") + n;
  throw ScenarioError("unknown scenario '" + name + "' (built in: " + list + "; or give a path to a .json file)");
}

Scenario parse_scenario(const std::string& text, const std::string& source, const std::string& base_dir) {
  json root;
  try {
    root = json::parse(text, nullptr, /*allow_exceptions=*/true, /*ignore_comments=*/true);
  } catch (const json::parse_error& e) {
    throw ScenarioError(source + ": " + position_of(text, e.byte == 0 ? 0 : e.byte - 1) + ": not valid JSON (" +
                        std::string(e.what()).substr(std::string(e.what()).find(':') + 2) + ")");
  } catch (const json::exception& e) {
    // Not a syntax error but still the text's fault, e.g. a number too large for a double
    // (out_of_range 406): the message without nlohmann's "[json.exception...] " prefix.
    const std::string what = e.what();
    const std::size_t prefix = what.find("] ");
    throw ScenarioError(source + ": not valid JSON (" + (prefix == std::string::npos ? what : what.substr(prefix + 2)) + ")");
  }
  Scenario s{};
  read_into(s, root, source, base_dir);
  return s;
}

Scenario load_scenario_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // An ifstream opens a folder and fails only on the first read, with a message about a
  // filebuf ("basic_filebuf::underflow"): say what it is instead.
  if (fs::is_directory(path, ec)) throw ScenarioError(path + ": is a folder, not a scenario file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open the scenario file");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw ScenarioError(path + ": read error");
  const std::string dir = fs::path(path).parent_path().string();
  Scenario s = parse_scenario(buf.str(), path, dir);
  s.source = path;
  // The rule is "relative to the scenario file's folder" (it always was for files written by
  // hand); scenario.json files written by wheelload-sim before it wrote file-relative paths hold
  // a path relative to the working directory of that run. Keep those working, with a warning.
  if (s.road.kind == RoadSpec::Kind::kCsv && !dir.empty()) {
    const json root = json::parse(buf.str(), nullptr, false, true);
    const std::string written = root.at("road").at("path").get<std::string>();
    if (fs::path(written).is_relative() && !fs::exists(s.road.csv_path, ec) && fs::is_regular_file(written, ec)) {
      s.load_warnings.push_back(path + ": road.path: '" + written + "' is not there relative to the scenario file (" +
                                s.road.csv_path + "); using it relative to the working directory, as before; write "
                                "paths relative to the scenario file's folder");
      s.road.csv_path = written;
    }
  }
  return s;
}

std::string scenario_to_json(const Scenario& s, const std::string& written_to_dir) {
  json j;
  j["name"] = s.name;
  j["duration_s"] = s.duration_s;
  if (s.payload.given() || std::any_of(s.ride_height_offset_error_m.begin(), s.ride_height_offset_error_m.end(),
                                       [](double x) { return x != 0.0; })) {
    json plant = {{"model", s.plant}};
    if (s.payload.fraction) {
      plant["payload_fraction"] = *s.payload.fraction;
    } else if (s.payload.given()) {
      json p = json::object();
      const auto put = [&p](const char* key, const std::optional<double>& v) {
        if (v) p[key] = *v;
      };
      put("mass_kg", s.payload.mass_kg);
      put("cg_x_m", s.payload.cg_x_m);
      put("cg_y_m", s.payload.cg_y_m);
      put("cg_height_m", s.payload.cg_height_m);
      put("roll_inertia_kgm2", s.payload.roll_inertia_kgm2);
      put("pitch_inertia_kgm2", s.payload.pitch_inertia_kgm2);
      plant["payload"] = p;
    }
    plant["ride_height_offset_error_m"] = s.ride_height_offset_error_m;
    j["plant"] = plant;
  } else {
    j["plant"] = s.plant;  // the short form, as scenario files have always had it
  }
  j["plant_rate_hz"] = s.plant_rate_hz;
  if (!s.bus_profile.empty()) j["bus"] = {{"profile", s.bus_profile}};
  if (!s.rollover.empty()) {
    json r = json::object();
    for (const auto& [name, value] : s.rollover) r[name] = value;
    j["rollover"] = r;
  }
  j["seed"] = s.seed;
  json prof = json::array();
  for (const auto& p : s.speed) prof.push_back({{"t_s", p.t_s}, {"kmh", p.speed_mps / kKmhToMps}});
  j["speed"] = {{"profile", prof}};
  static const char* kinds[] = {"straight",   "steady_turn", "single_lane_change", "double_lane_change",
                                "steer_ramp", "j_turn",      "fishhook",           "steer_lane_change"};
  j["manoeuvre"] = {{"type", kinds[static_cast<int>(s.manoeuvre.kind)]}, {"start_s", s.manoeuvre.start_s},
                    {"period_s", s.manoeuvre.period_s}, {"gap_s", s.manoeuvre.gap_s},
                    {"ramp_s", s.manoeuvre.ramp_s}, {"peak_mps2", s.manoeuvre.peak_mps2}};
  // The steering fields only where they mean something (an a_y-driven scenario's file is as before).
  if (steering_driven(s.manoeuvre)) {
    json& m = j["manoeuvre"];
    m["amplitude_rad"] = s.manoeuvre.amplitude_rad;
    m["rate_radps"] = s.manoeuvre.rate_radps;
    m["hold_s"] = s.manoeuvre.hold_s;
    m["counter_amplitude_rad"] = s.manoeuvre.counter_amplitude_rad;
    m["sines"] = s.manoeuvre.sines;
  }
  static const char* road_kinds[] = {"iso8608", "csv", "flat"};
  json road = {{"type", road_kinds[static_cast<int>(s.road.kind)]},
               {"class", std::string(1, static_cast<char>('A' + static_cast<int>(s.road.road_class)))},
               {"seed", s.road.seed},
               {"grade_pct", s.road.grade_pct},
               {"cross_slope_pct", s.road.cross_slope_pct}};
  if (!s.road.csv_path.empty()) {
    // Written so that it resolves from the written file, whatever the working directory of the
    // next run: relative to its folder, or absolute.
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path written = fs::absolute(s.road.csv_path, ec);
    if (ec) written = s.road.csv_path;
    if (!ec && !written_to_dir.empty()) {
      // Links resolved on both sides, so that ".." in the relative path (resolved physically by
      // the next run) leads to the same file.
      const fs::path abs = fs::weakly_canonical(written, ec);
      const fs::path dir = ec ? fs::path() : fs::weakly_canonical(fs::absolute(written_to_dir, ec), ec);
      const fs::path rel = ec ? fs::path() : abs.lexically_relative(dir);
      if (!rel.empty()) written = rel;
    }
    road["path"] = written.generic_string();
  }
  json events = json::array();
  for (const auto& e : s.road.events) {
    static const char* ek[] = {"bump", "pothole", "step"};
    static const char* et[] = {"left", "right", "both"};
    events.push_back({{"kind", ek[static_cast<int>(e.kind)]}, {"track", et[static_cast<int>(e.track)]},
                      {"position_m", e.position_m}, {"length_m", e.length_m}, {"height_m", e.height_m}});
  }
  road["events"] = events;
  j["road"] = road;
  const auto ch = [](const ChannelNoise& c, const std::string& u) {
    return json{{"sigma_" + u, c.sigma}, {"quantum_" + u, c.quantum}, {"bias_" + u, c.bias}};
  };
  // A rate the bus profile sets is left out (written, it would pin the rate against a later
  // --bus-profile).
  const auto tch = [](const TruckChannelSpec& c, const std::string& u) {
    json o{{"sigma_" + u, c.sigma}, {"bias_" + u, c.bias}, {"quantum_" + u, c.quantum}, {"latency_s", c.latency_s}};
    if (c.rate_given) o["rate_hz"] = c.rate_hz;
    return o;
  };
  const TruckSensorSpec& t = s.sensors.truck;
  json truck = {{"ride_height", tch(t.ride_height_m, "m")},
                      {"angular_rate", tch(t.angular_rate_radps, "radps")},
                      {"specific_force", tch(t.specific_force_mps2, "mps2")},
                      {"attitude", tch(t.attitude_rad, "rad")},
                      {"steering_wheel_angle", tch(t.steering_wheel_angle_rad, "rad")},
                      {"wheel_speed", tch(t.wheel_speed_mps, "mps")},
                      {"road_preview", tch(t.road_preview_m, "m")},
                      {"semitrailer_imu", t.semitrailer_imu}};
  if (t.semitrailer_imu_rate_given) truck["semitrailer_imu_rate_hz"] = t.semitrailer_imu_rate_hz;
  j["sensors"] = {{"rate_hz", s.sensors.rate_hz},
                  {"noise", s.sensors.noise_on},
                  {"noise_scale", s.sensors.noise_scale},
                  {"deflection", ch(s.sensors.deflection_m, "m")},
                  {"heave", ch(s.sensors.heave_m, "m")},
                  {"roll", ch(s.sensors.roll_rad, "rad")},
                  {"lateral_accel", ch(s.sensors.lateral_accel_mps2, "mps2")},
                  {"truck", truck}};
  j["observer"] = {{"rate_hz", s.observer.rate_hz},
                   {"bandwidth_hz", s.observer.bandwidth_hz},
                   {"damping", s.observer.damping},
                   {"switching", s.observer.switching},
                   {"model", s.observer.model},
                   {"initial_deflection_error_m", s.observer.initial_deflection_error_m},
                   {"initial_heave_error_m", s.observer.initial_heave_error_m},
                   {"initial_roll_error_rad", s.observer.initial_roll_error_rad}};
  j["vehicle"] = {{"parameter_error_pct", s.vehicle.parameter_error_pct}, {"seed", s.vehicle.seed}};
  j["output"] = {{"rate_hz", s.output_rate_hz}, {"metrics_start_s", s.metrics_start_s}};
  return j.dump(2) + "\n";
}

std::vector<std::string> bus_profile_names() {
  // The names of protocol::bus_profile() (bus_profiles.hpp; test_scenario checks they agree).
  return {"j1939-500k", "j1939-250k", "j1939-fd"};
}

void set_bus_profile(Scenario& s, const std::string& name, const std::string& option) {
  const std::vector<std::string> names = bus_profile_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    throw ScenarioError(option + ": '" + name + "' is not a bus profile (j1939-500k, j1939-250k, j1939-fd)");
  }
  if (s.plant != "truck") {
    throw ScenarioError(option + ": plant '" + s.plant +
                        "' has no bus profile: the legacy plants send the seed's 1 kHz bench feed (a bus profile needs plant 'truck')");
  }
  s.bus_profile = name;
}

double speed_mps(const std::vector<SpeedPoint>& speed, double t_s) {
  if (speed.empty()) return 0.0;
  if (t_s <= speed.front().t_s) return speed.front().speed_mps;
  for (std::size_t k = 1; k < speed.size(); ++k) {
    if (t_s < speed[k].t_s) {
      const double f = (t_s - speed[k - 1].t_s) / (speed[k].t_s - speed[k - 1].t_s);
      return speed[k - 1].speed_mps + f * (speed[k].speed_mps - speed[k - 1].speed_mps);
    }
  }
  return speed.back().speed_mps;
}

double distance_m(const std::vector<SpeedPoint>& speed, double t_s) {
  if (speed.empty() || t_s <= 0.0) return 0.0;
  // Before the first point the first speed holds; each segment is a trapezoid; after the last
  // point the last speed holds.
  double x = 0.0, t = 0.0;
  for (std::size_t k = 0; k <= speed.size(); ++k) {
    const double seg_end = k < speed.size() ? speed[k].t_s : t_s;
    const double t1 = std::min(seg_end, t_s);
    if (t1 > t) x += 0.5 * (speed_mps(speed, t) + speed_mps(speed, t1)) * (t1 - t);
    t = std::max(t, t1);
    if (t >= t_s) break;
  }
  return x;
}

bool steering_driven(const Manoeuvre& m) {
  switch (m.kind) {
    case Manoeuvre::Kind::kSteerRamp:
    case Manoeuvre::Kind::kJTurn:
    case Manoeuvre::Kind::kFishhook:
    case Manoeuvre::Kind::kSteerLaneChange:
      return true;
    default:
      return false;
  }
}

namespace {
/// From `from` toward `to` at `rate` (> 0) over time t >= 0, then held at `to`.
double ramp_to(double from, double to, double rate, double t) {
  const double travel = std::abs(to - from);
  if (t <= 0.0) return from;
  if (rate * t >= travel) return to;
  return from + (to > from ? 1.0 : -1.0) * rate * t;
}
}  // namespace

double steering_wheel_angle_rad(const Manoeuvre& m, double t_s) {
  const double t = t_s - m.start_s;
  if (t <= 0.0) return 0.0;
  switch (m.kind) {
    case Manoeuvre::Kind::kSteerRamp:
    case Manoeuvre::Kind::kJTurn:
      return ramp_to(0.0, m.amplitude_rad, m.rate_radps, t);
    case Manoeuvre::Kind::kFishhook: {
      const double first_s = std::abs(m.amplitude_rad) / m.rate_radps;
      if (t < first_s + m.hold_s) return ramp_to(0.0, m.amplitude_rad, m.rate_radps, t);
      const double counter = (m.amplitude_rad > 0.0 ? -1.0 : 1.0) * m.counter_amplitude_rad;
      return ramp_to(m.amplitude_rad, counter, m.rate_radps, t - first_s - m.hold_s);
    }
    case Manoeuvre::Kind::kSteerLaneChange: {
      if (t < m.period_s) return m.amplitude_rad * std::sin(2.0 * kPi * t / m.period_s);
      const double t2 = t - m.period_s - m.gap_s;  // back to the original lane: the mirror image
      if (m.sines == 2 && t2 > 0.0 && t2 < m.period_s) return -m.amplitude_rad * std::sin(2.0 * kPi * t2 / m.period_s);
      return 0.0;
    }
    default:
      return 0.0;
  }
}

double lateral_accel_mps2(const Manoeuvre& m, double t_s) {
  if (steering_driven(m)) return std::numeric_limits<double>::quiet_NaN();
  const double t = t_s - m.start_s;
  switch (m.kind) {
    case Manoeuvre::Kind::kStraight:
      return 0.0;
    case Manoeuvre::Kind::kSteadyTurn:
      if (t <= 0.0) return 0.0;
      return m.ramp_s > 0.0 && t < m.ramp_s ? m.peak_mps2 * t / m.ramp_s : m.peak_mps2;
    case Manoeuvre::Kind::kSingleLaneChange:
      return (t > 0.0 && t < m.period_s) ? m.peak_mps2 * std::sin(2.0 * kPi * t / m.period_s) : 0.0;
    case Manoeuvre::Kind::kDoubleLaneChange: {
      if (t > 0.0 && t < m.period_s) return m.peak_mps2 * std::sin(2.0 * kPi * t / m.period_s);
      const double t2 = t - m.period_s - m.gap_s;  // back to the original lane: the mirror image
      if (t2 > 0.0 && t2 < m.period_s) return -m.peak_mps2 * std::sin(2.0 * kPi * t2 / m.period_s);
      return 0.0;
    }
    case Manoeuvre::Kind::kSteerRamp:  // the steering-driven kinds returned NaN above
    case Manoeuvre::Kind::kJTurn:
    case Manoeuvre::Kind::kFishhook:
    case Manoeuvre::Kind::kSteerLaneChange:
      break;
  }
  return 0.0;
}

}  // namespace wheelload::scenario
