#pragma once
/// The simulated truck's sensor nodes: the one place that turns a sensor sample into the frames
/// the truck's nodes put on the bus for the wheelload ECU (engine: CCVS, brakes: VDC2, road
/// sensor: WL_ROAD_PREVIEW or the bench's WL_ROAD_WHEEL_A/_B, suspension sensors:
/// WL_SUSPENSION_A/_B; with the truck plant's sensor set, also the tractor IMU's ARI, ACCS
/// and SSI, the ride heights WL_RIDE_HEIGHT_A/_B/_C and the optional WL_SEMITRAILER_IMU).
/// Every host-side sender (the bus estimators, the self-test vector
/// generator, the benchmark, the unit and fuzz tests) uses it, so they all send the same traffic.
#include <array>
#include <cstddef>

#include <optional>

#include "wheelload/hal/can_bus.hpp"
#include "wheelload/harness/bus_profile_inputs.hpp"
#include "wheelload/harness/types.hpp"
#include "wheelload/protocol/protocol_table.hpp"

namespace wheelload::harness {

/// Which road frames the road node sends.
enum class RoadFrames {
  kPreview,   ///< WL_ROAD_PREVIEW: the road profile sensor ahead of the front axle (a truck)
  kPerWheel,  ///< WL_ROAD_WHEEL_A and _B: the road under each wheel (a test bench)
  kNone,      ///< no road frames
};

/// What the nodes send and how. The defaults are the seed's 1 kHz feed (no bus profile); with
/// `profile` the truck's nodes send at that bus profile's periods.
struct SensorNodeOptions {
  /// The bus profile's input periods (profile_inputs()): CCVS, VDC2, ARI, ACCS,
  /// WL_SEMITRAILER_IMU, WL_RIDE_HEIGHT_A/_B/_C and WL_ROAD_PREVIEW each at its own period (0:
  /// not sent), SSI not at all (nothing reads it); WL_SUSPENSION_A/_B still as `suspension`
  /// says. Empty: the seed's feed (the truck frames every 10 ms, the road frame every step).
  std::optional<ProfileInputs> profile;
  /// Observer steps (samples) per 10 ms: VDC2 goes out on every step that is a multiple of it,
  /// CCVS on every multiple of ten times it; the road and suspension frames go out every step
  /// (with a profile: a message of period P ms on the steps at multiples of P ms).
  long long steps_per_10ms = 10;
  RoadFrames road = RoadFrames::kPreview;
  bool speed = true;       ///< send CCVS (WheelBasedVehicleSpeed)
  bool lateral = true;     ///< send VDC2 (LateralAcceleration; its other signals not available)
  bool suspension = true;  ///< send WL_SUSPENSION_A and _B
  /// Send the truck sensor set's frames (ARI, ACCS, SSI, WL_SEMITRAILER_IMU when fitted,
  /// WL_RIDE_HEIGHT_A/_B/_C, every 10 ms like VDC2) for samples that carry it (has_truck).
  bool truck = true;
  /// The road frames' SampleCounter: (step + sample_counter_phase) modulo 250 when true (a node
  /// whose counter started at another moment than the step count has a phase), "not available"
  /// when false (the ECU then phases its outputs by its own tick count).
  bool sample_counter = true;
  long long sample_counter_phase = 0;
  /// Source address of every frame; -1: each message's default from the protocol table.
  int source = -1;
};

/// The frames of one sample, in the order the nodes send them: CCVS (when due), VDC2 (when
/// due), the truck set's ARI, ACCS, SSI, WL_SEMITRAILER_IMU, WL_RIDE_HEIGHT_A, _B, _C (when
/// due), the road frame(s), WL_SUSPENSION_A, WL_SUSPENSION_B. WL_SUSPENSION_B completes the
/// sample for the ECU, so it comes last.
struct SensorFrames {
  static constexpr std::size_t kCapacity = 13;
  std::array<hal::CanFrame, kCapacity> frame{};
  std::array<protocol::MessageId, kCapacity> message{};  ///< the table message of frame[i]
  std::size_t count = 0;

  hal::CanFrame* begin() { return frame.data(); }
  hal::CanFrame* end() { return frame.data() + count; }
  const hal::CanFrame* begin() const { return frame.data(); }
  const hal::CanFrame* end() const { return frame.data() + count; }
  std::size_t size() const { return count; }
};

/// The frames the truck's nodes send for sample `s` (its step, speed_mps, lateral_accel_mps2,
/// preview_left_m/right_m or road_m, and y; a non-finite value goes out as "not available").
/// When s.has_truck the truck's own sensors speak for what they measure: CCVS carries
/// s.truck.speed_mps, WL_ROAD_PREVIEW s.truck.preview_left_m/right_m, VDC2 every signal (the
/// steering-wheel angle, the tractor IMU's yaw rate and x specific force; its lateral
/// acceleration stays s.lateral_accel_mps2, the seed observer's input), and the truck frames go
/// out; WL_SUSPENSION_A/_B are unchanged (the seed's legacy feed, s.y).
/// With o.profile the frames go out at its periods (a frame whose period is due at this step).
/// Throws std::invalid_argument when o.steps_per_10ms < 1 or o.source is not -1 or 0..253.
SensorFrames sensor_frames(const SensorSample& s, const SensorNodeOptions& o = {});

}  // namespace wheelload::harness
