// Fuzz target: the firmware application (EcuApp<float>) built with an arbitrary EcuConfig, then
// fed a healthy truck's sensor traffic. A calibration is an engineering input, but a wrong one
// must neither crash the firmware nor put numbers on the bus that it cannot vouch for.
//
// Input (little-endian, at least 64 bytes; a shorter input is ignored):
//   [0..3]   tick_us               [4..5]   max_frames_per_receive   [6] flags   [7] speed, km/h
//   [8..23]  deflection, road, lateral and speed timeouts (us, 4 x u32)
//   [24..27] stuck_timeout_us       [28..31] status_min_gap_us
//   [32..63] as raw float bits: bandwidth_hz, damping, deflection_band_m, heave_band_m,
//            roll_band_rad, preview_distance_m, stuck_min_speed_mps, start offset (all three)
//   [64..]   allowed_count of each message, in table order (missing: the default, 1)
//   flags bit0 per-wheel road (bench), bit1 sensor-synchronous receive, bit2 sign switching,
//         bit3 no sensor traffic, bit4 the truck's sensors frozen (a constant stream)
//
// Checked (abort on failure):
// - EcuApp refuses exactly the configurations config_problem() refuses (config_error());
// - with a refused one, no tick ever has valid loads;
// - after every tick: the frame budget of the configuration it runs with, a finite observer
//   state, finite loads and LTRs whenever valid, every frame sent well formed (as fuzz_app).
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "ecu_fuzz_support.hpp"

using namespace wheelload::fuzz;

namespace {

constexpr std::size_t kMinInput = 64;
constexpr int kTicks = 600;
constexpr std::size_t kSensors = 0, kEcu = 1;

template <typename T>
T read(const std::uint8_t* in, std::size_t at) {
  T v;
  std::memcpy(&v, in + at, sizeof(T));
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* in, std::size_t size) {
  if (size < kMinInput) return 0;
  wa::EcuConfig cfg = wa::default_ecu_config();
  cfg.tick_us = read<std::uint32_t>(in, 0);
  cfg.max_frames_per_receive = read<std::uint16_t>(in, 4);
  const std::uint8_t flags = in[6];
  cfg.road_mode = (flags & 1u) ? wa::RoadMode::kPerWheel : wa::RoadMode::kPreview;
  cfg.sync_to_sensor = (flags & 2u) != 0;
  cfg.switching = (flags & 4u) ? wo::SwitchFunction::kSign : wo::SwitchFunction::kSaturation;
  cfg.deflection_timeout_us = read<std::uint32_t>(in, 8);
  cfg.road_timeout_us = read<std::uint32_t>(in, 12);
  cfg.lateral_timeout_us = read<std::uint32_t>(in, 16);
  cfg.speed_timeout_us = read<std::uint32_t>(in, 20);
  cfg.stuck_timeout_us = read<std::uint32_t>(in, 24);
  cfg.status_min_gap_us = read<std::uint32_t>(in, 28);
  cfg.bandwidth_hz = read<float>(in, 32);
  cfg.damping = read<float>(in, 36);
  cfg.deflection_band_m = read<float>(in, 40);
  cfg.heave_band_m = read<float>(in, 44);
  cfg.roll_band_rad = read<float>(in, 48);
  cfg.preview_distance_m = read<float>(in, 52);
  cfg.stuck_min_speed_mps = read<float>(in, 56);
  cfg.start_offset_deflection_m = cfg.start_offset_heave_m = cfg.start_offset_roll_rad = read<float>(in, 60);
  for (std::size_t m = 0; m < static_cast<std::size_t>(wp::kMessageCount) && kMinInput + m < size; ++m) {
    cfg.allowed_count[m] = in[kMinInput + m];
  }

  MemoryCanBus hub(2, 256);
  static const wo::VehicleParams params = wo::reference_vehicle();
  wa::EcuApp<float> app(cfg, params, hub.node(kEcu));
  const char* problem = wa::config_problem(cfg);
  check((problem == nullptr) == (app.config_error() == nullptr));

  Background bg;
  bg.on = (flags & 8u) == 0;
  bg.per_wheel = cfg.road_mode == wa::RoadMode::kPerWheel;
  bg.speed_kmh = static_cast<double>(in[7]);
  bg.amplitude_m = (flags & 16u) ? 0.0 : 0.004;
  // The time runs at the period the application runs with (its own, or the defaults').
  const std::uint32_t tick_us = app.config().tick_us;
  const std::uint16_t budget = app.config().max_frames_per_receive;
  MemoryCanBus::Node& tx = hub.node(kSensors);
  for (long long k = 0; k < kTicks; ++k) {
    const std::uint64_t t = static_cast<std::uint64_t>(k) * tick_us;
    hub.set_time_us(t);
    if (bg.on) send_background(tx, bg, k);
    const std::uint32_t before = app.counters().frames_received;
    app.tick(t);
    check(app.counters().frames_received - before <= budget);
    check_app(app);
    if (problem != nullptr) check(!app.loads_valid());
    CanFrame f;
    while (tx.receive(f) == CanStatus::kOk) check_output(f);
  }
  return 0;
}
