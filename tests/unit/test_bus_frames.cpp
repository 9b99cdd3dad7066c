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
  wa::OutputEncoder<S> encoder(config, bus, S(9.81));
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

TEST(LoadSigmaFrame, GoesOutWithTheLoadFramesAtTheirPeriod) {
  // GIVEN 1 kHz ticks over 50 ms THEN WL_LOAD_SIGMA goes out at exactly the steps WL_LOADS_A does,
  // and right after WL_LOADS_B (before WL_LTR: a bus reader has the bands with the loads)
  const wa::EcuConfig config = wa::default_ecu_config();
  CaptureBus bus;
  wa::OutputEncoder<float> encoder(config, bus, 9.81f);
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
  EXPECT_EQ(sigma_steps, loads_steps);
  EXPECT_EQ(sigma_steps.size(), 5u);
}

}  // namespace
