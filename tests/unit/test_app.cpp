// The firmware application on an in-memory bus: what it sends and when, and what it does with
// every kind of bad input (docs/firmware.md lists the behaviours these tests pin down).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "wheelload/app/ecu_app.hpp"
#include "wheelload/hal/memory/memory_can_bus.hpp"
#include "wheelload/harness/bus_frames.hpp"
#include "wheelload/harness/scorer.hpp"
#include "wheelload/harness/sensor_nodes.hpp"
#include "wheelload/harness/simulation.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace wa = wheelload::app;
namespace wh = wheelload::harness;
namespace wp = wheelload::protocol;
namespace wo = wheelload::observer;
using wheelload::hal::CanFrame;
using wheelload::hal::CanStatus;
using wheelload::hal::memory::MemoryCanBus;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kSpeed_mps = 80.0 / 3.6;

// GIVEN-part shared by the tests: a static truck at 80 km/h on a flat road, every sensor node
// sending on time; the test may tamper with any frame through `tamper`.
// The firmware's defaults with the seed's estimator: the tests below that drive the seed's
// frame set (WL_SUSPENSION_A/B with a measured heave) through the application.
wa::EcuConfig seed_config() {
  wa::EcuConfig c = wa::default_ecu_config();
  c.estimator = wa::EstimatorKind::kSeed8Dof;
  c.road_period_us = c.tick_us;  // the seed's bench feed: a road frame with every 1 kHz sample
  return c;
}

class EcuOnBus : public ::testing::Test {
 protected:
  // Ideal sensors on a flat road send the same value for ever, which the stuck-sensor check
  // (tested on its own below) would rightly take for a frozen sensor: it is off here.
  static wa::EcuConfig ideal_sensor_config() {
    wa::EcuConfig c = wa::default_ecu_config();
    c.stuck_timeout_us = 0;
    c.estimator = wa::EstimatorKind::kSeed8Dof;  // these tests drive the seed's frame set
    return c;
  }
  EcuOnBus() : hub_(2, 1024), app_(ideal_sensor_config(), wo::reference_vehicle(), hub_.node(1)) {}

  // One millisecond: the sensor frames of this instant, then the ECU's tick.
  void tick_once(bool send_deflection = true) {
    const std::uint64_t t_us = k_ * 1000ull;
    hub_.set_time_us(t_us);
    wh::SensorSample s;  // flat road, static suspension
    s.step = k_;
    s.speed_mps = kSpeed_mps;
    s.lateral_accel_mps2 = lateral_mps2_;
    wh::SensorNodeOptions o;
    o.sample_counter = false;  // no sample counter: outputs phased by tick count
    o.suspension = send_deflection;
    for (const CanFrame& f : wh::sensor_frames(s, o)) hub_.node(0).send(f);
    app_.tick(t_us);
    CanFrame f;
    tick_frames_.clear();
    while (hub_.node(0).receive(f) == CanStatus::kOk) {
      tick_frames_.push_back(f);
      const wp::MessageId id = wh::absorb_ecu_frame(f, report_);
      ++sent_[id];
      if (id == wp::kMsgLoadsA) last_loads_raw_ = wp::extract_raw(f.data, 0, 16);
    }
    ++k_;
  }
  void run_ms(int ms, bool send_deflection = true) {
    for (int i = 0; i < ms; ++i) tick_once(send_deflection);
  }
  double t_s() const { return static_cast<double>(k_) * 1e-3; }

  MemoryCanBus hub_;
  wa::EcuApp<float> app_;
  wh::EcuReport report_;
  std::map<int, int> sent_;
  std::vector<CanFrame> tick_frames_;  ///< what the ECU sent in the last tick
  std::uint32_t last_loads_raw_ = 0;
  long long k_ = 0;
  double lateral_mps2_ = 0.0;
};

}  // namespace

TEST_F(EcuOnBus, StaticTruckOnAFlatRoadReportsItsStaticLoads) {
  // WHEN it runs for 1 s
  run_ms(1000);
  // THEN the loads are valid and sum to the weight, the LTRs are zero, the Vehicle Weight
  // frames give each axle's static load, and the status says converged with every input fresh
  const auto st = wo::static_loads(wo::reference_vehicle());
  ASSERT_TRUE(report_.loads_valid);
  double sum = 0.0;
  for (double f : report_.load_N) sum += f;
  EXPECT_NEAR(sum, st.total_weight_N, 0.002 * st.total_weight_N);
  EXPECT_NEAR(report_.vehicle_ltr, 0.0, 1e-3);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(report_.axle_ltr[j], 0.0, 1e-3);
  // AND the next Vehicle Weight frames (every second, the first at 0 s before the loads were
  // valid) give each of the six real axles its group's static weight shared equally: the steer
  // axle alone, the two drive axles and the three semitrailer axles each a half / a third
  run_ms(1);
  const auto& w = report_.axle_weight_kg;
  const double group_kg[3] = {(st.wheel_N[0] + st.wheel_N[1]) / 9.81, (st.wheel_N[2] + st.wheel_N[3]) / 9.81,
                              (st.wheel_N[4] + st.wheel_N[5]) / 9.81};
  EXPECT_NEAR(w[0], group_kg[0], 0.5);
  EXPECT_NEAR(w[1] + w[2], group_kg[1], 0.5);
  EXPECT_NEAR(w[1], w[2], 0.5);
  EXPECT_NEAR(w[3] + w[4] + w[5], group_kg[2], 0.5);
  EXPECT_NEAR(w[3], w[5], 0.5);
  double total_kg = 0.0;
  for (double kg : w) total_kg += kg;
  EXPECT_NEAR(total_kg, st.total_weight_N / 9.81, 1.5);
  ASSERT_TRUE(report_.have_status);
  EXPECT_EQ(report_.converged, 1);
  EXPECT_EQ(report_.deflection_fresh, 1);
  EXPECT_EQ(report_.speed_fresh, 1);
  EXPECT_EQ(report_.lateral_fresh, 1);
  EXPECT_EQ(report_.road_fresh, 1);
  EXPECT_EQ(report_.rejected_frames, 0);
}

TEST_F(EcuOnBus, FramesGoOutAtTheirPeriods) {
  // WHEN it runs for exactly 2 s
  run_ms(2000);
  // THEN each frame was sent at its period in the default bus profile (issue 16: the loads and
  // LTR every 20 ms, the diagnostics only on request), and the status sequence counts up
  EXPECT_EQ(sent_[wp::kMsgLoadsA], 100);
  EXPECT_EQ(sent_[wp::kMsgLoadsB], 100);
  EXPECT_EQ(sent_[wp::kMsgLtr], 100);
  EXPECT_EQ(sent_[wp::kMsgStateB], 0);
  // (the status frame: 20 at its period, and one more at once when the road under the last axle
  // became known, 0.43 s in, one when the observer was found converged 50 steps later, and one
  // when the integrity window had filled and the loads became valid; none more once nothing
  // changes)
  EXPECT_EQ(sent_[wp::kMsgStatus], 23);
  EXPECT_EQ(sent_[wp::kMsgStatusB], 23);  // with every status frame
  EXPECT_EQ(sent_[wp::kMsgVehicleWeight], 12);  // one per real axle, every second
  EXPECT_EQ(sent_[wp::kMsgCombinationWeight], 2);
  EXPECT_EQ(sent_[wp::kMsgAcknowledgment], 0);  // only ever an answer
  EXPECT_EQ(report_.sequence, 22);  // 0..22: 23 frames
  const int status_before = sent_[wp::kMsgStatus];
  run_ms(1000);
  EXPECT_EQ(sent_[wp::kMsgStatus] - status_before, 10);
  EXPECT_EQ(app_.counters().send_failures, 0u);
}

namespace {
/// A J1939 Request for `pgn` from `requester` to `destination`, `dlc` bytes.
CanFrame request_frame(std::uint32_t pgn, std::uint8_t destination, std::uint8_t requester = 0xF9,
                       std::uint8_t dlc = 3) {
  CanFrame f;
  f.id = wp::make_j1939_id(6, 0xEA00, requester, destination);
  f.extended = true;
  f.dlc = dlc;
  wp::encode_view(wp::Request<double>{static_cast<double>(pgn)}, f.data);
  return f;
}
std::vector<CanFrame> of_message(const std::vector<CanFrame>& frames, wp::MessageId id) {
  std::vector<CanFrame> out;
  for (const CanFrame& f : frames)
    if (wp::find_message(wp::pgn_of(f.id)) == id) out.push_back(f);
  return out;
}
}  // namespace

TEST_F(EcuOnBus, ARequestForVehicleWeightIsAnsweredWithEveryAxleWithinAStep) {
  run_ms(1500);  // loads valid; the periodic VW went out at 1.0 s, the next is due at 2.0 s
  // WHEN a diagnostic tool (0xF9) asks this ECU (0x3A) for PGN 65258
  hub_.node(0).send(request_frame(65258, wp::kSaWheelload));
  run_ms(1);
  // THEN within that tick six VW frames go out, axle locations 0x1F..0x6F, valid weights
  const auto vw = of_message(tick_frames_, wp::kMsgVehicleWeight);
  ASSERT_EQ(vw.size(), 6u);
  for (std::size_t j = 0; j < 6; ++j) {
    EXPECT_EQ(vw[j].data[0], 0x10 * (j + 1) + 0xF) << j;
    EXPECT_EQ(wp::classify_raw(wp::extract_raw(vw[j].data, 8, 16), 16), wp::RawState::kValid) << j;
  }
  EXPECT_EQ(app_.counters().requests_answered, 1u);
  EXPECT_TRUE(of_message(tick_frames_, wp::kMsgAcknowledgment).empty());
  // AND a global request for CVW is answered too, and nothing is sent twice
  hub_.node(0).send(request_frame(65136, wp::kGlobalAddress));
  run_ms(1);
  EXPECT_EQ(of_message(tick_frames_, wp::kMsgCombinationWeight).size(), 1u);
  EXPECT_TRUE(of_message(tick_frames_, wp::kMsgVehicleWeight).empty());
  EXPECT_EQ(app_.counters().requests_answered, 2u);
}

TEST_F(EcuOnBus, ARequestBeforeTheLoadsAreValidSaysNotAvailable) {
  run_ms(100);
  hub_.node(0).send(request_frame(65258, wp::kSaWheelload));
  run_ms(1);
  const auto vw = of_message(tick_frames_, wp::kMsgVehicleWeight);
  ASSERT_EQ(vw.size(), 6u);
  for (const CanFrame& f : vw) EXPECT_EQ(wp::extract_raw(f.data, 8, 16), 0xFFFFu);
}

TEST_F(EcuOnBus, ARequestToUsForAnUnknownPgnGetsOneNackAGlobalOneNothing) {
  run_ms(50);
  // WHEN 0xF9 asks this ECU for PGN 0xFF99 (which it does not send)
  hub_.node(0).send(request_frame(0xFF99, wp::kSaWheelload));
  run_ms(1);
  // THEN one NACK goes to global: control 1, group function n/a, requester 0xF9, the PGN
  const auto ack = of_message(tick_frames_, wp::kMsgAcknowledgment);
  ASSERT_EQ(ack.size(), 1u);
  EXPECT_EQ(ack[0].id, 0x18E8FF3Au);
  const std::uint8_t nack[8] = {0x01, 0xFF, 0xFF, 0xFF, 0xF9, 0x99, 0xFF, 0x00};
  for (int b = 0; b < 8; ++b) EXPECT_EQ(ack[0].data[b], nack[b]) << "byte " << b;
  EXPECT_EQ(app_.counters().requests_nacked, 1u);
  // WHEN the same request goes to global THEN nothing answers it (J1939-21: no NACK to a global request)
  const auto ignored = app_.counters().frames_ignored;
  hub_.node(0).send(request_frame(0xFF99, wp::kGlobalAddress));
  run_ms(1);
  EXPECT_TRUE(of_message(tick_frames_, wp::kMsgAcknowledgment).empty());
  EXPECT_EQ(app_.counters().requests_nacked, 1u);
  EXPECT_EQ(app_.counters().frames_ignored, ignored + 1);
  // WHEN a request for VW is addressed to another node (0x17) THEN it is that node's business
  hub_.node(0).send(request_frame(65258, 0x17));
  run_ms(1);
  EXPECT_TRUE(of_message(tick_frames_, wp::kMsgVehicleWeight).empty());
  EXPECT_EQ(app_.counters().requests_answered, 0u);
  // WHEN a request asks for the acknowledgment itself THEN it too is NACKed (it is only an answer)
  hub_.node(0).send(request_frame(59392, wp::kSaWheelload, 0x21));
  run_ms(1);
  ASSERT_EQ(of_message(tick_frames_, wp::kMsgAcknowledgment).size(), 1u);
  EXPECT_EQ(of_message(tick_frames_, wp::kMsgAcknowledgment)[0].data[4], 0x21);
}

TEST_F(EcuOnBus, AMalformedRequestIsRejectedAndCounted) {
  run_ms(50);
  const auto dlc_before = app_.counters().rejected_dlc;
  // WHEN a request for VW arrives with 2 data bytes
  hub_.node(0).send(request_frame(65258, wp::kSaWheelload, 0xF9, 2));
  run_ms(1);
  // THEN nothing answers it, it is counted as a DLC rejection and the status frame shows it
  EXPECT_TRUE(of_message(tick_frames_, wp::kMsgVehicleWeight).empty());
  EXPECT_TRUE(of_message(tick_frames_, wp::kMsgAcknowledgment).empty());
  EXPECT_EQ(app_.counters().rejected_dlc, dlc_before + 1);
  EXPECT_EQ(app_.counters().requests_answered, 0u);
  run_ms(100);
  EXPECT_EQ(report_.rejected_frames, 1);
  // AND a padded 8-byte request (as some tools send) is taken
  hub_.node(0).send(request_frame(65258, wp::kSaWheelload, 0xF9, 8));
  run_ms(1);
  EXPECT_EQ(of_message(tick_frames_, wp::kMsgVehicleWeight).size(), 6u);
}

TEST_F(EcuOnBus, TheSecondStatusFrameSaysCalibrationOkAndNoPayloadEstimateYet) {
  run_ms(1);
  const auto b = of_message(tick_frames_, wp::kMsgStatusB);
  ASSERT_EQ(b.size(), 1u);
  wp::StatusB<double> v;
  const wp::FieldMask valid = wp::decode_view(b[0].data, v);
  EXPECT_EQ(valid, wp::field_bit(&wp::StatusB<double>::calibration_status));
  EXPECT_EQ(v.calibration_status, 0.0);
  EXPECT_EQ(wp::extract_raw(b[0].data, 4, 2), 3u) << "PayloadState: not available";
  EXPECT_EQ(wp::extract_raw(b[0].data, 6, 2), 3u) << "PayloadValid: not available";
}

TEST_F(EcuOnBus, NoLoadsUntilTheRoadUnderEveryAxleIsKnown) {
  // GIVEN the preview sensor 2 m ahead of the front axle and the semitrailer axle 7.63 m behind it
  const double fill_s = (7.63 + 2.0) / kSpeed_mps;
  // WHEN the truck has not yet driven that far THEN the load frames say "not available"
  run_ms(static_cast<int>(fill_s * 1000.0) - 30);
  EXPECT_FALSE(report_.loads_valid);
  EXPECT_EQ(last_loads_raw_, 0xFFFFu);
  // AND once it has and the integrity monitor's window (20 sensor periods, 0.2 s) has filled
  // with innovations the model explains, they carry values
  run_ms(60);
  EXPECT_FALSE(report_.loads_valid);
  run_ms(220);
  EXPECT_TRUE(report_.loads_valid);
}

TEST_F(EcuOnBus, WrongDlcIsRejectedCountedAndHarmless) {
  run_ms(800);  // road known under every axle (0.43 s), integrity window filled (0.2 s)
  // WHEN a suspension frame arrives with 6 data bytes
  CanFrame bad = wh::make_frame(wp::kMsgSuspensionA, std::array<double, 4>{0.1, 0.1, 0.1, 0.1});
  bad.dlc = 6;
  hub_.node(0).send(bad);
  run_ms(100);
  // THEN it is counted and its values are not used
  EXPECT_EQ(app_.counters().rejected_dlc, 1u);
  EXPECT_TRUE(report_.loads_valid);
  EXPECT_NEAR(report_.q[0], 0.0, 1e-4);
}

TEST_F(EcuOnBus, NotAvailableAndErrorValuesAreRejected) {
  run_ms(800);  // road known under every axle (0.43 s), integrity window filled (0.2 s)
  // WHEN frames carry the J1939 not-available and error codes
  const double na[4] = {0.0, 0.0, kNaN, 0.0};
  hub_.node(0).send(wh::make_frame(wp::kMsgSuspensionB, na));
  CanFrame err = wh::make_frame(wp::kMsgSuspensionA, std::array<double, 4>{0, 0, 0, 0});
  wp::insert_raw(err.data, 16, 16, 0xFE05);
  hub_.node(0).send(err);
  run_ms(50);
  // THEN both are counted as rejected values and the status frame reports them
  EXPECT_EQ(app_.counters().rejected_value, 2u);
  run_ms(100);
  EXPECT_EQ(report_.rejected_frames, 2);
  EXPECT_TRUE(report_.loads_valid);
}

TEST_F(EcuOnBus, ASensorFrameFromAnUnexpectedSourceIsIgnored) {
  run_ms(800);  // road known under every axle (0.43 s), integrity window filled (0.2 s)
  const auto before = report_.load_N;
  // WHEN another node (source 0x77) sends suspension frames claiming 50 mm deflections
  for (int i = 0; i < 50; ++i) {
    hub_.node(0).send(wh::make_frame(wp::kMsgSuspensionA, std::array<double, 4>{0.05, 0.05, 0.05, 0.05}, 0x77));
    run_ms(1);
  }
  run_ms(20);
  // THEN they are counted and do not move the estimate
  EXPECT_EQ(app_.counters().rejected_source, 50u);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(report_.load_N[i], before[i], 20.0);
}

TEST_F(EcuOnBus, ASilentSensorIsFlaggedWithinItsTimeoutAndTheEstimateRecovers) {
  run_ms(800);  // road known under every axle (0.43 s), integrity window filled (0.2 s)
  const auto restarts = app_.counters().observer_restarts;
  // WHEN the suspension sensors go silent
  run_ms(20, false);
  run_ms(20, false);
  // THEN within the 20 ms timeout plus one output period the loads are "not available"
  EXPECT_FALSE(report_.loads_valid);
  EXPECT_EQ(last_loads_raw_, 0xFFFFu);
  run_ms(100, false);
  EXPECT_EQ(report_.deflection_fresh, 0);
  // AND when they come back, the observer restarts from the measurement and the loads return
  run_ms(100);
  EXPECT_TRUE(report_.loads_valid);
  EXPECT_EQ(report_.deflection_fresh, 1);
  EXPECT_EQ(app_.counters().observer_restarts, restarts + 1);
}

TEST_F(EcuOnBus, AFloodOfOtherTrafficCostsBoundedWorkPerTick) {
  run_ms(800);  // road known under every axle (0.43 s), integrity window filled (0.2 s)
  // WHEN 600 frames of unrelated traffic arrive at once
  for (int i = 0; i < 600; ++i) {
    CanFrame other;
    other.id = wp::make_j1939_id(6, 0xFECA, 0x21);
    other.dlc = 8;
    hub_.node(0).send(other);
  }
  const auto before = app_.counters().frames_received;
  tick_once();
  // THEN one tick handles at most its budget and says it hit it
  EXPECT_LE(app_.counters().frames_received - before, 48u);
  EXPECT_GE(app_.counters().receive_budget_hits, 1u);
  // AND the backlog drains over the next ticks and the estimate carries on
  run_ms(200);
  EXPECT_EQ(app_.counters().frames_ignored, 600u);
  EXPECT_TRUE(report_.loads_valid);
}

TEST_F(EcuOnBus, LateTicksAreCountedAsMissedPeriods) {
  run_ms(800);  // road known under every axle (0.43 s), integrity window filled (0.2 s)
  // WHEN the loop comes 3 ms late once
  k_ += 3;
  run_ms(1);
  // THEN three periods are counted missed
  EXPECT_EQ(app_.counters().missed_periods, 3u);
}

TEST_F(EcuOnBus, GarbageInOurPgnsNeverProducesANonFiniteEstimate) {
  run_ms(800);  // road known under every axle (0.43 s), integrity window filled (0.2 s)
  // WHEN 2000 frames with our input PGNs and arbitrary bytes arrive among the real ones
  std::uint64_t x = 88172645463325252ull;
  const wp::MessageId inputs[] = {wp::kMsgSuspensionA, wp::kMsgSuspensionB, wp::kMsgVdc2, wp::kMsgCcvs, wp::kMsgRoadPreview};
  for (int i = 0; i < 2000; ++i) {
    CanFrame g;
    const wp::MessageId id = inputs[i % 5];
    g.id = wp::make_j1939_id(3, wp::kMessages[id].pgn, wp::kMessages[id].default_source);
    g.dlc = static_cast<std::uint8_t>(i % 9);
    for (auto& b : g.data) {
      x ^= x << 13, x ^= x >> 7, x ^= x << 17;
      b = static_cast<std::uint8_t>(x);
    }
    hub_.node(0).send(g);
    if (i % 10 == 0) run_ms(1);
  }
  run_ms(300);
  // THEN the state and loads stay finite, and the firmware keeps reporting
  EXPECT_TRUE(app_.observer_state().x1().allFinite());
  EXPECT_TRUE(app_.observer_state().x2().allFinite());
  EXPECT_TRUE(app_.loads().load_N.allFinite());
  EXPECT_GT(app_.counters().rejected_total(), 0u);
  EXPECT_TRUE(report_.have_status);
}

TEST(RoadDelayLine, ReadsBackWhatWasWrittenAtTheSameDistance) {
  // GIVEN a ramp road (elevation = 1 mm per m) written at the preview point as the truck moves
  // 22 mm per tick
  wa::RoadDelayLine<float> line;
  for (int k = 0; k < 600; ++k) {
    const float s = 2.0f + 0.0222f * static_cast<float>(k);
    line.write(s, 0.001f * s, -0.001f * s);
  }
  // THEN any covered distance reads back the ramp, and uncovered ones are refused
  float u = 0.0f;
  ASSERT_TRUE(line.read(5.0f, 0, u));
  EXPECT_NEAR(u, 0.005f, 2e-5f);
  ASSERT_TRUE(line.read(9.31f, 1, u));
  EXPECT_NEAR(u, -0.00931f, 2e-5f);
  EXPECT_FALSE(line.read(1.0f, 0, u));   // behind the first sample
  EXPECT_FALSE(line.read(20.0f, 0, u));  // not driven yet
}

TEST(RoadDelayLine, ForgetsBeyondItsCapacityAndSurvivesARebase) {
  wa::RoadDelayLine<float> line;
  for (int k = 0; k < 2000; ++k) line.write(0.02f * static_cast<float>(k), 0.01f, 0.02f);
  float u = 0.0f;
  EXPECT_FALSE(line.read(1.0f, 0, u));  // more than 1024 bins back
  EXPECT_TRUE(line.read(39.0f, 1, u));
  EXPECT_NEAR(u, 0.02f, 1e-5f);
}

TEST(RoadDelayLine, AFootprintReadAsOneRunIsTheSameAsReadPointByPoint) {
  // GIVEN a rough road stored past a ring boundary (1024 bins), at distances that are not on bins
  wa::RoadDelayLine<float> line;
  for (int k = 0; k < 1500; ++k) {
    const float s = 0.0173f * static_cast<float>(k);
    line.write(s, 0.004f * std::sin(0.7f * static_cast<float>(k)), 0.003f * std::cos(1.3f * static_cast<float>(k)));
  }
  for (float s0 : {6.0f, 10.2345f, 17.6543f, 20.47f}) {  // 20.47 m: the run wraps the ring's end
    for (int side = 0; side < 2; ++side) {
      float run[11];
      ASSERT_TRUE(line.read_run(s0, side, 11, run)) << s0;
      for (int k = 0; k < 11; ++k) {
        float one = 0.0f;
        ASSERT_TRUE(line.read(s0 + 0.02f * static_cast<float>(k), side, one));
        // THEN each point is read()'s, up to float rounding of the distance (1e-4 of a bin)
        EXPECT_NEAR(run[k], one, 1e-6f) << s0 << " point " << k;
      }
    }
  }
  // AND a run reaching past what is stored is refused, as its last point's read() is
  float run[11];
  EXPECT_FALSE(line.read_run(25.8f, 0, 11, run));
  EXPECT_FALSE(line.read_run(1.0f, 0, 11, run));  // forgotten
}

TEST(EcuSampleCounter, FastFramesGoOutInPhaseWithTheSampleCounterAndNameTheSample) {
  // GIVEN an ECU that has been ticking for a while (its own tick count is at some arbitrary
  // phase) and sensor frames that start carrying a rolling sample counter from 3
  MemoryCanBus hub(2, 256);
  wa::EcuApp<float> app(seed_config(), wo::reference_vehicle(), hub.node(1));
  for (int k = 0; k < 7; ++k) app.tick(static_cast<std::uint64_t>(k) * 1000);
  std::vector<int> answered_at, answered;
  for (int n = 0; n < 1500; ++n) {
    const int counter = (3 + n) % wp::kSampleCounterModulo;
    const std::uint64_t t_us = static_cast<std::uint64_t>(7 + n) * 1000;
    hub.set_time_us(t_us);
    wh::SensorSample s;  // at 80 km/h on a flat road
    s.step = n;
    s.speed_mps = kSpeed_mps;
    wh::SensorNodeOptions o;
    o.sample_counter_phase = 3;
    for (const CanFrame& f : wh::sensor_frames(s, o)) hub.node(0).send(f);
    app.tick(t_us);
    CanFrame f;
    wh::EcuReport r;
    while (hub.node(0).receive(f) == CanStatus::kOk) {
      if (wh::absorb_ecu_frame(f, r) == wp::kMsgLoadsB && r.answered_sample >= 0) {
        answered_at.push_back(counter);
        answered.push_back(r.answered_sample);
      }
    }
  }
  // THEN every WL_LOADS_B goes out on a sample whose counter is a multiple of its period in
  // ticks (20 in the default bus profile, issue 16) and names it
  ASSERT_GT(answered.size(), 50u);
  for (std::size_t i = 0; i < answered.size(); ++i) {
    EXPECT_EQ(answered_at[i] % 20, 0);
    EXPECT_EQ(answered[i], answered_at[i]);
  }
}

// A small truck-side bench for the stuck-sensor check: the sensor nodes send `deflection_m` on
// every coordinate, the truck drives at `speed_kmh`, the ECU runs with its default config.
struct StuckBench {
  MemoryCanBus hub{2, 256};
  wa::EcuApp<float> app{seed_config(), wo::reference_vehicle(), hub.node(1)};
  wh::EcuReport report;
  long long k = 0;
  void run_ms(int ms, double speed_kmh, double deflection_m, bool wiggle = false) {
    for (int i = 0; i < ms; ++i, ++k) {
      const std::uint64_t t_us = static_cast<std::uint64_t>(k) * 1000;
      hub.set_time_us(t_us);
      wh::SensorSample s;  // on a flat road
      s.step = k;
      s.speed_mps = speed_kmh / 3.6;
      // `wiggle`: one bit (10 um) up and down on every coordinate, as any real sensor's noise does
      s.y.setConstant(deflection_m + (wiggle && (k % 2 == 1) ? 1e-5 : 0.0));
      wh::SensorNodeOptions o;
      o.sample_counter = false;
      for (const CanFrame& f : wh::sensor_frames(s, o)) hub.node(0).send(f);
      app.tick(t_us);
      CanFrame f;
      while (hub.node(0).receive(f) == CanStatus::kOk) wh::absorb_ecu_frame(f, report);
    }
  }
};

TEST(StuckSensorCheck, AValueHeldWhileMovingIsFlaggedOnlyAfterTheTimeoutAndOnlyWhileMoving) {
  StuckBench b;
  const std::uint32_t timeout_ms = b.app.config().stuck_timeout_us / 1000;
  // GIVEN a truck standing for 2 s with every sensor holding one value: normal when standing
  b.run_ms(2000, 0.0, 0.001);
  EXPECT_TRUE(b.app.deflection_plausible());
  EXPECT_EQ(b.app.counters().stuck_detections, 0u);
  // AND crawling below the check's minimum speed for 2 s more: still not judged
  b.run_ms(2000, 3.6 * static_cast<double>(b.app.config().stuck_min_speed_mps) * 0.9, 0.001);
  EXPECT_TRUE(b.app.deflection_plausible());
  // WHEN it drives at 80 km/h with the values still held THEN it is plausible until the stuck
  // timeout has run from the moment it moved (the stop does not count), and frozen after it
  b.run_ms(static_cast<int>(timeout_ms) - 5, 80.0, 0.001);
  EXPECT_TRUE(b.app.deflection_plausible());
  b.run_ms(10, 80.0, 0.001);
  EXPECT_FALSE(b.app.deflection_plausible());
  EXPECT_EQ(b.app.counters().stuck_detections, 1u);
  EXPECT_EQ(b.report.deflection_plausible, 0);  // the status frame said so at once
  EXPECT_FALSE(b.app.loads_valid());
  // AND one detection however long it lasts; a moving value clears it at once
  b.run_ms(500, 80.0, 0.001);
  EXPECT_EQ(b.app.counters().stuck_detections, 1u);
  b.run_ms(20, 80.0, 0.001, true);
  EXPECT_TRUE(b.app.deflection_plausible());
  EXPECT_EQ(b.report.deflection_plausible, 1);
  // AND a sensor whose values change by a bit at a time is never taken for frozen
  b.run_ms(3000, 80.0, 0.001, true);
  EXPECT_TRUE(b.app.deflection_plausible());
  EXPECT_EQ(b.app.counters().stuck_detections, 1u);
}

TEST(EcuConfigCheck, EachUnusableFieldIsNamedAndTheDefaultsPass) {
  EXPECT_EQ(wa::config_problem(wa::default_ecu_config()), nullptr);
  const auto problem = [](auto change) {
    wa::EcuConfig c = wa::default_ecu_config();
    change(c);
    const char* p = wa::config_problem(c);
    return std::string(p ? p : "");
  };
  EXPECT_NE(problem([](wa::EcuConfig& c) { c.tick_us = 0; }).find("tick_us"), std::string::npos);
  EXPECT_NE(problem([](wa::EcuConfig& c) { c.max_frames_per_receive = 0; }).find("max_frames_per_receive"), std::string::npos);
  EXPECT_NE(problem([](wa::EcuConfig& c) { c.deflection_timeout_us = 500; }).find("deflection_timeout_us"), std::string::npos);
  EXPECT_NE(problem([](wa::EcuConfig& c) { c.allowed_count[0] = 9; }).find("allowed_count"), std::string::npos);
  EXPECT_NE(problem([](wa::EcuConfig& c) { c.bandwidth_hz = std::numeric_limits<float>::quiet_NaN(); }).find("bandwidth_hz"),
            std::string::npos);
  // a 15 Hz observer stepped at 50 Hz: omega dt = 1.9, beyond what the explicit step can follow
  EXPECT_NE(problem([](wa::EcuConfig& c) { c.tick_us = 20000; }).find("bandwidth_hz"), std::string::npos);
  // damping 10 at the default 15 Hz and 1 kHz: 2 zeta omega dt = 1.9; the explicit step is still
  // stable, but one of its modes is z = -0.89: the estimate rings at half the step rate. Damping
  // 5 (0.94: modes 0.99 and 0.06) is accepted
  EXPECT_NE(problem([](wa::EcuConfig& c) { c.damping = 10.0f; }).find("damping x bandwidth"), std::string::npos);
  EXPECT_EQ(problem([](wa::EcuConfig& c) { c.damping = 5.0f; }), "");
  EXPECT_NE(problem([](wa::EcuConfig& c) { c.heave_band_m = 0.0f; }).find("heave_band_m"), std::string::npos);
  EXPECT_NE(problem([](wa::EcuConfig& c) { c.preview_distance_m = 30.0f; }).find("preview_distance_m"), std::string::npos);
  EXPECT_NE(problem([](wa::EcuConfig& c) { c.start_offset_roll_rad = INFINITY; }).find("start_offset"), std::string::npos);
  EXPECT_NE(problem([](wa::EcuConfig& c) { c.converged_dwell_steps = 0; }).find("converged_dwell_steps"), std::string::npos);
  EXPECT_NE(problem([](wa::EcuConfig& c) { c.converged_lost_steps = 0; }).find("converged_lost_steps"), std::string::npos);
  EXPECT_NE(problem([](wa::EcuConfig& c) { c.converged_lost_band_factor = 0.5f; }).find("converged_lost_band_factor"),
            std::string::npos);
}

TEST(EcuConfigCheck, AnAppGivenAnUnusableConfigurationRunsButNeverPutsLoadsOnTheBus) {
  // GIVEN a configuration with a zero tick (a division by zero in a naive firmware)
  wa::EcuConfig c = wa::default_ecu_config();
  c.tick_us = 0;
  MemoryCanBus hub(2, 256);
  wa::EcuApp<float> app(c, wo::reference_vehicle(), hub.node(1));
  ASSERT_NE(app.config_error(), nullptr);
  // WHEN the healthy sensor stream of a moving truck arrives for 2 s
  wh::EcuReport r;
  for (int k = 0; k < 2000; ++k) {
    const std::uint64_t t_us = static_cast<std::uint64_t>(k) * 1000;
    hub.set_time_us(t_us);
    wh::SensorSample s;  // at 80 km/h on a flat road, the sensors' noise a bit up and down
    s.step = k;
    s.speed_mps = kSpeed_mps;
    s.y.setConstant((k % 2) * 1e-5);
    wh::SensorNodeOptions o;
    o.lateral = false;  // (no VDC2)
    o.sample_counter = false;
    for (const CanFrame& f : wh::sensor_frames(s, o)) hub.node(0).send(f);
    app.tick(t_us);
    CanFrame f;
    while (hub.node(0).receive(f) == CanStatus::kOk) wh::absorb_ecu_frame(f, r);
    ASSERT_FALSE(app.loads_valid()) << "at " << k << " ms";
  }
  // THEN it ran on the default periods (status frames every 100 ms) and said LoadsValid = 0
  EXPECT_TRUE(r.have_status);
  EXPECT_GE(r.status_frames, 20);
  EXPECT_EQ(r.status_loads_valid, 0);
  EXPECT_FALSE(r.loads_valid);
}

// ------------------------------------------------------------------ ObserverConverged on a drive
namespace {

/// The firmware (float, as on the ECU) behind the in-memory bus, driven by the harness with the
/// default scenario's plant, road and sensors (10 mm, 10 mm and 5 mrad start-up errors), with
/// an optional sensor fault: `alter` may change the measured q before it is sent, `silent` drops
/// both suspension frames. Keeps app.converged() of every step.
class DrivenEcu final : public wh::Estimator {
 public:
  struct Fault {
    std::function<void(double t_s, wh::Vec8& y)> alter;
    std::function<bool(double t_s)> silent;
  };
  DrivenEcu(const wheelload::scenario::Scenario& s, Fault fault)
      : fault_(std::move(fault)), hub_(2, 256), app_(wh::ecu_config_for(s), wo::reference_vehicle(), hub_.node(1)) {}
  std::string name() const override { return "ecu-converged-test"; }
  void start(const wh::SensorSample&) override {}
  wh::Estimate estimate(const wh::SensorSample& now) override {
    const auto t_us = static_cast<std::uint64_t>(std::llround(now.t_s * 1e6));
    hub_.set_time_us(t_us);
    auto& tx = hub_.node(0);
    wh::SensorSample s = now;
    if (fault_.alter) fault_.alter(now.t_s, s.y);
    wh::SensorNodeOptions o;
    o.suspension = !(fault_.silent && fault_.silent(now.t_s));
    for (const CanFrame& f : wh::sensor_frames(s, o)) tx.send(f);
    app_.tick(t_us);
    const long before = report_.load_frames;
    CanFrame f;
    while (tx.receive(f) == CanStatus::kOk) wh::absorb_ecu_frame(f, report_);
    t_s_.push_back(now.t_s);
    converged_.push_back(app_.converged());
    running_.push_back(app_.running());
    return wh::estimate_from_report(report_, report_.load_frames != before);
  }
  void update(const wh::SensorSample&, double) override {}
  int report_every_steps() const override { return 10; }

  /// Share of the steps in [from_s, to_s) with the flag set.
  double share(double from_s, double to_s) const {
    long n = 0, set = 0;
    for (std::size_t k = 0; k < t_s_.size(); ++k) {
      if (t_s_[k] < from_s - 1e-9 || t_s_[k] >= to_s - 1e-9) continue;
      ++n;
      set += converged_[k] ? 1 : 0;
    }
    return n > 0 ? static_cast<double>(set) / static_cast<double>(n) : 0.0;
  }
  /// The first time at or after from_s when the flag is `value` (infinity: never).
  double first(bool value, double from_s) const {
    for (std::size_t k = 0; k < t_s_.size(); ++k) {
      if (t_s_[k] >= from_s - 1e-9 && converged_[k] == value) return t_s_[k];
    }
    return std::numeric_limits<double>::infinity();
  }
  /// The flag at the step of time t_s.
  bool converged_at(double t_s) const {
    for (std::size_t k = 0; k < t_s_.size(); ++k) {
      if (std::abs(t_s_[k] - t_s) < 1e-9) return converged_[k];
    }
    return false;
  }
  /// The first time the loads were valid (the observer ran).
  double first_running() const {
    for (std::size_t k = 0; k < t_s_.size(); ++k) {
      if (running_[k]) return t_s_[k];
    }
    return std::numeric_limits<double>::infinity();
  }
  const wh::EcuReport& report() const { return report_; }

 private:
  Fault fault_;
  MemoryCanBus hub_;
  wa::EcuApp<float> app_;
  wh::EcuReport report_;
  std::vector<double> t_s_;
  std::vector<bool> converged_, running_;
};

struct Drive {
  std::unique_ptr<DrivenEcu> ecu;
  wh::RunResult result;
};

Drive drive(double duration_s, DrivenEcu::Fault fault = {}) {
  wheelload::scenario::Scenario s = wheelload::scenario::builtin_scenario("default");
  s.duration_s = duration_s;
  // The convergence monitor is judged where the seed's observer does converge: the 10-dof plant
  // (on the truck plant its 8-dof model cannot place the wheels; that is issue 14's integrity
  // monitor's to flag, not ObserverConverged's).
  s.plant = "10dof";
  Drive d;
  d.ecu = std::make_unique<DrivenEcu>(s, std::move(fault));
  d.result = wh::run(s, wo::reference_vehicle(), *d.ecu);
  return d;
}

}  // namespace

TEST(ObserverConverged, IsSetThroughANominalDriveOnceTheStartUpErrorHasClosed) {
  // GIVEN the default drive (class C road at 80 km/h, a double lane change at 8 s, the observer
  // started 10 mm / 10 mm / 5 mrad off) WHEN the ECU runs it for 30 s
  const Drive d = drive(30.0);
  const DrivenEcu& ecu = *d.ecu;
  const double start_s = ecu.first_running();
  ASSERT_LT(start_s, 0.5);
  // THEN the flag is not set while the start-up error closes, then set within 0.5 s of the start
  EXPECT_FALSE(ecu.converged_at(start_s));
  const double set_s = ecu.first(true, start_s);
  std::cout << "[ converged ] observer started at " << start_s << " s, flag set at " << set_s << " s, share after 0.5 s "
            << ecu.share(0.5, 30.0) << "\n";
  EXPECT_LT(set_s - start_s, 0.5);
  // AND it is set on at least 95 % of the drive after the first 0.5 s, and on the status frame
  EXPECT_GE(ecu.share(0.5, 30.0), 0.95);
  EXPECT_EQ(ecu.share(set_s, 30.0), 1.0);
  EXPECT_EQ(ecu.report().converged, 1);
}

TEST(ObserverConverged, DropsOnARestartAndReturnsOnceTheEstimateHasSettledAgain) {
  // GIVEN the default drive with the suspension frames missing for 50 ms at 5 s (longer than
  // their 20 ms timeout: the loads are flagged and the observer restarts from the measurement
  // when they return, with its start-up offsets)
  DrivenEcu::Fault f;
  f.silent = [](double t) { return t >= 5.0 && t < 5.05; };
  const Drive d = drive(8.0, f);
  const DrivenEcu& ecu = *d.ecu;
  // THEN the flag is set before, drops within the timeout, is still off just after the restart,
  // and is set again within 0.5 s
  EXPECT_EQ(ecu.share(1.0, 5.0), 1.0);
  EXPECT_LE(ecu.first(false, 5.0), 5.0 + 0.021 + 1e-9);
  EXPECT_EQ(ecu.share(5.03, 5.06), 0.0);
  const double back_s = ecu.first(true, 5.05);
  EXPECT_LT(back_s, 5.55);
  EXPECT_EQ(ecu.share(back_s, 8.0), 1.0);
}

TEST(ObserverConverged, DropsOnALargeSustainedSensorFaultButNotOnABriefGlitch) {
  // GIVEN the default drive with the right rear deflection sensor reading 20 mm too much (22 of
  // its bands) for 20 ms at 3 s, and for 1.5 s from 5 s
  DrivenEcu::Fault f;
  f.alter = [](double t, wh::Vec8& y) {
    if ((t >= 3.0 && t < 3.02) || (t >= 5.0 && t < 6.5)) y[3] += 0.020;
  };
  const Drive d = drive(8.0, f);
  const DrivenEcu& ecu = *d.ecu;
  // THEN the glitch leaves the flag set; the sustained fault clears it within 0.5 s and it stays
  // clear while the fault lasts; it is set again within 1 s once the sensor reads true
  EXPECT_EQ(ecu.share(1.0, 5.0), 1.0);
  const double drop_s = ecu.first(false, 5.0);
  std::cout << "[ converged ] sustained fault from 5 s: flag dropped at " << drop_s << " s, back at "
            << ecu.first(true, 6.5) << " s\n";
  EXPECT_LT(drop_s, 5.5);
  EXPECT_EQ(ecu.share(drop_s, 6.5), 0.0);
  EXPECT_LT(ecu.first(true, 6.5), 7.5);
}

// ---------------------------------------------------------------- time-stamped truck samples

namespace {

// The default firmware on the truck plant, its loop stalling now and then: for `stall_ticks`
// ticks it only receives (the frames get their receive time), then one step catches up.
class StallingEcu final : public wh::Estimator {
 public:
  StallingEcu(const wheelload::scenario::Scenario&, wa::EcuConfig c, int stall_ticks,
              wh::SensorNodeOptions nodes = wh::SensorNodeOptions{})
      : hub_(2, 256), config_(c), app_(config_, wo::reference_vehicle(), hub_.node(1)), stall_ticks_(stall_ticks),
        nodes_(nodes) {}
  std::string name() const override { return "ecu-stalling-test"; }
  void start(const wh::SensorSample&) override {}
  wh::Estimate estimate(const wh::SensorSample& now) override {
    const auto t_us = static_cast<std::uint64_t>(std::llround(now.t_s * 1e6));
    hub_.set_time_us(t_us);
    auto& tx = hub_.node(0);
    for (const CanFrame& f : wh::sensor_frames(now, nodes_)) tx.send(f);
    // From 2 s on, every 50th tick starts a stall.
    const bool stalled = stall_ticks_ > 0 && now.t_s >= 2.0 && (k_ % 50) < stall_ticks_;
    app_.receive(t_us);
    if (!stalled) app_.step(t_us);
    ++k_;
    const long before = report_.load_frames;
    CanFrame f;
    while (tx.receive(f) == CanStatus::kOk) wh::absorb_ecu_frame(f, report_);
    return wh::estimate_from_report(report_, report_.load_frames != before);
  }
  void update(const wh::SensorSample&, double) override {}
  int report_every_steps() const override { return 10; }
  const wa::EcuApp<float>& app() const { return app_; }

 private:
  MemoryCanBus hub_;
  wa::EcuConfig config_;
  wa::EcuApp<float> app_;
  wh::EcuReport report_;
  int stall_ticks_;
  wh::SensorNodeOptions nodes_;
  long long k_ = 0;
};

struct StallRun {
  wh::RunResult result;
  wa::EcuCounters counters;
};

StallRun stall_run(std::uint32_t latency_us, int stall_ticks) {
  wheelload::scenario::Scenario s = wheelload::scenario::builtin_scenario("default");
  s.duration_s = 4.0;
  wa::EcuConfig c = wh::ecu_config_for(s);
  c.ride_height_latency_us = latency_us;
  c.imu_latency_us = latency_us;
  StallingEcu ecu(s, c, stall_ticks);
  StallRun r;
  r.result = wh::run(s, wo::reference_vehicle(), ecu);
  r.counters = ecu.app().counters();
  return r;
}

}  // namespace

TEST(TimeStampedSamples, ASampleOlderThanTheHistoryIsDroppedAndCountedAndTheEstimateGoesOn) {
  // GIVEN the sensors' latency at the history's 16 ticks, and the loop stalling 3 ticks in 50
  const StallRun stalled = stall_run(16000, 3);
  // THEN the samples that waited through a stall (older than 16 ticks at the step) are dropped
  // and counted
  std::cout << "[ late samples ] " << stalled.counters.late_samples << " dropped, load error %";
  for (double e : stalled.result.summary.wheel_load_rms_error_pct) std::cout << " " << e;
  std::cout << "\n";
  EXPECT_GT(stalled.counters.late_samples, 10u);
  // AND the estimate goes on: valid most of the time, every wheel within the default drive's bound
  EXPECT_GT(stalled.result.summary.estimate_availability, 0.7);
  // (5.5-6.0 % measured with the stalls, 3.1-5.4 % without: the dropped samples cost accuracy)
  for (double e : stalled.result.summary.wheel_load_rms_error_pct) EXPECT_LT(e, 6.5);
  // AND without the stalls, or with the stalls and a shorter latency (the samples then still in
  // the history, used at their instant), nothing is dropped
  EXPECT_EQ(stall_run(16000, 0).counters.late_samples, 0u);
  EXPECT_EQ(stall_run(10000, 3).counters.late_samples, 0u);
}

