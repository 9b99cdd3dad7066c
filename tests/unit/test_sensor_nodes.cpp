// The simulated truck's sensor nodes (harness::sensor_frames): what a consumer decoding the bus
// through the protocol table reads back, how often each message goes out, in what order, and
// what the options change.
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "wheelload/harness/sensor_nodes.hpp"
#include "wheelload/protocol/codec.hpp"

namespace {

namespace wh = wheelload::harness;
namespace wp = wheelload::protocol;
using wheelload::hal::CanFrame;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A moving truck's sample, every value distinct and inside its signal's range.
wh::SensorSample moving_truck(long long step) {
  wh::SensorSample s;
  s.step = step;
  s.t_s = static_cast<double>(step) * 1e-3;
  s.speed_mps = 23.4;
  s.lateral_accel_mps2 = -1.75;
  s.preview_left_m = 0.0123;
  s.preview_right_m = -0.0067;
  s.road_m << 0.011, -0.012, 0.013, -0.014, 0.015, -0.016;
  s.y << 0.021, -0.022, 0.023, -0.024, 0.025, -0.026, 0.0031, -0.0042;
  return s;
}

// What a consumer reads from one frame: its table message and each signal decoded.
struct Read {
  wp::MessageId id = wp::kMessageCount;
  int source = -1;
  std::map<std::string, wp::Decoded<double>> signal;
};
Read read(const CanFrame& f) {
  Read r;
  r.id = wp::find_message(wp::pgn_of(f.id));
  r.source = wp::source_of(f.id);
  if (r.id == wp::kMessageCount) return r;
  const wp::MessageDef& m = wp::kMessages[r.id];
  for (int k = 0; k < m.signal_count; ++k) r.signal.emplace(m.signals[k].name, wp::decode_signal<double>(m.signals[k], f.data));
  return r;
}

// The signal's value, which must be valid.
double value(const Read& r, const std::string& name) {
  const auto it = r.signal.find(name);
  if (it == r.signal.end()) throw std::runtime_error("no signal " + name);
  EXPECT_EQ(it->second.status, wp::SignalStatus::kValid) << name;
  return it->second.value;
}
double quantum(wp::MessageId id, const std::string& name) {
  const wp::MessageDef& m = wp::kMessages[id];
  for (int k = 0; k < m.signal_count; ++k) {
    if (name == m.signals[k].name) return m.signals[k].scale;
  }
  throw std::runtime_error("no signal " + name);
}

TEST(SensorNodes, TheFramesOfOneSampleDecodeBackToItsValuesWithinAQuantum) {
  // GIVEN a sample at a step where every message is due (step 0)
  const wh::SensorSample s = moving_truck(0);
  // WHEN the nodes send it
  const wh::SensorFrames frames = wh::sensor_frames(s);
  // THEN a consumer decoding through the protocol table reads the sample back, each frame
  // extended, of its table length and from its message's default address
  std::map<wp::MessageId, Read> got;
  for (const CanFrame& f : frames) {
    const Read r = read(f);
    ASSERT_NE(r.id, wp::kMessageCount);
    EXPECT_TRUE(f.extended);
    EXPECT_EQ(f.dlc, wp::kMessages[r.id].dlc);
    EXPECT_EQ(r.source, wp::kMessages[r.id].default_source) << wp::kMessages[r.id].name;
    got[r.id] = r;
  }
  ASSERT_EQ(got.size(), 5u);
  const auto near = [&](wp::MessageId id, const char* name, double expected) {
    EXPECT_NEAR(value(got.at(id), name), expected, 0.5 * quantum(id, name) + 1e-12) << name;
  };
  near(wp::kMsgCcvs, "WheelBasedVehicleSpeed", s.speed_mps * 3.6);  // km/h on the bus
  near(wp::kMsgVdc2, "LateralAcceleration", s.lateral_accel_mps2);
  near(wp::kMsgRoadPreview, "RoadLeftAhead", s.preview_left_m);
  near(wp::kMsgRoadPreview, "RoadRightAhead", s.preview_right_m);
  const char* const a[] = {"Q1_FrontLeftDeflection", "Q2_FrontRightDeflection", "Q3_RearLeftDeflection",
                           "Q4_RearRightDeflection"};
  const char* const b[] = {"Q5_TrailerLeftDeflection", "Q6_TrailerRightDeflection", "Z_TractorHeave", "Theta_TractorRoll"};
  for (int i = 0; i < 4; ++i) {
    near(wp::kMsgSuspensionA, a[i], s.y[i]);
    near(wp::kMsgSuspensionB, b[i], s.y[4 + i]);
  }
  // AND what the nodes do not measure goes out as not available
  for (const char* unused : {"SteeringWheelAngle", "YawRate", "LongitudinalAcceleration"}) {
    EXPECT_EQ(got.at(wp::kMsgVdc2).signal.at(unused).status, wp::SignalStatus::kNotAvailable) << unused;
  }
}

TEST(SensorNodes, OverOneSecondEachMessageGoesOutAtItsTablePeriod) {
  // GIVEN observers at 1 kHz and at 500 Hz (10 and 5 steps per 10 ms)
  for (const long long steps_per_10ms : {10LL, 5LL}) {
    wh::SensorNodeOptions o;
    o.steps_per_10ms = steps_per_10ms;
    const long long steps_per_s = 100 * steps_per_10ms;
    const double step_ms = 1000.0 / static_cast<double>(steps_per_s);
    // WHEN the nodes send one second of samples, from a step that is not a period boundary
    std::map<wp::MessageId, std::vector<long long>> sent_at;
    for (long long k = 3; k < 3 + steps_per_s; ++k) {
      for (const CanFrame& f : wh::sensor_frames(moving_truck(k), o)) sent_at[read(f).id].push_back(k);
    }
    // THEN CCVS and VDC2 went out 1000 / period_ms times, evenly spaced by their table periods
    for (const wp::MessageId id : {wp::kMsgCcvs, wp::kMsgVdc2}) {
      const wp::MessageDef& m = wp::kMessages[id];
      const auto& at = sent_at[id];
      EXPECT_EQ(static_cast<long long>(at.size()), 1000 / m.period_ms) << m.name << " at " << steps_per_10ms;
      for (std::size_t i = 1; i < at.size(); ++i) {
        EXPECT_DOUBLE_EQ(static_cast<double>(at[i] - at[i - 1]) * step_ms, m.period_ms) << m.name;
      }
    }
    // AND the road and suspension frames once a sample (their 1 ms table period is a 1 kHz
    // truck's sample period)
    for (const wp::MessageId id : {wp::kMsgRoadPreview, wp::kMsgSuspensionA, wp::kMsgSuspensionB}) {
      EXPECT_EQ(static_cast<long long>(sent_at[id].size()), steps_per_s) << wp::kMessages[id].name;
    }
    EXPECT_EQ(sent_at.size(), 5u);  // and nothing else
  }
}

TEST(SensorNodes, TheSuspensionFrameThatCompletesASampleComesLast) {
  // GIVEN each combination of due messages and both road modes
  for (const wh::RoadFrames road : {wh::RoadFrames::kPreview, wh::RoadFrames::kPerWheel}) {
    wh::SensorNodeOptions o;
    o.road = road;
    for (long long k = 0; k < 200; ++k) {
      // WHEN the nodes send a sample
      std::vector<wp::MessageId> order;
      for (const CanFrame& f : wh::sensor_frames(moving_truck(k), o)) order.push_back(read(f).id);
      // THEN the speed and lateral frames (when due) come first, the road frames next and
      // WL_SUSPENSION_A, WL_SUSPENSION_B last
      std::vector<wp::MessageId> expected;
      if (k % 100 == 0) expected.push_back(wp::kMsgCcvs);
      if (k % 10 == 0) expected.push_back(wp::kMsgVdc2);
      if (road == wh::RoadFrames::kPreview) {
        expected.push_back(wp::kMsgRoadPreview);
      } else {
        expected.push_back(wp::kMsgRoadWheelA);
        expected.push_back(wp::kMsgRoadWheelB);
      }
      expected.push_back(wp::kMsgSuspensionA);
      expected.push_back(wp::kMsgSuspensionB);
      ASSERT_EQ(order, expected) << "step " << k;
    }
  }
}

// The SampleCounter of the road frame of step k (-1: not available).
int counter_of(const wh::SensorFrames& frames) {
  for (const CanFrame& f : frames) {
    const Read r = read(f);
    const auto it = r.signal.find("SampleCounter");
    if (it == r.signal.end()) continue;
    return it->second.status == wp::SignalStatus::kValid ? static_cast<int>(it->second.value) : -1;
  }
  ADD_FAILURE() << "no SampleCounter";
  return -2;
}

TEST(SensorNodes, TheSampleCounterRollsOverAt200InEitherRoadMode) {
  // 200 since issue 16 (a multiple of every output period in ticks, protocol_table.hpp)
  static_assert(wp::kSampleCounterModulo == 200, "the counter's modulo");
  for (const wh::RoadFrames road : {wh::RoadFrames::kPreview, wh::RoadFrames::kPerWheel}) {
    wh::SensorNodeOptions o;
    o.road = road;
    // GIVEN steps across two wraps WHEN sent THEN the counter is the step modulo 200
    EXPECT_EQ(counter_of(wh::sensor_frames(moving_truck(0), o)), 0);
    EXPECT_EQ(counter_of(wh::sensor_frames(moving_truck(199), o)), 199);
    EXPECT_EQ(counter_of(wh::sensor_frames(moving_truck(200), o)), 0);
    EXPECT_EQ(counter_of(wh::sensor_frames(moving_truck(201), o)), 1);
    EXPECT_EQ(counter_of(wh::sensor_frames(moving_truck(1234567), o)), 1234567 % 200);
    // AND a node whose counter started elsewhere carries its phase
    o.sample_counter_phase = 3;
    EXPECT_EQ(counter_of(wh::sensor_frames(moving_truck(0), o)), 3);
    EXPECT_EQ(counter_of(wh::sensor_frames(moving_truck(197), o)), 0);
    // AND a node without a counter sends it as not available
    o.sample_counter = false;
    EXPECT_EQ(counter_of(wh::sensor_frames(moving_truck(10), o)), -1);
  }
}

TEST(SensorNodes, TheBenchRoadCarriesTheRoadUnderEachWheel) {
  wh::SensorNodeOptions o;
  o.road = wh::RoadFrames::kPerWheel;
  const wh::SensorSample s = moving_truck(7);
  const char* const names[] = {"U1_RoadFrontLeft", "U2_RoadFrontRight", "U3_RoadRearLeft",
                               "U4_RoadRearRight", "U5_RoadTrailerLeft", "U6_RoadTrailerRight"};
  int seen = 0;
  for (const CanFrame& f : wh::sensor_frames(s, o)) {
    const Read r = read(f);
    EXPECT_NE(r.id, wp::kMsgRoadPreview);
    for (int i = 0; i < 6; ++i) {
      if (r.signal.count(names[i]) == 0) continue;
      EXPECT_NEAR(value(r, names[i]), s.road_m[i], 0.5 * quantum(r.id, names[i]) + 1e-12) << names[i];
      ++seen;
    }
  }
  EXPECT_EQ(seen, 6);
}

TEST(SensorNodes, OptionsChooseTheMessagesAndTheSourceAddress) {
  // GIVEN a sample at a step where everything is due
  const wh::SensorSample s = moving_truck(0);
  // WHEN only the suspension node sends, from another address THEN only its two frames go out, from it
  wh::SensorNodeOptions o;
  o.speed = o.lateral = false;
  o.road = wh::RoadFrames::kNone;
  o.source = 0x77;
  const wh::SensorFrames only = wh::sensor_frames(s, o);
  ASSERT_EQ(only.size(), 2u);
  EXPECT_EQ(only.message[0], wp::kMsgSuspensionA);
  EXPECT_EQ(only.message[1], wp::kMsgSuspensionB);
  for (const CanFrame& f : only) EXPECT_EQ(wp::source_of(f.id), 0x77);
  // AND without the suspension frames the rest still go out
  wh::SensorNodeOptions silent;
  silent.suspension = false;
  for (const CanFrame& f : wh::sensor_frames(s, silent)) {
    const wp::MessageId id = read(f).id;
    EXPECT_NE(id, wp::kMsgSuspensionA);
    EXPECT_NE(id, wp::kMsgSuspensionB);
  }
  EXPECT_EQ(wh::sensor_frames(s, silent).size(), 3u);
}

TEST(SensorNodes, AValueTheSensorsDoNotHaveGoesOutAsNotAvailable) {
  wh::SensorSample s = moving_truck(0);
  s.y[6] = kNaN;
  s.lateral_accel_mps2 = kNaN;
  for (const CanFrame& f : wh::sensor_frames(s)) {
    const Read r = read(f);
    if (r.id == wp::kMsgSuspensionB) {
      EXPECT_EQ(r.signal.at("Z_TractorHeave").status, wp::SignalStatus::kNotAvailable);
      EXPECT_EQ(r.signal.at("Theta_TractorRoll").status, wp::SignalStatus::kValid);
    }
    if (r.id == wp::kMsgVdc2) {
      EXPECT_EQ(r.signal.at("LateralAcceleration").status, wp::SignalStatus::kNotAvailable);
    }
  }
}

// The moving truck with the truck plant's sensor set: every reading distinct and in range.
wh::SensorSample truck_sample(long long step, bool semitrailer_imu = true) {
  wh::SensorSample s = moving_truck(step);
  s.has_truck = true;
  wh::TruckReadings& t = s.truck;
  for (int i = 0; i < wh::kTruckStationCount; ++i) t.ride_height_m[static_cast<std::size_t>(i)] = 0.001 * (i + 1) - 0.006;
  t.tractor_imu = {0.031, -0.042, 0.053, -0.64, 1.25, 9.86};
  t.tractor_roll_rad = 0.0123;
  t.tractor_pitch_rad = -0.0234;
  t.has_semitrailer_imu = semitrailer_imu;
  t.semitrailer_imu = {0.071, -0.082, 1.33, 9.74};
  t.steering_wheel_angle_rad = 0.456;
  t.speed_mps = 22.2;
  t.preview_left_m = 0.0211;
  t.preview_right_m = -0.0222;
  return s;
}

constexpr double kDeg = 57.29577951308232;

TEST(SensorNodes, TheTruckSetsFramesCarryItsReadings) {
  // GIVEN a sample with the truck's readings at a step where everything is due
  const wh::SensorSample s = truck_sample(0);
  // WHEN the nodes send it
  std::map<wp::MessageId, Read> got;
  for (const CanFrame& f : wh::sensor_frames(s)) {
    const Read r = read(f);
    ASSERT_NE(r.id, wp::kMessageCount);
    EXPECT_EQ(r.source, wp::kMessages[r.id].default_source) << wp::kMessages[r.id].name;
    got[r.id] = r;
  }
  // THEN a consumer decoding through the table reads every reading back within half a quantum
  ASSERT_EQ(got.size(), 12u);
  const auto near = [&](wp::MessageId id, const char* name, double expected) {
    EXPECT_NEAR(value(got.at(id), name), expected, 0.5 * quantum(id, name) + 1e-12) << name;
  };
  const wh::TruckReadings& t = s.truck;
  near(wp::kMsgAri, "PitchRateExtendedRange", t.tractor_imu.pitch_rate_radps * kDeg);  // deg/s on the bus
  near(wp::kMsgAri, "RollRateExtendedRange", t.tractor_imu.roll_rate_radps * kDeg);
  near(wp::kMsgAri, "YawRateExtendedRange", t.tractor_imu.yaw_rate_radps * kDeg);
  near(wp::kMsgAccs, "LateralAccelExtendedRange", t.tractor_imu.accel_y_mps2);
  near(wp::kMsgAccs, "LongitudinalAccelExtendedRange", t.tractor_imu.accel_x_mps2);
  near(wp::kMsgAccs, "VerticalAccelExtendedRange", t.tractor_imu.accel_z_mps2);
  near(wp::kMsgSsi, "PitchAngle", t.tractor_pitch_rad * kDeg);
  near(wp::kMsgSsi, "RollAngle", t.tractor_roll_rad * kDeg);
  EXPECT_EQ(got.at(wp::kMsgSsi).signal.at("PitchRate").status, wp::SignalStatus::kNotAvailable);
  near(wp::kMsgSemitrailerImu, "TrailerRollRate", t.semitrailer_imu.roll_rate_radps * kDeg);
  near(wp::kMsgSemitrailerImu, "TrailerPitchRate", t.semitrailer_imu.pitch_rate_radps * kDeg);
  near(wp::kMsgSemitrailerImu, "TrailerLateralAcceleration", t.semitrailer_imu.accel_y_mps2);
  near(wp::kMsgSemitrailerImu, "TrailerVerticalAcceleration", t.semitrailer_imu.accel_z_mps2);
  const char* const stations[] = {"SteerLeftRideHeight",    "SteerRightRideHeight",    "Drive1LeftRideHeight",
                                  "Drive1RightRideHeight",  "Drive2LeftRideHeight",    "Drive2RightRideHeight",
                                  "Trailer1LeftRideHeight", "Trailer1RightRideHeight", "Trailer2LeftRideHeight",
                                  "Trailer2RightRideHeight", "Trailer3LeftRideHeight", "Trailer3RightRideHeight"};
  const wp::MessageId frame_of_station[] = {wp::kMsgRideHeightA, wp::kMsgRideHeightB, wp::kMsgRideHeightC};
  for (int i = 0; i < wh::kTruckStationCount; ++i) {
    near(frame_of_station[i / 4], stations[i], t.ride_height_m[static_cast<std::size_t>(i)]);
  }
  // AND VDC2 carries every signal, its lateral acceleration still the seed observer's input
  near(wp::kMsgVdc2, "SteeringWheelAngle", t.steering_wheel_angle_rad);
  near(wp::kMsgVdc2, "YawRate", t.tractor_imu.yaw_rate_radps);
  near(wp::kMsgVdc2, "LongitudinalAcceleration", t.tractor_imu.accel_x_mps2);
  near(wp::kMsgVdc2, "LateralAcceleration", s.lateral_accel_mps2);
  // AND the speed and the road preview are the truck's sensors' readings
  near(wp::kMsgCcvs, "WheelBasedVehicleSpeed", t.speed_mps * 3.6);
  near(wp::kMsgRoadPreview, "RoadLeftAhead", t.preview_left_m);
  near(wp::kMsgRoadPreview, "RoadRightAhead", t.preview_right_m);
}

TEST(SensorNodes, TheLegacySuspensionFramesAreTheSameWithTheTruckSet) {
  for (long long k = 0; k < 30; ++k) {
    wh::SensorFrames with = wh::sensor_frames(truck_sample(k)), without = wh::sensor_frames(moving_truck(k));
    const auto find = [](const wh::SensorFrames& f, wp::MessageId id) {
      for (std::size_t i = 0; i < f.size(); ++i) {
        if (f.message[i] == id) return f.frame[i];
      }
      ADD_FAILURE() << "no " << wp::kMessages[id].name;
      return CanFrame{};
    };
    for (const wp::MessageId id : {wp::kMsgSuspensionA, wp::kMsgSuspensionB}) {
      const CanFrame a = find(with, id), b = find(without, id);
      EXPECT_EQ(a.id, b.id);
      EXPECT_EQ(std::vector<std::uint8_t>(a.data, a.data + 8), std::vector<std::uint8_t>(b.data, b.data + 8));
    }
  }
}

TEST(SensorNodes, TheTruckFramesGoOutEvery10msAndOnlyWithTheTruckSet) {
  const wp::MessageId truck_ids[] = {wp::kMsgAri, wp::kMsgAccs, wp::kMsgSsi, wp::kMsgSemitrailerImu,
                                     wp::kMsgRideHeightA, wp::kMsgRideHeightB, wp::kMsgRideHeightC};
  for (const long long steps_per_10ms : {10LL, 5LL}) {
    wh::SensorNodeOptions o;
    o.steps_per_10ms = steps_per_10ms;
    const long long steps_per_s = 100 * steps_per_10ms;
    const double step_ms = 1000.0 / static_cast<double>(steps_per_s);
    // GIVEN one second of samples with the truck's readings, from a step off a period boundary
    std::map<wp::MessageId, std::vector<long long>> sent_at, sent_without;
    for (long long k = 3; k < 3 + steps_per_s; ++k) {
      // WHEN the nodes send them, and the same samples without the truck set
      for (const CanFrame& f : wh::sensor_frames(truck_sample(k), o)) sent_at[read(f).id].push_back(k);
      for (const CanFrame& f : wh::sensor_frames(moving_truck(k), o)) sent_without[read(f).id].push_back(k);
    }
    // THEN each truck frame went out 100 times, evenly at its 10 ms table period
    for (const wp::MessageId id : truck_ids) {
      const wp::MessageDef& m = wp::kMessages[id];
      const auto& at = sent_at[id];
      EXPECT_EQ(static_cast<long long>(at.size()), 1000 / m.period_ms) << m.name;
      for (std::size_t i = 1; i < at.size(); ++i) {
        EXPECT_DOUBLE_EQ(static_cast<double>(at[i] - at[i - 1]) * step_ms, m.period_ms) << m.name;
      }
      // AND never without the truck set
      EXPECT_EQ(sent_without.count(id), 0u) << m.name;
    }
    EXPECT_EQ(sent_at.size(), 12u);  // the five of before and the seven truck frames
  }
  // AND the semitrailer IMU frame only when it is fitted, the truck frames only when enabled
  for (const CanFrame& f : wh::sensor_frames(truck_sample(0, false))) EXPECT_NE(read(f).id, wp::kMsgSemitrailerImu);
  wh::SensorNodeOptions off;
  off.truck = false;
  EXPECT_EQ(wh::sensor_frames(truck_sample(0), off).size(), 5u);
}

TEST(SensorNodes, WithTheTruckSetTheSuspensionFrameStillComesLast) {
  for (const wh::RoadFrames road : {wh::RoadFrames::kPreview, wh::RoadFrames::kPerWheel}) {
    wh::SensorNodeOptions o;
    o.road = road;
    for (long long k = 0; k < 100; ++k) {
      std::vector<wp::MessageId> order;
      for (const CanFrame& f : wh::sensor_frames(truck_sample(k), o)) order.push_back(read(f).id);
      std::vector<wp::MessageId> expected;
      if (k % 100 == 0) expected.push_back(wp::kMsgCcvs);
      if (k % 10 == 0) {
        for (const wp::MessageId id : {wp::kMsgVdc2, wp::kMsgAri, wp::kMsgAccs, wp::kMsgSsi, wp::kMsgSemitrailerImu,
                                       wp::kMsgRideHeightA, wp::kMsgRideHeightB, wp::kMsgRideHeightC}) {
          expected.push_back(id);
        }
      }
      if (road == wh::RoadFrames::kPreview) {
        expected.push_back(wp::kMsgRoadPreview);
      } else {
        expected.push_back(wp::kMsgRoadWheelA);
        expected.push_back(wp::kMsgRoadWheelB);
      }
      expected.push_back(wp::kMsgSuspensionA);
      expected.push_back(wp::kMsgSuspensionB);
      ASSERT_EQ(order, expected) << "step " << k;
      EXPECT_LE(order.size(), wh::SensorFrames::kCapacity);
    }
  }
}

TEST(SensorNodes, UnusableOptionsAreRefused) {
  wh::SensorNodeOptions o;
  o.steps_per_10ms = 0;
  EXPECT_THROW(wh::sensor_frames(moving_truck(0), o), std::invalid_argument);
  o = {};
  o.source = 254;  // the J1939 null address cannot send data
  EXPECT_THROW(wh::sensor_frames(moving_truck(0), o), std::invalid_argument);
  o.source = -2;
  EXPECT_THROW(wh::sensor_frames(moving_truck(0), o), std::invalid_argument);
}

}  // namespace

namespace {

// How many frames of each message the nodes send in one second of a truck under bus profile `name`.
std::map<wp::MessageId, int> frames_per_second(const std::string& name, bool suspension) {
  wh::SensorNodeOptions o;
  o.profile = wh::profile_inputs(name);
  o.suspension = suspension;
  std::map<wp::MessageId, int> n;
  for (long long k = 0; k < 1000; ++k) {
    for (const CanFrame& f : wh::sensor_frames(truck_sample(k), o)) ++n[read(f).id];
  }
  return n;
}

}  // namespace

TEST(SensorNodes, UnderABusProfileEachMessageGoesOutAtItsPeriod) {
  // GIVEN the truck with its sensor set on the 500 kbit/s profile, no legacy feed
  std::map<wp::MessageId, int> n = frames_per_second("j1939-500k", false);
  // THEN each message at the profile's period (docs/firmware.md), SSI not at all (nothing reads it)
  EXPECT_EQ(n[wp::kMsgCcvs], 10);
  EXPECT_EQ(n[wp::kMsgVdc2], 100);
  EXPECT_EQ(n[wp::kMsgAri], 100);
  EXPECT_EQ(n[wp::kMsgAccs], 50);
  EXPECT_EQ(n[wp::kMsgSemitrailerImu], 50);
  for (const wp::MessageId id : {wp::kMsgRideHeightA, wp::kMsgRideHeightB, wp::kMsgRideHeightC}) EXPECT_EQ(n[id], 100);
  EXPECT_EQ(n[wp::kMsgRoadPreview], 100);
  EXPECT_EQ(n.count(wp::kMsgSsi), 0u);
  EXPECT_EQ(n.count(wp::kMsgSuspensionA), 0u);
  EXPECT_EQ(n.count(wp::kMsgSuspensionB), 0u);
  // AND on 250 kbit/s every truck frame at 20 ms, CCVS and VDC2 as before
  n = frames_per_second("j1939-250k", false);
  for (const wp::MessageId id : {wp::kMsgAri, wp::kMsgAccs, wp::kMsgSemitrailerImu, wp::kMsgRideHeightA,
                                 wp::kMsgRideHeightB, wp::kMsgRideHeightC, wp::kMsgRoadPreview}) {
    EXPECT_EQ(n[id], 50) << wp::kMessages[id].name;
  }
  EXPECT_EQ(n[wp::kMsgCcvs], 10);
  EXPECT_EQ(n[wp::kMsgVdc2], 100);
  // AND on CAN FD one WL_SENSOR_FD (an FD frame with bit-rate switch) every ms carries the sample,
  // the semitrailer IMU a classic frame at 10 ms, no classic ride-height, ARI, ACCS or road frame
  n = frames_per_second("j1939-fd", false);
  EXPECT_EQ(n[wp::kMsgSensorFd], 1000);
  EXPECT_EQ(n[wp::kMsgSemitrailerImu], 100);
  for (const wp::MessageId id : {wp::kMsgAri, wp::kMsgAccs, wp::kMsgRideHeightA, wp::kMsgRoadPreview, wp::kMsgSsi}) {
    EXPECT_EQ(n.count(id), 0u) << wp::kMessages[id].name;
  }
  wh::SensorNodeOptions fd;
  fd.profile = wh::profile_inputs("j1939-fd");
  fd.suspension = false;
  for (const CanFrame& f : wh::sensor_frames(truck_sample(0), fd)) {
    const bool is_fd = read(f).id == wp::kMsgSensorFd;
    EXPECT_EQ(f.fd, is_fd);
    EXPECT_EQ(f.brs, is_fd);
    if (is_fd) {
      EXPECT_EQ(f.dlc, 32);
    }
  }
  // AND the seed's 1 kHz suspension frames only when asked for (a seed-8dof ECU)
  EXPECT_EQ(frames_per_second("j1939-500k", true)[wp::kMsgSuspensionB], 1000);
}

TEST(SensorNodes, AnUnknownBusProfileIsRefusedByName) {
  try {
    wh::profile_inputs("j1939-1m");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("j1939-1m"), std::string::npos);
  }
}
