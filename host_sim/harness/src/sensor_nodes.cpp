#include "wheelload/harness/sensor_nodes.hpp"

#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "wheelload/harness/bus_frames.hpp"

namespace wheelload::harness {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// SampleCounter range: 0 .. kSampleCounterModulo - 1 (protocol_table.hpp).
constexpr long long kCounterModulo = protocol::kSampleCounterModulo;  // the table's one definition
}  // namespace

SensorFrames sensor_frames(const SensorSample& s, const SensorNodeOptions& o) {
  if (o.steps_per_10ms < 1) {
    throw std::invalid_argument("sensor_frames: steps_per_10ms is " + std::to_string(o.steps_per_10ms) + ", must be >= 1");
  }
  if (o.source < -1 || o.source > 253) {
    throw std::invalid_argument("sensor_frames: source address " + std::to_string(o.source) + " is not -1 (default) or 0..253");
  }
  SensorFrames out;
  const auto put = [&](const auto& view) {
    out.frame[out.count] = make_frame(view, o.source);
    out.message[out.count] = std::decay_t<decltype(view)>::kId;
    ++out.count;
  };
  const long long n = (s.step + o.sample_counter_phase) % kCounterModulo;
  const double counter = o.sample_counter ? static_cast<double>(n < 0 ? n + kCounterModulo : n) : kNaN;

  if (o.speed && s.step % (10 * o.steps_per_10ms) == 0) {
    protocol::Ccvs<double> v;
    v.speed_kmh = s.speed_mps * 3.6;
    put(v);
  }
  if (o.lateral && s.step % o.steps_per_10ms == 0) {
    protocol::Vdc2<double> v;  // only the lateral acceleration: the rest not available
    v.steering_wheel_angle_rad = v.yaw_rate_radps = v.longitudinal_accel_mps2 = kNaN;
    v.lateral_accel_mps2 = s.lateral_accel_mps2;
    put(v);
  }
  if (o.road == RoadFrames::kPreview) {
    put(protocol::RoadPreview<double>{s.preview_left_m, s.preview_right_m, counter});
  } else if (o.road == RoadFrames::kPerWheel) {
    put(protocol::RoadWheelA<double>{s.road_m[0], s.road_m[1], s.road_m[2], s.road_m[3]});
    put(protocol::RoadWheelB<double>{s.road_m[4], s.road_m[5], counter});
  }
  if (o.suspension) {
    put(protocol::SuspensionA<double>{s.y[0], s.y[1], s.y[2], s.y[3]});
    put(protocol::SuspensionB<double>{s.y[4], s.y[5], s.y[6], s.y[7]});
  }
  return out;
}

}  // namespace wheelload::harness
