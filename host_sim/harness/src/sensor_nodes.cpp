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
constexpr double kDegPerRad = 57.29577951308232;  // ARI and SSI carry deg and deg/s, as J1939 does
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
  const ProfileInputs* p = o.profile ? &*o.profile : nullptr;
  // The SampleCounter counts the frames of the message that carries it, as a J1939 message
  // counter does: one per WL_ROAD_PREVIEW at its profile period (100 Hz on j1939-500k), one per
  // WL_SENSOR_FD, one per step without a profile. The ECU's sensor-synchronous loop reads a step
  // of one count as one road period (docs/firmware.md "SampleCounter").
  const auto counter_of_period = [&](int period_ms) {
    long long k = s.step;
    if (p != nullptr && period_ms > 0) k = s.step * 10 / (static_cast<long long>(period_ms) * o.steps_per_10ms);
    const long long n = (k + o.sample_counter_phase) % kCounterModulo;
    return o.sample_counter ? static_cast<double>(n < 0 ? n + kCounterModulo : n) : kNaN;
  };

  const bool truck = s.has_truck;
  const TruckReadings& tr = s.truck;
  // Due at this step: a message of period_ms at the steps on multiples of it (step * 10 ms /
  // steps_per_10ms is the step's time in ms); 0: never.
  const auto due = [&](int period_ms) {
    return period_ms > 0 && (s.step * 10) % (static_cast<long long>(period_ms) * o.steps_per_10ms) == 0;
  };
  const bool every_10ms = s.step % o.steps_per_10ms == 0;
  if (o.speed && (p ? due(p->ccvs_ms) : s.step % (10 * o.steps_per_10ms) == 0)) {
    protocol::Ccvs<double> v;
    v.speed_kmh = (truck ? tr.speed_mps : s.speed_mps) * 3.6;
    put(v);
  }
  if (o.lateral && (p ? due(p->vdc2_ms) : every_10ms)) {
    protocol::Vdc2<double> v;  // without the truck set only the lateral acceleration: the rest not available
    v.steering_wheel_angle_rad = truck ? tr.steering_wheel_angle_rad : kNaN;
    v.yaw_rate_radps = truck ? tr.tractor_imu.yaw_rate_radps : kNaN;
    v.longitudinal_accel_mps2 = truck ? tr.tractor_imu.accel_x_mps2 : kNaN;
    v.lateral_accel_mps2 = s.lateral_accel_mps2;
    put(v);
  }
  if (truck && o.truck) {
    const TractorImuReading& imu = tr.tractor_imu;
    if (p ? due(p->ari_ms) : every_10ms) {
      put(protocol::Ari<double>{imu.pitch_rate_radps * kDegPerRad, imu.roll_rate_radps * kDegPerRad,
                                imu.yaw_rate_radps * kDegPerRad});
    }
    if (p ? due(p->accs_ms) : every_10ms) put(protocol::Accs<double>{imu.accel_y_mps2, imu.accel_x_mps2, imu.accel_z_mps2});
    // SSI's pitch rate is not sent: ARI carries it. A profile sends no SSI at all (nothing reads it).
    if (!p && every_10ms) put(protocol::Ssi<double>{tr.tractor_pitch_rad * kDegPerRad, tr.tractor_roll_rad * kDegPerRad, kNaN});
    if (tr.has_semitrailer_imu && (p ? due(p->semitrailer_imu_ms) : every_10ms)) {
      const SemitrailerImuReading& t = tr.semitrailer_imu;
      put(protocol::SemitrailerImu<double>{t.roll_rate_radps * kDegPerRad, t.pitch_rate_radps * kDegPerRad,
                                           t.accel_y_mps2, t.accel_z_mps2});
    }
    if (p ? due(p->ride_height_ms) : every_10ms) {
      const auto& h = tr.ride_height_m;  // station order: axle by axle, left before right
      put(protocol::RideHeightA<double>{h[0], h[1], h[2], h[3]});
      put(protocol::RideHeightB<double>{h[4], h[5], h[6], h[7]});
      put(protocol::RideHeightC<double>{h[8], h[9], h[10], h[11]});
    }
  }
  if (truck && o.truck && p && due(p->sensor_fd_ms)) {
    // CAN FD: the whole sample in one frame (ride heights, the tractor IMU's roll and pitch rate
    // and vertical and longitudinal specific force, the road preview, the SampleCounter).
    protocol::SensorFd<double> v;
    for (int i = 0; i < kTruckStationCount; ++i) v.*protocol::SensorFd<double>::kRideHeights[i] = tr.ride_height_m[static_cast<std::size_t>(i)];
    v.roll_rate_degps = tr.tractor_imu.roll_rate_radps * kDegPerRad;
    v.pitch_rate_degps = tr.tractor_imu.pitch_rate_radps * kDegPerRad;
    v.vertical_mps2 = tr.tractor_imu.accel_z_mps2;
    v.longitudinal_mps2 = tr.tractor_imu.accel_x_mps2;
    v.road_left_m = tr.preview_left_m;
    v.road_right_m = tr.preview_right_m;
    v.sample_counter = counter_of_period(p->sensor_fd_ms);
    put(v);
  }
  if (o.road == RoadFrames::kPreview && (p ? due(p->road_preview_ms) : true)) {
    put(protocol::RoadPreview<double>{truck ? tr.preview_left_m : s.preview_left_m,
                                      truck ? tr.preview_right_m : s.preview_right_m,
                                      counter_of_period(p ? p->road_preview_ms : 0)});
  } else if (o.road == RoadFrames::kPerWheel) {
    put(protocol::RoadWheelA<double>{s.road_m[0], s.road_m[1], s.road_m[2], s.road_m[3]});
    put(protocol::RoadWheelB<double>{s.road_m[4], s.road_m[5], counter_of_period(0)});
  }
  if (o.suspension) {
    put(protocol::SuspensionA<double>{s.y[0], s.y[1], s.y[2], s.y[3]});
    put(protocol::SuspensionB<double>{s.y[4], s.y[5], s.y[6], s.y[7]});
  }
  return out;
}

}  // namespace wheelload::harness
