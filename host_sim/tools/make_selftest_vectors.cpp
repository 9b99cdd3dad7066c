// wheelload-selftest-vectors: writes the recorded sensor sequence and the double-precision
// reference results that the on-target self-test (tests/target/ecu_selftest.cpp) replays.
//
//   wheelload-selftest-vectors [--start S] [--duration S] (--out FILE | --check FILE)
//
// It runs a slice of the built-in `default` scenario through the harness (plant, road, sensors),
// puts each sample on an in-memory bus as the vehicle's sensor nodes do, ticks a
// double-precision EcuApp<double> on it, and records every sensor frame and every load frame
// pair the ECU sends. --check compares a committed header with what would be written now
// (ctest selftest_vectors_current); exit status 1 and the first differing line if it is stale.
//
// The slice starts mid-scenario (default 7.2 s, just before the double lane change at 8 s, so
// the lateral acceleration path is exercised) and the ECU starts cold there: the first ~0.5 s
// fill its preview road (the rearmost axle is 8.94 m behind the front axle, the sensor 2 m
// ahead), the payload is learnt (0.3 s), then it estimates. (A cold start inside the lane
// change, as before issue 15, keeps the payload learning through the manoeuvre: no valid loads
// in a 1.3 s slice.)
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "wheelload/app/ecu_app.hpp"
#include "wheelload/hal/memory/memory_can_bus.hpp"
#include "wheelload/harness/sensor_nodes.hpp"
#include "wheelload/harness/simulation.hpp"
#include "wheelload/observer/vehicle_model.hpp"
#include "wheelload/observer/vehicle_params.hpp"
#include "wheelload/protocol/codec.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace {

using namespace wheelload;
using protocol::MessageId;

// The header packs a frame's message index into the low 5 bits of a byte and the ticks since the
// previous frame into the top 3 (see the header's own comment).
constexpr unsigned kMessageBits = 5;
constexpr unsigned kMaxTickAdvance = 255;  // one byte: the profiles' 100 Hz frames come 10 ticks apart

struct SensorFrame {
  long long tick;
  MessageId message;
  std::array<std::uint8_t, 8> data;
};

struct HostLoads {
  long long tick;
  std::array<std::uint8_t, 8> loads_a;
  std::array<std::uint8_t, 8> loads_b;
  std::array<double, 6> load_N;
  bool valid;
};

// Records the slice: sensor frames in, load frames (and the loads behind them) out.
class Recorder final : public harness::Estimator {
 public:
  Recorder(const scenario::Scenario& s, const observer::VehicleParams& p, long long first_step, long long ticks)
      : hub_(2, 256),
        config_(harness::ecu_config_for(s)),
        app_(config_, p, hub_.node(kEcu)),
        first_step_(first_step),
        ticks_(ticks),
        steps_10ms_(std::max(1LL, static_cast<long long>(std::llround(0.01 * s.observer.rate_hz)))),
        profile_(s.bus_profile) {}

  std::string name() const override { return "selftest-recorder"; }
  void start(const harness::SensorSample&) override {}
  void update(const harness::SensorSample&, double) override {}

  harness::Estimate estimate(const harness::SensorSample& now) override {
    harness::Estimate e;
    e.fresh = false;
    e.valid = false;
    const long long tick = now.step - first_step_;
    if (tick < 0 || tick >= ticks_) return e;
    const auto t_us = static_cast<std::uint64_t>(std::llround(now.t_s * 1e6));
    if (tick == 0) start_us_ = t_us;
    hub_.set_time_us(t_us);
    send_sample(now, tick);
    app_.tick(t_us);
    hal::CanFrame f;
    std::array<std::uint8_t, 8> loads_a{};
    bool have_a = false;
    while (hub_.node(kHarness).receive(f) == hal::CanStatus::kOk) {
      const MessageId id = protocol::find_message(protocol::pgn_of(f.id));
      if (id == protocol::kMsgLoadsA) {
        std::copy(f.data, f.data + 8, loads_a.begin());
        have_a = true;
      } else if (id == protocol::kMsgLoadsB) {
        if (!have_a) throw std::runtime_error("WL_LOADS_B without WL_LOADS_A in the same tick");
        HostLoads h;
        h.tick = tick;
        h.loads_a = loads_a;
        std::copy(f.data, f.data + 8, h.loads_b.begin());
        for (int i = 0; i < 6; ++i) h.load_N[i] = app_.loads().load_N[i];
        h.valid = app_.loads_valid();
        loads_.push_back(h);
      }
    }
    return e;
  }

  const std::vector<SensorFrame>& frames() const { return frames_; }
  const std::vector<HostLoads>& loads() const { return loads_; }
  const app::EcuConfig& config() const { return config_; }
  const app::EcuCounters& counters() const { return app_.counters(); }
  std::uint64_t start_us() const { return start_us_; }

 private:
  // The frames of one sample as the truck's sensor nodes send them (harness/sensor_nodes.hpp),
  // recorded in their bus order.
  void send_sample(const harness::SensorSample& s, long long tick) {
    harness::SensorNodeOptions o;
    o.steps_per_10ms = steps_10ms_;
    // The nodes at the scenario's bus profile rates, as the harness sends them (bus_estimator.cpp).
    if (!profile_.empty()) {
      o.profile = harness::profile_inputs(profile_);
      o.suspension = config_.estimator == app::EstimatorKind::kSeed8Dof;
    }
    const harness::SensorFrames sent = harness::sensor_frames(s, o);
    for (std::size_t i = 0; i < sent.size(); ++i) {
      const hal::CanFrame& f = sent.frame[i];
      const protocol::MessageDef& m = protocol::kMessages[sent.message[i]];
      // The self-test rebuilds the identifier from the table: it must be the default one.
      if (f.id != protocol::make_j1939_id(m.priority, m.pgn, m.default_source) || !f.extended || f.dlc != m.dlc) {
        throw std::runtime_error("sensor frame not from its table defaults");
      }
      if (hub_.node(kHarness).send(f) != hal::CanStatus::kOk) throw std::runtime_error("in-memory bus refused a frame");
      SensorFrame r;
      r.tick = tick;
      r.message = sent.message[i];
      std::copy(f.data, f.data + 8, r.data.begin());
      frames_.push_back(r);
    }
  }

  static constexpr std::size_t kHarness = 0, kEcu = 1;
  hal::memory::MemoryCanBus hub_;
  app::EcuConfig config_;
  app::EcuApp<double> app_;
  long long first_step_, ticks_, steps_10ms_;
  std::string profile_;  ///< the scenario's bus profile (empty: the 1 kHz bench feed)
  std::uint64_t start_us_ = 0;
  std::vector<SensorFrame> frames_;
  std::vector<HostLoads> loads_;
};

// 9 significant digits: a float prints and parses back to the same bits.
std::string f32(double v) {
  std::string s = fmt::format("{:.9g}", static_cast<float>(v));
  if (s.find_first_of(".e") == std::string::npos) s += ".0";  // "2" is an int literal, "2.0f" a float
  return s + "f";
}
// A float setting as it is (no implicit promotion: clang's -Wdouble-promotion).
std::string f32(float v) { return f32(static_cast<double>(v)); }

std::string bytes(const std::array<std::uint8_t, 8>& d) {
  std::string s = "{";
  for (int b = 0; b < 8; ++b) s += fmt::format("{}0x{:02X}", b ? "," : "", d[b]);
  return s + "}";
}

std::string header(const Recorder& r, double start_s, double duration_s, long long ticks) {
  const observer::VehicleModel<double, 1> model(observer::reference_vehicle());
  const app::EcuConfig& c = r.config();
  std::ostringstream o;
  o << "// Generated by wheelload-selftest-vectors (host_sim/tools/make_selftest_vectors.cpp): do not edit.\n"
       "// Regenerate with: cmake --build <host build> --target selftest-vectors\n"
       "// ctest selftest_vectors_current (host build) fails when this file is not what the tool writes now.\n"
       "//\n"
    << fmt::format("// Scenario `default`, {:.3f} s to {:.3f} s of sim time ({} ticks of {} us): {} sensor frames\n",
                   start_s, start_s + duration_s, ticks, c.tick_us, r.frames().size())
    << fmt::format("// in, {} WL_LOADS_A/B pairs out of a double-precision EcuApp<double> on the host\n",
                   r.loads().size())
    << fmt::format("// ({} with valid loads; the first ones are not-available while the preview road fills).\n",
                   std::count_if(r.loads().begin(), r.loads().end(), [](const HostLoads& h) { return h.valid; }))
    << "#pragma once\n"
       "#include <cstdint>\n"
       "\n"
       "#include \"wheelload/app/ecu_app.hpp\"\n"
       "\n"
       "namespace wheelload::selftest {\n"
       "\n"
    << fmt::format("inline constexpr std::uint64_t kStartUs = {};  ///< time of tick 0 (scenario time)\n", r.start_us())
    << fmt::format("inline constexpr std::uint32_t kTickUs = {};\n", c.tick_us)
    << fmt::format("inline constexpr std::uint32_t kTickCount = {};\n", ticks)
    << "\n"
       "/// One sensor frame, 10 bytes: `code` holds the protocol::MessageId in its low bits (the\n"
       "/// identifier, DLC and flags are that message's table defaults), `advance` how many ticks after\n"
       "/// the previous frame's tick this one arrives (the first frame counts from tick 0).\n"
       "struct SensorFrame {\n"
       "  std::uint8_t code;\n"
       "  std::uint8_t advance;\n"
       "  std::uint8_t data[8];\n"
       "};\n"
    << fmt::format("inline constexpr unsigned kMessageBits = {};\n", kMessageBits)
    << "inline constexpr std::uint8_t kMessageMask = (1u << kMessageBits) - 1u;\n"
    << fmt::format("inline constexpr std::uint32_t kSensorFrameCount = {};\n", r.frames().size())
    << "inline constexpr SensorFrame kSensorFrames[kSensorFrameCount] = {\n";
  long long previous_tick = 0;
  for (const SensorFrame& f : r.frames()) {
    const long long advance = f.tick - previous_tick;
    if (advance < 0 || advance > kMaxTickAdvance) throw std::runtime_error("gap between sensor frames too long to pack");
    previous_tick = f.tick;
    const unsigned code = static_cast<unsigned>(f.message);
    o << fmt::format("    {{0x{:02X},{},{}}},\n", code, advance, bytes(f.data));
  }
  o << "};\n"
       "\n"
       "/// What the host's EcuApp<double> sent at one output period: the data of its WL_LOADS_A and\n"
       "/// WL_LOADS_B frames, and the loads behind them (its double results, rounded to float).\n"
       "struct HostLoads {\n"
       "  std::uint16_t tick;\n"
       "  bool valid;  ///< the frames carry loads (else not available)\n"
       "  std::uint8_t loads_a[8];\n"
       "  std::uint8_t loads_b[8];\n"
       "  float load_N[6];\n"
       "};\n"
    << fmt::format("inline constexpr std::uint32_t kHostLoadsCount = {};\n", r.loads().size())
    << "inline constexpr HostLoads kHostLoads[kHostLoadsCount] = {\n";
  for (const HostLoads& h : r.loads()) {
    o << fmt::format("    {{{}, {}, {}, {}, {{", h.tick, h.valid ? "true" : "false", bytes(h.loads_a), bytes(h.loads_b));
    for (int i = 0; i < 6; ++i) o << (i ? ", " : "") << f32(h.load_N[i]);
    o << "}},\n";
  }
  o << "};\n"
       "\n"
       "/// Static tyre loads of the reference vehicle (N), the scale of the error figures.\n"
       "inline constexpr float kStaticLoad_N[6] = {";
  for (int i = 0; i < 6; ++i) o << (i ? ", " : "") << f32(model.static_load_N(i));
  o << "};\n"
       "\n"
       "/// The ECU configuration the host ran (harness::ecu_config_for(default)).\n"
       "inline app::EcuConfig ecu_config() {\n"
       "  app::EcuConfig c = app::default_ecu_config();\n"
    << fmt::format("  c.tick_us = {};\n", c.tick_us)
    << fmt::format("  c.max_frames_per_receive = {};\n", c.max_frames_per_receive)
    << fmt::format("  c.sync_to_sensor = {};\n", c.sync_to_sensor ? "true" : "false")
    << fmt::format("  c.road_mode = app::RoadMode::{};\n", c.road_mode == app::RoadMode::kPreview ? "kPreview" : "kPerWheel")
    << fmt::format("  c.preview_distance_m = {};\n", f32(c.preview_distance_m))
    << fmt::format("  c.deflection_timeout_us = {};\n", c.deflection_timeout_us)
    << fmt::format("  c.road_timeout_us = {};\n", c.road_timeout_us)
    << fmt::format("  c.lateral_timeout_us = {};\n", c.lateral_timeout_us)
    << fmt::format("  c.speed_timeout_us = {};\n", c.speed_timeout_us)
    << fmt::format("  c.own_source = 0x{:02X};\n", c.own_source)
    << fmt::format("  c.bandwidth_hz = {};\n", f32(c.bandwidth_hz))
    << fmt::format("  c.damping = {};\n", f32(c.damping))
    << fmt::format("  c.switching = observer::SwitchFunction::{};\n",
                   c.switching == observer::SwitchFunction::kSign ? "kSign" : "kSaturation")
    << fmt::format("  c.deflection_band_m = {};\n", f32(c.deflection_band_m))
    << fmt::format("  c.heave_band_m = {};\n", f32(c.heave_band_m))
    << fmt::format("  c.roll_band_rad = {};\n", f32(c.roll_band_rad))
    << fmt::format("  c.converged_dwell_steps = {};\n", c.converged_dwell_steps)
    << fmt::format("  c.start_offset_deflection_m = {};\n", f32(c.start_offset_deflection_m))
    << fmt::format("  c.start_offset_heave_m = {};\n", f32(c.start_offset_heave_m))
    << fmt::format("  c.start_offset_roll_rad = {};\n", f32(c.start_offset_roll_rad))
    << fmt::format("  c.estimator = app::EstimatorKind::{};\n",
                   c.estimator == app::EstimatorKind::kSeed8Dof
                       ? "kSeed8Dof"
                       : (c.estimator == app::EstimatorKind::kPitchSlidingMode ? "kPitchSlidingMode" : "kPitchKalman"))
    << fmt::format("  c.semitrailer_imu = {};\n", c.semitrailer_imu ? "true" : "false")
    << fmt::format("  c.ride_height_sigma_m = {};\n", f32(c.ride_height_sigma_m))
    << fmt::format("  c.gyro_sigma_radps = {};\n", f32(c.gyro_sigma_radps))
    << fmt::format("  c.accel_sigma_mps2 = {};\n", f32(c.accel_sigma_mps2))
    // The bus profile's periods, timeouts and the sensors' latencies (ecu_config_for() sets them
    // from the scenario's profile: the estimator's corrections depend on every one).
    << fmt::format("  c.bus_profile = static_cast<protocol::BusProfileId>({});\n", static_cast<int>(c.bus_profile))
    << fmt::format("  c.ride_height_period_us = {};\n", c.ride_height_period_us)
    << fmt::format("  c.tractor_rate_period_us = {};\n", c.tractor_rate_period_us)
    << fmt::format("  c.tractor_accel_period_us = {};\n", c.tractor_accel_period_us)
    << fmt::format("  c.trailer_imu_period_us = {};\n", c.trailer_imu_period_us)
    << fmt::format("  c.road_period_us = {};\n", c.road_period_us)
    << fmt::format("  c.ride_height_timeout_us = {};\n", c.ride_height_timeout_us)
    << fmt::format("  c.imu_timeout_us = {};\n", c.imu_timeout_us)
    << fmt::format("  c.ride_height_latency_us = {};\n", c.ride_height_latency_us)
    << fmt::format("  c.imu_latency_us = {};\n", c.imu_latency_us)
    << fmt::format("  c.road_latency_us = {};\n", c.road_latency_us)
    << fmt::format("  c.fd_average_samples = {};\n", c.fd_average_samples)
    << fmt::format("  c.stuck_timeout_us = {};\n", c.stuck_timeout_us)
    << fmt::format("  c.periodic_diagnostics = {};\n", c.periodic_diagnostics ? "true" : "false")
    << "  return c;\n"
       "}\n"
       "\n"
       "}  // namespace wheelload::selftest\n";
  return o.str();
}

// The allow-lists are the only part of EcuConfig the header does not spell out: it relies on
// default_ecu_config() for them, so they must be what the harness uses.
void check_allow_lists(const app::EcuConfig& c) {
  const app::EcuConfig d = app::default_ecu_config();
  for (int m = 0; m < protocol::kMessageCount; ++m) {
    bool same = c.allowed_count[m] == d.allowed_count[m];
    for (int k = 0; k < 4 && same; ++k) same = c.allowed_sources[m][k] == d.allowed_sources[m][k];
    if (!same) throw std::runtime_error("ecu_config_for() changed an allow-list: teach the generator to write it");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"Writes tests/target/selftest_vectors.hpp: the self-test's recorded sensor frames and the host's "
               "double-precision load frames for them"};
  double start_s = 7.2;
  // 2.5 s: the pitch estimator needs 0.49 s of road under every real axle and the payload's
  // learning interval before its first valid loads; the rest, the lane change's first half, is
  // compared.
  double duration_s = 2.5;
  std::string out_path, check_path;
  cli.add_option("--start", start_s, "slice start in the default scenario (s)")->capture_default_str();
  cli.add_option("--duration", duration_s, "slice length (s)")->check(CLI::Range(0.05, 5.0))->capture_default_str();
  auto* out = cli.add_option("--out", out_path, "write the header here");
  auto* check = cli.add_option("--check", check_path, "compare this header with what would be written; exit 1 if it differs");
  out->excludes(check);
  CLI11_PARSE(cli, argc, argv);
  if (out_path.empty() && check_path.empty()) {
    std::cerr << "wheelload-selftest-vectors: give --out FILE or --check FILE\n";
    return 2;
  }

  try {
    scenario::Scenario s = scenario::builtin_scenario("default");
    // The road is a sum of fixed components, so a shorter run sees the same road; stop at the
    // slice's end instead of simulating all 30 s.
    s.duration_s = start_s + duration_s;
    const double dt = 1.0 / s.observer.rate_hz;
    const auto first_step = static_cast<long long>(std::llround(start_s / dt));
    const auto ticks = static_cast<long long>(std::llround(duration_s / dt));
    const observer::VehicleParams params = observer::reference_vehicle();
    Recorder recorder(s, params, first_step, ticks);
    check_allow_lists(recorder.config());
    harness::run(s, params, recorder);
    if (recorder.counters().rejected_total() != 0 || recorder.counters().send_failures != 0) {
      throw std::runtime_error("the host ECU rejected a frame or failed to send: the vectors would not be clean");
    }
    const std::string text = header(recorder, start_s, duration_s, ticks);

    if (!out_path.empty()) {
      std::ofstream o(out_path, std::ios::binary);
      o << text;
      if (!o.flush()) {
        std::cerr << "wheelload-selftest-vectors: cannot write " << out_path << "\n";
        return 1;
      }
      std::cout << "wheelload-selftest-vectors: wrote " << out_path << " (" << recorder.frames().size()
                << " sensor frames, " << recorder.loads().size() << " load frame pairs)\n";
      return 0;
    }
    std::ifstream in(check_path, std::ios::binary);
    if (!in) {
      std::cerr << "wheelload-selftest-vectors: cannot read " << check_path << "\n";
      return 1;
    }
    std::stringstream committed;
    committed << in.rdbuf();
    if (committed.str() == text) {
      std::cout << "wheelload-selftest-vectors: " << check_path << " is current\n";
      return 0;
    }
    std::istringstream a(committed.str()), b(text);
    std::string la, lb;
    int line = 0;
    while (true) {
      ++line;
      const bool ga = static_cast<bool>(std::getline(a, la));
      const bool gb = static_cast<bool>(std::getline(b, lb));
      if (!ga || !gb || la != lb) {
        std::cerr << "wheelload-selftest-vectors: " << check_path << " is stale at line " << line << "\n"
                  << "  committed: " << (ga ? la : "<end of file>") << "\n"
                  << "  now:       " << (gb ? lb : "<end of file>") << "\n"
                  << "regenerate with: cmake --build <host build> --target selftest-vectors\n";
        return 1;
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "wheelload-selftest-vectors: " << e.what() << "\n";
    return 1;
  }
}
