// The host's sensor-node frames (harness::make_frame): values travel with their length, so a
// short array can no longer be read past its end (the bench once passed 2 values for the road
// preview's 3 signals). And the loads' one-sigma bands end to end: the firmware's OutputEncoder
// sends WL_LOAD_SIGMA, the harness's absorb_ecu_frame / estimate_from_report read it back.
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "wheelload/app/ecu_config.hpp"
#include "wheelload/app/output_encoder.hpp"
#include "wheelload/harness/bus_frames.hpp"
#include "wheelload/harness/scorer.hpp"
#include "wheelload/protocol/codec.hpp"

namespace {

namespace wh = wheelload::harness;
namespace wp = wheelload::protocol;
namespace wa = wheelload::app;
namespace wo = wheelload::observer;
namespace hal = wheelload::hal;

TEST(MakeFrame, TooFewValuesAreRefused) {
  // GIVEN the road preview message (left, right, SampleCounter) WHEN given two values THEN refused
  const double two[2] = {0.01, -0.01};
  EXPECT_THROW(wh::make_frame(wp::kMsgRoadPreview, two), std::invalid_argument);
  const std::array<double, 2> two_a{0.01, -0.01};
  EXPECT_THROW(wh::make_frame(wp::kMsgRoadPreview, two_a), std::invalid_argument);
}

TEST(MakeFrame, ValuesRoundTripThroughTheTable) {
  // GIVEN three values WHEN encoded THEN the table decodes them back within a quantum
  const double three[3] = {0.0123, -0.0045, 17.0};
  const auto f = wh::make_frame(wp::kMsgRoadPreview, three);
  const wp::MessageDef& m = wp::kMessages[wp::kMsgRoadPreview];
  ASSERT_EQ(m.signal_count, 3);
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.dlc, m.dlc);
  for (int k = 0; k < 3; ++k) {
    const auto d = wp::decode_signal<double>(m.signals[k], f.data);
    ASSERT_EQ(d.status, wp::SignalStatus::kValid) << k;
    EXPECT_NEAR(d.value, three[k], m.signals[k].scale) << m.signals[k].name;
  }
}

// ---------------------------------------------------------------------------------------------
// WL_LOAD_SIGMA: OutputEncoder -> frame -> EcuReport / Estimate

/// A bus that keeps every frame sent.
class CaptureBus final : public hal::CanBus {
 public:
  hal::CanStatus send(const hal::CanFrame& f) override {
    frames.push_back(f);
    return hal::CanStatus::kOk;
  }
  hal::CanStatus receive(hal::CanFrame&) override { return hal::CanStatus::kEmpty; }
  std::vector<hal::CanFrame> frames;
};

/// What the encoder's first step (every message due) says about these loads and bands.
struct Step {
  wh::EcuReport report;
  std::vector<hal::CanFrame> sigma_frames;  ///< the WL_LOAD_SIGMA frames sent
};

template <typename S>
Step encoder_step(const std::array<double, 6>& sigma_N, bool loads_valid, bool running = true,
                  bool model_consistent = true) {
  const wa::EcuConfig config = wa::default_ecu_config();
  CaptureBus bus;
  wa::OutputEncoder<S> encoder(config, bus);
  wo::LoadEstimate<S> loads;
  for (int i = 0; i < 6; ++i) {
    loads.load_N[i] = S(30000 + 1000 * i);
    loads.load_sigma_N[i] = static_cast<S>(sigma_N[static_cast<std::size_t>(i)]);
  }
  const typename wo::VehicleModel<S, 1>::Vector x = wo::VehicleModel<S, 1>::Vector::Zero();
  wa::InputHealth health;
  health.set(wa::InputHealth::kLoadsValid, loads_valid);
  wa::EcuCounters counters;
  const wa::OutputSnapshot<S> out{loads, x, x, running, health, -1, counters, model_consistent};
  encoder.send_due(out, counters);
  Step step;
  for (const hal::CanFrame& f : bus.frames) {
    if (wh::absorb_ecu_frame(f, step.report) == wp::kMsgLoadSigma) step.sigma_frames.push_back(f);
  }
  return step;
}

constexpr double kHalfBit_N = 25.0;  // WL_LOAD_SIGMA: 50 N per bit
const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

template <typename S>
void check_bands_round_trip() {
  // GIVEN valid loads with bands from half a bit to just under the top WHEN sent and read back
  // THEN every band is within half a bit, and ModelConsistent says what the encoder was handed
  const std::array<double, 6> sigma_N{kHalfBit_N, 1234.5, 4999.9, 12345.6, 30010.0, 50999.0};
  for (const bool consistent : {true, false}) {
    const Step step = encoder_step<S>(sigma_N, true, true, consistent);
    ASSERT_EQ(step.sigma_frames.size(), 1u);
    for (std::size_t i = 0; i < 6; ++i) {
      EXPECT_NEAR(step.report.load_sigma_N[i], sigma_N[i], kHalfBit_N) << "wheel " << i + 1;
    }
    EXPECT_EQ(step.report.model_consistent, consistent ? 1 : 0);
    // Bits 62-63 reserved: ones.
    EXPECT_EQ(step.sigma_frames[0].data[7] >> 6, 0x3);
    // The harness's estimate carries them.
    const wh::Estimate e = wh::estimate_from_report(step.report, true);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(e.loads.load_sigma_N[i], sigma_N[static_cast<std::size_t>(i)], kHalfBit_N);
  }
}

TEST(LoadSigmaFrame, BandsRoundTripWithinHalfABitInFloat) { check_bands_round_trip<float>(); }
TEST(LoadSigmaFrame, BandsRoundTripWithinHalfABitInDouble) { check_bands_round_trip<double>(); }

TEST(LoadSigmaFrame, BandsWiderThanTheRangeSaturateAtItsTop) {
  // GIVEN bands wider than 51,000 N THEN each is sent as 51,000 N (valid: "at least this wide"),
  // never as the error code nor as not available
  const Step step = encoder_step<float>({51000.0, 51020.0, 51100.0, 60000.0, 1.0e6, 3.0e38}, true);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(step.report.load_sigma_N[i], 51000.0) << "wheel " << i + 1;
  ASSERT_EQ(step.sigma_frames.size(), 1u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(wp::extract_raw(step.sigma_frames[0].data, static_cast<std::uint8_t>(10 * i), 10), 1020u);
}

TEST(LoadSigmaFrame, ABandNarrowerThanHalfABitIsSentAsOneBitNotAsNone) {
  // GIVEN a positive band below 25 N THEN 50 N goes out: a reported band never reads as 0, "none"
  const Step step = encoder_step<float>({1.0, 24.0, 0.001, 50.0, 75.0, 100.0}, true);
  EXPECT_EQ(step.report.load_sigma_N[0], 50.0);
  EXPECT_EQ(step.report.load_sigma_N[1], 50.0);
  EXPECT_EQ(step.report.load_sigma_N[2], 50.0);
  EXPECT_EQ(step.report.load_sigma_N[3], 50.0);
  EXPECT_NEAR(step.report.load_sigma_N[4], 75.0, kHalfBit_N);
  EXPECT_EQ(step.report.load_sigma_N[5], 100.0);
}

TEST(LoadSigmaFrame, BandsAreNotAvailableWhenTheLoadsAreNot) {
  // GIVEN good bands but loads not valid THEN every band is "not available" (raw all ones), the
  // estimate carries 0 (no band), and ModelConsistent still goes out while the observer runs
  const Step step = encoder_step<float>({1000.0, 1000.0, 1000.0, 1000.0, 1000.0, 1000.0}, false, true, false);
  ASSERT_EQ(step.sigma_frames.size(), 1u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(wp::extract_raw(step.sigma_frames[0].data, static_cast<std::uint8_t>(10 * i), 10), 0x3FFu);
    EXPECT_TRUE(std::isnan(step.report.load_sigma_N[static_cast<std::size_t>(i)]));
  }
  EXPECT_EQ(step.report.model_consistent, 0) << "why LoadsValid dropped must still be told";
  const wh::Estimate e = wh::estimate_from_report(step.report, true);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(e.loads.load_sigma_N[i], 0.0);
}

TEST(LoadSigmaFrame, NoneNegativeOrNonFiniteBandsAreNotAvailable) {
  // GIVEN valid loads, and bands of 0 (none reported), negative, NaN, +-inf THEN those wheels are
  // "not available", the one good band is sent
  const Step step = encoder_step<float>({0.0, -100.0, kNan, kInf, -kInf, 800.0}, true);
  ASSERT_EQ(step.sigma_frames.size(), 1u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(wp::extract_raw(step.sigma_frames[0].data, static_cast<std::uint8_t>(10 * i), 10), 0x3FFu) << "wheel " << i + 1;
    EXPECT_TRUE(std::isnan(step.report.load_sigma_N[static_cast<std::size_t>(i)])) << "wheel " << i + 1;
  }
  EXPECT_EQ(step.report.load_sigma_N[5], 800.0);
  EXPECT_EQ(step.report.model_consistent, 1);
}

TEST(LoadSigmaFrame, ModelConsistentIsNotAvailableWhileTheObserverIsNotRunning) {
  const Step step = encoder_step<float>({1000.0, 1000.0, 1000.0, 1000.0, 1000.0, 1000.0}, false, false, true);
  ASSERT_EQ(step.sigma_frames.size(), 1u);
  EXPECT_EQ(wp::extract_raw(step.sigma_frames[0].data, 60, 2), 3u);
  EXPECT_EQ(step.report.model_consistent, -1);
}

TEST(LoadSigmaFrame, GoesOutWithALoadSetAtItsOwnPeriod) {
  // GIVEN 1 kHz ticks over 50 ms on the default profile THEN WL_LOAD_SIGMA goes out at its 100 ms
  // period on a step WL_LOADS_A does, right after WL_LOADS_B (before WL_LTR: a bus reader has
  // the bands with the loads)
  const wa::EcuConfig config = wa::default_ecu_config();
  CaptureBus bus;
  wa::OutputEncoder<float> encoder(config, bus);
  wo::LoadEstimate<float> loads;
  const wo::VehicleModel<float, 1>::Vector x = wo::VehicleModel<float, 1>::Vector::Zero();
  wa::InputHealth health;
  health.set(wa::InputHealth::kLoadsValid, true);
  wa::EcuCounters counters;
  std::vector<int> loads_steps, sigma_steps;
  for (int k = 0; k < 50; ++k) {
    bus.frames.clear();
    encoder.send_due({loads, x, x, true, health, -1, counters}, counters);
    wp::MessageId previous = wp::kMessageCount;
    for (const hal::CanFrame& f : bus.frames) {
      const wp::MessageId id = wp::find_message(wp::pgn_of(f.id));
      if (id == wp::kMsgLoadsA) loads_steps.push_back(k);
      if (id == wp::kMsgLoadSigma) {
        sigma_steps.push_back(k);
        EXPECT_EQ(previous, wp::kMsgLoadsB) << "step " << k;
        EXPECT_EQ(wp::source_of(f.id), config.own_source);
        EXPECT_EQ(wp::priority_of(f.id), 3);
      }
      previous = id;
    }
  }
  // The default profile sends the loads every 20 ms and the bands every 100 ms, each band frame
  // with a load set (the steps' periods divide: 100 ms is every fifth load set).
  EXPECT_EQ(loads_steps, (std::vector<int>{0, 20, 40}));
  EXPECT_EQ(sigma_steps, (std::vector<int>{0}));
}

// ---------------------------------------------------------------------------------------------
// VW, CVW and WL_STATUS_B (issue 15): OutputEncoder -> frames

/// The frames of the encoder's first step (every periodic message due) for these weights and states.
std::vector<hal::CanFrame> weight_step(const wa::StaticWeights& w, std::uint8_t calibration_status = 0,
                                       std::uint8_t payload_state = 3, bool loads_valid = true) {
  const wa::EcuConfig config = wa::default_ecu_config();
  CaptureBus bus;
  wa::OutputEncoder<float> encoder(config, bus);
  wo::LoadEstimate<float> loads;
  const wo::VehicleModel<float, 1>::Vector x = wo::VehicleModel<float, 1>::Vector::Zero();
  wa::InputHealth health;
  health.set(wa::InputHealth::kLoadsValid, loads_valid);
  wa::EcuCounters counters;
  encoder.send_due({loads, x, x, true, health, -1, counters, true, w, calibration_status, payload_state}, counters);
  return bus.frames;
}
std::vector<hal::CanFrame> frames_of(const std::vector<hal::CanFrame>& frames, wp::MessageId id) {
  std::vector<hal::CanFrame> out;
  for (const hal::CanFrame& f : frames)
    if (wp::find_message(wp::pgn_of(f.id)) == id) out.push_back(f);
  return out;
}
wa::StaticWeights example_weights() {
  wa::StaticWeights w;
  const float axle_kg[6] = {6500.0f, 8250.5f, 8249.0f, 7000.0f, 7100.0f, 6900.0f};
  for (int j = 0; j < 6; ++j) w.axle_kg[j] = axle_kg[j];
  w.semitrailer_kg = 27000.0f;
  w.payload_kg = 20000.0f;
  w.gcw_kg = 44000.0f;
  w.powered_kg = 23000.0f;
  w.valid = true;
  return w;
}

TEST(WeightFrames, OneVehicleWeightFramePerRealAxleWithItsStaticWeight) {
  // GIVEN valid static weights WHEN the encoder's first step runs THEN six VW frames, front to
  // back, axle locations 0x1F..0x6F, each axle's weight within half a bit (0.25 kg), the
  // semitrailer's total and the payload within 1 kg (2 kg/bit), from the ECU's address
  const wa::StaticWeights w = example_weights();
  const auto vw = frames_of(weight_step(w), wp::kMsgVehicleWeight);
  ASSERT_EQ(vw.size(), 6u);
  for (int j = 0; j < 6; ++j) {
    SCOPED_TRACE(j);
    wp::VehicleWeight<double> v;
    const wp::FieldMask valid = wp::decode_view(vw[static_cast<std::size_t>(j)].data, v);
    EXPECT_TRUE(wp::all_valid(v, valid));
    EXPECT_EQ(static_cast<int>(v.axle_location), 16 * (j + 1) + 0xF);
    EXPECT_NEAR(v.axle_weight_kg, w.axle_kg[j], 0.25);
    EXPECT_NEAR(v.trailer_weight_kg, 27000.0, 1.0);
    EXPECT_NEAR(v.cargo_weight_kg, 20000.0, 1.0);
    EXPECT_EQ(wp::source_of(vw[static_cast<std::size_t>(j)].id), wp::kSaWheelload);
  }
  const auto cvw = frames_of(weight_step(w), wp::kMsgCombinationWeight);
  ASSERT_EQ(cvw.size(), 1u);
  wp::CombinationWeight<double> c;
  ASSERT_TRUE(wp::all_valid(c, wp::decode_view(cvw[0].data, c)));
  EXPECT_NEAR(c.powered_vehicle_kg, 23000.0, 5.0);
  EXPECT_NEAR(c.gross_combination_kg, 44000.0, 5.0);
}

TEST(WeightFrames, WeightsNotValidGoOutAsNotAvailableAndNeverClipped) {
  // GIVEN weights not valid THEN every weight is 0xFFFF (not available), the location still set
  wa::StaticWeights w = example_weights();
  w.valid = false;
  for (const hal::CanFrame& f : frames_of(weight_step(w), wp::kMsgVehicleWeight)) {
    EXPECT_EQ(wp::extract_raw(f.data, 8, 16), 0xFFFFu);
    EXPECT_EQ(wp::extract_raw(f.data, 24, 16), 0xFFFFu);
    EXPECT_EQ(wp::extract_raw(f.data, 40, 16), 0xFFFFu);
    EXPECT_EQ(f.data[0] & 0xF, 0xF);
  }
  for (const hal::CanFrame& f : frames_of(weight_step(w), wp::kMsgCombinationWeight)) {
    EXPECT_EQ(wp::extract_raw(f.data, 0, 16), 0xFFFFu);
    EXPECT_EQ(wp::extract_raw(f.data, 16, 16), 0xFFFFu);
  }
  // GIVEN valid weights without a payload estimate (NaN) and one impossible axle weight THEN the
  // cargo weight alone is not available, the bad axle's is the error code, the rest valid
  w = example_weights();
  w.payload_kg = std::numeric_limits<float>::quiet_NaN();
  w.axle_kg[2] = -10.0f;
  const auto vw = frames_of(weight_step(w), wp::kMsgVehicleWeight);
  ASSERT_EQ(vw.size(), 6u);
  for (std::size_t j = 0; j < 6; ++j) {
    EXPECT_EQ(wp::extract_raw(vw[j].data, 40, 16), 0xFFFFu) << j;
    const auto state = wp::classify_raw(wp::extract_raw(vw[j].data, 8, 16), 16);
    EXPECT_EQ(state, j == 2 ? wp::RawState::kError : wp::RawState::kValid) << j;
  }
}

TEST(StatusBFrame, SaysTheCalibrationAndPayloadState) {
  const wa::StaticWeights w = example_weights();
  const auto byte0 = [](std::uint8_t cal, std::uint8_t payload, const wa::StaticWeights& weights) {
    const auto frames = frames_of(weight_step(weights, cal, payload), wp::kMsgStatusB);
    EXPECT_EQ(frames.size(), 1u) << "WL_STATUS_B goes out with WL_STATUS";
    return frames.empty() ? -1 : static_cast<int>(frames[0].data[0]);
  };
  // bits 0-2 CalibrationStatus, bit 3 reserved (1), bits 4-5 PayloadState, bits 6-7 PayloadValid
  const auto pack = [](int cal, int state, int valid) { return cal | 0x8 | (state << 4) | (valid << 6); };
  EXPECT_EQ(byte0(0, 3, w), pack(0, 3, 3)) << "calibration ok, no payload estimate: payload fields n/a";
  EXPECT_EQ(byte0(2, 1, w), pack(2, 1, 0)) << "corrupt record, payload being learnt: not valid";
  EXPECT_EQ(byte0(4, 0, w), pack(4, 0, 1)) << "settled payload with valid weights: valid";
  EXPECT_EQ(byte0(7, 2, w), pack(7, 2, 0)) << "no calibration status; payload restarted: J1939's error code";
  EXPECT_EQ(byte0(5, 0, w), pack(7, 0, 1)) << "an undefined calibration status goes out as not available";
  wa::StaticWeights no_payload = w;
  no_payload.payload_kg = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(byte0(0, 0, no_payload), pack(0, 0, 0)) << "settled but no payload figure: not valid";
  wa::StaticWeights not_valid = w;
  not_valid.valid = false;
  EXPECT_EQ(byte0(0, 0, not_valid), pack(0, 0, 0));
}

TEST(StatusBFrame, AChangeIsSentAtOnceWithTheStatusFrame) {
  // GIVEN the encoder at 1 kHz WHEN the calibration status changes at step 30 (not a status
  // period) THEN WL_STATUS and WL_STATUS_B go out at step 30, not at step 100
  const wa::EcuConfig config = wa::default_ecu_config();
  CaptureBus bus;
  wa::OutputEncoder<float> encoder(config, bus);
  wo::LoadEstimate<float> loads;
  const wo::VehicleModel<float, 1>::Vector x = wo::VehicleModel<float, 1>::Vector::Zero();
  wa::InputHealth health;
  wa::EcuCounters counters;
  std::vector<int> status_steps, status_b_steps;
  for (int k = 0; k < 60; ++k) {
    bus.frames.clear();
    const std::uint8_t cal = k < 30 ? 0 : 1;
    encoder.send_due({loads, x, x, true, health, -1, counters, true, wa::StaticWeights{}, cal, 3}, counters);
    if (!frames_of(bus.frames, wp::kMsgStatus).empty()) status_steps.push_back(k);
    if (!frames_of(bus.frames, wp::kMsgStatusB).empty()) status_b_steps.push_back(k);
  }
  EXPECT_EQ(status_steps, (std::vector<int>{0, 30}));
  EXPECT_EQ(status_b_steps, status_steps);
}

TEST(Requests, ARequestedMessageGoesOutAtTheNextStepAndANackNamesTheRequester) {
  // GIVEN the encoder past its first step (nothing periodic due at step 7) WHEN a request for VW
  // and a NACK are pending THEN six VW frames and one ACKM to global: 01 FF FF FF F9 99 FF 00
  const wa::EcuConfig config = wa::default_ecu_config();
  CaptureBus bus;
  wa::OutputEncoder<float> encoder(config, bus);
  wo::LoadEstimate<float> loads;
  const wo::VehicleModel<float, 1>::Vector x = wo::VehicleModel<float, 1>::Vector::Zero();
  wa::InputHealth health;
  wa::EcuCounters counters;
  for (int k = 0; k < 7; ++k) encoder.send_due({loads, x, x, true, health, -1, counters}, counters);
  bus.frames.clear();
  wa::PendingRequests rq;
  rq.request(wp::kMsgVehicleWeight);
  ASSERT_TRUE(rq.add_nack(0xF9, 0xFF99));
  encoder.send_due({loads, x, x, true, health, -1, counters, true, example_weights(), 0, 3, rq}, counters);
  ASSERT_EQ(bus.frames.size(), 7u);
  EXPECT_EQ(frames_of(bus.frames, wp::kMsgVehicleWeight).size(), 6u);
  const auto ack = frames_of(bus.frames, wp::kMsgAcknowledgment);
  ASSERT_EQ(ack.size(), 1u);
  EXPECT_EQ(ack[0].id, wp::make_j1939_id(6, 0xE800, wp::kSaWheelload, 0xFF));
  EXPECT_EQ(ack[0].dlc, 8);
  const std::uint8_t nack[8] = {0x01, 0xFF, 0xFF, 0xFF, 0xF9, 0x99, 0xFF, 0x00};
  for (int b = 0; b < 8; ++b) EXPECT_EQ(ack[0].data[b], nack[b]) << "byte " << b;
  // A requester at 0xFB (a J1939 address the 8-bit value codes call reserved) is named as it is.
  bus.frames.clear();
  wa::PendingRequests rq2;
  ASSERT_TRUE(rq2.add_nack(0xFB, 0xFF99));
  encoder.send_due({loads, x, x, true, health, -1, counters, true, example_weights(), 0, 3, rq2}, counters);
  const auto ack2 = frames_of(bus.frames, wp::kMsgAcknowledgment);
  ASSERT_EQ(ack2.size(), 1u);
  EXPECT_EQ(ack2[0].data[4], 0xFB);
}

}  // namespace
