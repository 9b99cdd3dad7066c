// The host's sensor-node frames (harness::make_frame): values travel with their length, so a
// short array can no longer be read past its end (the bench once passed 2 values for the road
// preview's 3 signals).
#include <array>
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "wheelload/harness/bus_frames.hpp"
#include "wheelload/protocol/codec.hpp"

namespace {

namespace wh = wheelload::harness;
namespace wp = wheelload::protocol;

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

}  // namespace
