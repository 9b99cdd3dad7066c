// Fuzz target: the firmware application (EcuApp<float>, as on the Cortex-M4F) fed an arbitrary
// sequence of frames over the in-memory bus, with ticks (jittered, late, skipped) in between.
//
// Input: an 8-byte header, then 16-byte records (a shorter tail is ignored).
//   header[0] bit0 per-wheel road mode (bench) instead of the preview sensor
//             bit1 background traffic: a healthy truck's sensor frames every tick, so the
//                  observer runs and the fuzzed frames land among real ones
//             bit2 sensor-synchronous receive (EcuConfig::sync_to_sensor, wheelload-ecu --tick sensor)
//             bit3 with bit1: drive until the road under every axle is known before the records
//             bit4 the bus refuses every (header[3] % 8 + 2)-th send (TX mailbox full)
//             bit5 loopback: the ECU receives its own frames
//             bit6 the seed's 8-dof estimator instead of the default pitch estimator
//   header[1] background speed, km/h      header[2] background road and body motion, mm
//   header[4..7] start time in ms (the ECU has been running for a while)
//   record[0]  bits0-4: < 16 a table message (its PGN; priority from bits5-7), else a raw id
//   record[1]  source: < 0xC0 the message's default source, else record[4]
//   record[2]  bits4-7 DLC (8..15 -> 8); bit3 set: bit0 11-bit id, bit1 remote, bit2 error frame
//   record[3]  bits0-3 ticks to run after this frame (0: the next record comes in the same tick);
//              bits4-6 tick jitter (x 120 us); bit7 one late tick: 1 + record[4..5] periods missed
//   record[4..7] raw id (little-endian) / source / missed periods   record[8..15] the data bytes
//
// Checked after every tick (abort on failure):
// - receive() took at most max_frames_per_receive frames from the bus (bounded work per tick);
// - the observer state is finite, and so are the loads and LTRs whenever they are flagged valid;
// - every frame the ECU sent is a well-formed output of the table (DLC 8, extended, our source
//   address); each signal decodes as valid, not available or the error code, never into a
//   non-finite value; the status frame's fields are never "not available";
// - the counters add up (rejected + ignored <= received).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "ecu_fuzz_support.hpp"

using namespace wheelload::fuzz;

namespace {

constexpr std::size_t kHeader = 8, kRecord = 16;
constexpr std::size_t kSensors = 0, kEcu = 1;
constexpr int kMaxTicksPerInput = 3000;  // keeps an input well under the 5 s timeout under ASan

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* in, std::size_t size) {
  if (size < kHeader) return 0;
  const std::uint8_t mode = in[0];
  wa::EcuConfig cfg = wa::default_ecu_config();
  cfg.road_mode = (mode & 1u) ? wa::RoadMode::kPerWheel : wa::RoadMode::kPreview;
  cfg.sync_to_sensor = (mode & 4u) != 0;
  if (mode & 64u) cfg.estimator = wa::EstimatorKind::kSeed8Dof;
  Background bg;
  bg.on = (mode & 2u) != 0;
  bg.per_wheel = cfg.road_mode == wa::RoadMode::kPerWheel;
  bg.speed_kmh = static_cast<double>(in[1]);
  bg.amplitude_m = 1e-3 * static_cast<double>(in[2]);
  const bool refuse = (mode & 16u) != 0;
  const unsigned refuse_every = in[3] % 8u + 2u;
  std::uint32_t start_ms = 0;
  std::memcpy(&start_ms, in + 4, 4);

  MemoryCanBus hub(2, 256);
  hub.set_loopback(kEcu, (mode & 32u) != 0);
  unsigned sends = 0;
  if (refuse) {
    hub.set_send_hook([&](std::size_t from, const CanFrame&) {
      if (from != kEcu) return CanStatus::kOk;
      return (++sends % refuse_every == 0) ? CanStatus::kFull : CanStatus::kOk;
    });
  }
  static const wo::VehicleParams params = wo::reference_vehicle();
  // Designed once (the Riccati recursion would otherwise dominate every input's run time).
  static const wo::PitchEstimator<float> designed(params, {}, {}, wa::EcuApp<float>::pitch_tuning(cfg));
  wa::EcuApp<float> app(cfg, params, hub.node(kEcu), {}, {}, &designed);
  MemoryCanBus::Node& tx = hub.node(kSensors);

  long long k = 0;  // period index since the start
  int ticks = 0;
  std::uint32_t jitter_us = 0;
  const std::uint64_t t0_us = static_cast<std::uint64_t>(start_ms) * 1000u;
  const auto now_us = [&]() { return t0_us + static_cast<std::uint64_t>(k) * cfg.tick_us + jitter_us; };
  const auto run_tick = [&]() {
    const std::uint64_t t = now_us();
    hub.set_time_us(t);
    if (bg.on) send_background(tx, bg, k);
    const std::uint32_t before = app.counters().frames_received;
    const std::uint64_t taken_before = hub.node(kEcu).counters().frames_received;
    app.tick(t);
    check(app.counters().frames_received - before <= cfg.max_frames_per_receive);
    check(hub.node(kEcu).counters().frames_received - taken_before <= cfg.max_frames_per_receive);
    check_app(app);
    CanFrame f;
    while (tx.receive(f) == CanStatus::kOk) check_output(f);
    ++k;
    ++ticks;
  };

  if (bg.on && (mode & 8u) != 0 && bg.speed_kmh > 20.0) {
    // Until the road under the semitrailer axle is known (preview + axle distance, at speed).
    const double fill_m = static_cast<double>(cfg.preview_distance_m) - params.axle[wo::kAxleCount - 1].x_m + 0.5;
    const int n = static_cast<int>(fill_m / (bg.speed_kmh / 3.6) * 1000.0) + 5;
    for (int i = 0; i < n && i < 1000; ++i) run_tick();
  }

  for (std::size_t at = kHeader; at + kRecord <= size && ticks < kMaxTicksPerInput; at += kRecord) {
    const std::uint8_t* r = in + at;
    CanFrame f;
    std::uint32_t raw = 0;
    std::memcpy(&raw, r + 4, 4);
    const unsigned sel = r[0] & 0x1Fu;
    std::uint8_t source = r[4];
    if (sel < wp::kMessageCount) {
      const wp::MessageDef& m = wp::kMessages[sel];
      if (r[1] < 0xC0) source = m.default_source;
      f.id = wp::make_j1939_id(static_cast<std::uint8_t>(r[0] >> 5), m.pgn, source);
    } else {
      f.id = raw & 0x1FFFFFFFu;
    }
    const unsigned dlc = r[2] >> 4;
    f.dlc = static_cast<std::uint8_t>(dlc > 8 ? 8 : dlc);
    if (r[2] & 8u) {
      if (r[2] & 1u) {
        f.extended = false;
        f.id &= 0x7FFu;
      }
      f.remote = (r[2] & 2u) != 0;
      f.error = (r[2] & 4u) != 0;
    }
    std::memcpy(f.data, r + 8, 8);
    tx.send(f);

    jitter_us = static_cast<std::uint32_t>((r[3] >> 4) & 7u) * 120u;
    if (r[3] & 0x80u) {
      k += 1 + (r[4] | (r[5] << 8));  // the loop came late: periods missed
      run_tick();
    }
    for (unsigned n = r[3] & 0x0Fu; n > 0 && ticks < kMaxTicksPerInput; --n) run_tick();
  }
  // Let the last frames be taken and the timeouts run out, as a bus going quiet.
  for (int i = 0; i < 30; ++i) run_tick();
  return 0;
}
