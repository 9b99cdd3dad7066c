#pragma once
// What the firmware fuzz targets (fuzz_app, fuzz_config) share: the healthy truck's sensor
// traffic they drive the ECU with, and the checks on its state and on every frame it sends.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "wheelload/app/ecu_app.hpp"
#include "wheelload/hal/memory/memory_can_bus.hpp"
#include "wheelload/harness/sensor_nodes.hpp"
#include "wheelload/observer/vehicle_params.hpp"

namespace wheelload::fuzz {

namespace wa = wheelload::app;
namespace wp = wheelload::protocol;
namespace wh = wheelload::harness;
namespace wo = wheelload::observer;
using wheelload::hal::CanFrame;
using wheelload::hal::CanStatus;
using wheelload::hal::memory::MemoryCanBus;

/// Aborts (the fuzzer's finding) when a check fails.
inline void check(bool ok) {
  if (!ok) std::abort();
}

/// A healthy truck's sensor nodes, one sample per call of send_background (k: the sample's index).
struct Background {
  bool on = false;
  bool per_wheel = false;
  double speed_kmh = 80.0;
  double amplitude_m = 0.0;
};

inline void send_background(MemoryCanBus::Node& tx, const Background& bg, long long k) {
  const double t = static_cast<double>(k) * 1e-3;
  const double a = bg.amplitude_m * std::sin(2.0 * 3.14159265358979 * 1.7 * t);
  wh::SensorSample s;  // a 1 kHz truck: one sample per call
  s.step = k;
  s.t_s = t;
  s.speed_mps = bg.speed_kmh / 3.6;
  s.lateral_accel_mps2 = 20.0 * a;
  s.preview_left_m = a;
  s.preview_right_m = -a;
  s.road_m << a, -a, 0.5 * a, -0.5 * a, 0.25 * a, -0.25 * a;
  s.y << 0.3 * a, -0.3 * a, 0.2 * a, -0.2 * a, 0.1 * a, -0.1 * a, 0.05 * a, 0.01 * a;
  // The truck's own sensor set too (every 10 ms), so that the default pitch estimator runs.
  s.has_truck = true;
  for (int i = 0; i < wh::kTruckStationCount; ++i) s.truck.ride_height_m[i] = (i % 2 ? -0.2 : 0.2) * a;
  s.truck.tractor_imu.roll_rate_radps = 2.0 * a;
  s.truck.tractor_imu.accel_z_mps2 = 9.80665 + 50.0 * a;
  s.truck.has_semitrailer_imu = true;
  s.truck.semitrailer_imu.roll_rate_radps = 2.0 * a;
  s.truck.speed_mps = s.speed_mps;
  s.truck.preview_left_m = a;
  s.truck.preview_right_m = -a;
  wh::SensorNodeOptions o;
  o.road = bg.per_wheel ? wh::RoadFrames::kPerWheel : wh::RoadFrames::kPreview;
  for (const CanFrame& f : wh::sensor_frames(s, o)) tx.send(f);
}

/// A frame the ECU sent is a well-formed table output from wheelload's address, every signal valid,
/// not available or the error code (never a non-finite value); the status frame's always valid.
inline void check_output(const CanFrame& f) {
  check(f.extended && !f.remote && !f.error && f.dlc == 8);
  check(wp::source_of(f.id) == wp::kSaWheelload);
  const wp::MessageId id = wp::find_message(wp::pgn_of(f.id));
  check(id != wp::kMessageCount && wp::kMessages[id].direction == wp::Direction::kFromEcu);
  const wp::MessageDef& m = wp::kMessages[id];
  // TP.DT carries seven bytes of another message (a DM1 or DM2 in pieces): its bytes are not
  // the table's signals. DM1/DM2's DTC bit fields (1, 5, 7 bits) have no J1939 error or
  // not-available codes: every raw value means something, the codec's classes do not apply.
  if (id == wp::kMsgTpDt) return;
  const auto has_codes = [](const wp::SignalDef& g) { return wp::has_special_codes(g.bits); };
  for (std::uint8_t k = 0; k < m.signal_count; ++k) {
    const auto d = wp::decode_signal<double>(m.signals[k], f.data);
    check(std::isfinite(d.value));
    if (!has_codes(m.signals[k])) continue;
    check(d.status == wp::SignalStatus::kValid || d.status == wp::SignalStatus::kNotAvailable ||
          d.status == wp::SignalStatus::kError);
    if (id == wp::kMsgStatus) check(d.status == wp::SignalStatus::kValid);
  }
}

/// The observer state is finite, the loads and LTRs too whenever valid; the counters add up.
inline void check_app(const wa::EcuApp<float>& app) {
  check(app.observer_state().x1().allFinite() && app.observer_state().x2().allFinite());
  if (app.loads_valid()) {
    const auto& l = app.loads();
    check(l.load_N.allFinite() && std::isfinite(l.vehicle_ltr));
    for (int j = 0; j < wo::kAxleCount; ++j) check(std::isfinite(l.axle_ltr[j]));
  }
  const wa::EcuCounters& c = app.counters();
  check(static_cast<std::uint64_t>(c.rejected_total()) + c.frames_ignored <= c.frames_received);
}

}  // namespace wheelload::fuzz
