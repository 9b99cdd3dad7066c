// The parts EcuApp is composed of (firmware/app): the health word, the loop schedule, the
// sample-counter periods, the stuck-sensor check, the input decoder's filtering, and that the
// status frame carries the same health bits EcuApp reports.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string>
#include <deque>
#include <vector>

#include "wheelload/app/ecu_app.hpp"
#include "wheelload/app/input_decoder.hpp"
#include "wheelload/app/input_health.hpp"
#include "wheelload/app/loop_schedule.hpp"
#include "wheelload/observer/vehicle_params.hpp"
#include "wheelload/protocol/messages.hpp"

namespace wa = wheelload::app;
namespace wh = wheelload::hal;
namespace wp = wheelload::protocol;

namespace {

/// A bus that hands out queued frames and keeps what is sent.
class QueueBus : public wh::CanBus {
 public:
  wh::CanStatus send(const wh::CanFrame& f) override {
    sent.push_back(f);
    return wh::CanStatus::kOk;
  }
  wh::CanStatus receive(wh::CanFrame& out) override {
    if (inbox.empty()) return wh::CanStatus::kEmpty;
    out = inbox.front();
    inbox.pop_front();
    return wh::CanStatus::kOk;
  }
  std::deque<wh::CanFrame> inbox;
  std::vector<wh::CanFrame> sent;
};

template <class View>
wh::CanFrame frame_of(const View& v, std::uint8_t source = wp::kMessages[View::kId].default_source) {
  const wp::MessageDef& m = wp::kMessages[View::kId];
  wh::CanFrame f;
  f.id = wp::make_j1939_id(m.priority, m.pgn, source);
  f.extended = true;
  f.dlc = m.dlc;
  wp::encode_view(v, f.data);
  return f;
}

}  // namespace

TEST(InputHealth, NamedBitsShareOneWord) {
  wa::InputHealth h;
  EXPECT_TRUE(h.deflection_plausible()) << "nothing has been found frozen before the first step";
  EXPECT_FALSE(h.deflection_fresh() || h.speed_fresh() || h.lateral_fresh() || h.road_fresh() || h.loads_valid() ||
               h.converged());
  h.set(wa::InputHealth::kRoadFresh, true);
  h.set(wa::InputHealth::kConverged, true);
  EXPECT_TRUE(h.road_fresh());
  EXPECT_TRUE(h.converged());
  EXPECT_EQ(h.word, wa::InputHealth::kRoadFresh | wa::InputHealth::kConverged | wa::InputHealth::kDeflectionPlausible);
  h.set(wa::InputHealth::kDeflectionPlausible, false);
  EXPECT_FALSE(h.deflection_plausible());
  EXPECT_TRUE(h.road_fresh()) << "clearing one bit leaves the others";
}

TEST(InputHealth, FreshMeansReceivedWithinTheTimeout) {
  EXPECT_FALSE(wa::fresh(wa::kNever, 1000, 5000));
  EXPECT_TRUE(wa::fresh(4000, 1000, 5000));
  EXPECT_FALSE(wa::fresh(3999, 1000, 5000));
  // A frame taken after the step's time (a replay's timer step back-filling a gap) is not old:
  // the unsigned age used to wrap and call every input stale, stopping the estimator.
  EXPECT_TRUE(wa::fresh(5001, 1000, 5000));
  EXPECT_TRUE(wa::fresh(60000, 1000, 5000));
}

TEST(StuckDetector, AValueFrozenWhileMovingIsFoundAfterTheTimeout) {
  wa::StuckDetector<float, 8> d;
  for (int i = 0; i < 8; ++i) d.note(i, 0.01f * static_cast<float>(i), 0);
  EXPECT_TRUE(d.plausible(50000, true, 100000));
  EXPECT_FALSE(d.plausible(100001, true, 100000));
  // A change restarts that coordinate's clock; the others are still frozen.
  d.note(3, 0.5f, 100002);
  EXPECT_FALSE(d.plausible(100003, true, 100000));
}

TEST(StuckDetector, StandingStillAFrozenValueIsNormal) {
  wa::StuckDetector<float, 8> d;
  for (int i = 0; i < 8; ++i) d.note(i, 0.0f, 0);
  EXPECT_TRUE(d.plausible(500000, false, 100000));
  // The clock restarted at the stop: the first metres after it do not count the stop.
  EXPECT_TRUE(d.plausible(550000, true, 100000));
  EXPECT_FALSE(d.plausible(600001, true, 100000));
}

TEST(LoopSchedule, CountsThePeriodsReallyElapsed) {
  wa::LoopSchedule s;
  std::uint32_t missed = 0;
  EXPECT_EQ(s.periods_since_last_step(1000000, 1000, missed), 1u) << "the first step is one period";
  EXPECT_EQ(s.periods_since_last_step(1001100, 1000, missed), 1u) << "jitter counts nothing";
  EXPECT_EQ(missed, 0u);
  EXPECT_EQ(s.periods_since_last_step(1004000, 1000, missed), 3u) << "a late step counts every period lost";
  EXPECT_EQ(missed, 2u);
  missed = 0;
  EXPECT_EQ(s.periods_since_last_step(1004100, 1000, missed), 0u) << "a second step in the same period";
  EXPECT_EQ(s.periods_since_last_step(500, 1000, missed), 1u) << "a clock that went back starts over";
  EXPECT_EQ(s.periods_since_last_step(500 + 5000000, 1000, missed), wa::LoopSchedule::kMaxPeriodsPerStep);
}

TEST(LoopSchedule, TheSampleCounterGivesThePeriodsAcrossItsWrap) {
  std::uint32_t periods = 1, missed = 0;
  wa::periods_from_sample_counter(1, wp::kSampleCounterModulo - 2, 1, periods, missed);
  EXPECT_EQ(periods, 3u) << "198 -> 1 is three samples";
  EXPECT_EQ(missed, 2u);
  periods = 1;
  missed = 0;
  wa::periods_from_sample_counter(100, 10, 1, periods, missed);
  EXPECT_EQ(periods, 1u) << "90 samples in one period: not trusted";
  EXPECT_EQ(missed, 0u);
  wa::periods_from_sample_counter(-1, 10, 1, periods, missed);
  EXPECT_EQ(periods, 1u) << "no counter: the clock's periods stay";
}

TEST(LoopSchedule, ASlowerRoadSampleStandsForItsPeriodInTicks) {
  // GIVEN road frames every 10 ms paced steps of a 1 kHz observer WHEN the counter moves by one
  // THEN the step stands for 10 periods, none missed (it used to count one period per sample:
  // the road delay line then advanced a tenth of the distance travelled)
  std::uint32_t periods = 10, missed = 9;
  wa::periods_from_sample_counter(8, 7, 10, periods, missed);
  EXPECT_EQ(periods, 10u);
  EXPECT_EQ(missed, 0u);
  // AND a lost frame (the counter moves by two, 20 ms on the clock) is 20 periods, 10 missed
  periods = 20;
  wa::periods_from_sample_counter(9, 7, 10, periods, missed);
  EXPECT_EQ(periods, 20u);
  EXPECT_EQ(missed, 10u);
}

TEST(InputDecoder, DecodesTheTypedSampleAndCountsWhatItRefuses) {
  wa::EcuConfig config = wa::default_ecu_config();
  config.estimator = wa::EstimatorKind::kSeed8Dof;  // the seed's sample: both suspension frames
  wa::InputDecoder<float> dec(config);
  wa::EcuCounters c;
  dec.handle(frame_of(wp::SuspensionA<double>{0.01, 0.02, 0.03, 0.04}), 1000, c);
  EXPECT_FALSE(dec.sample_ready());
  dec.handle(frame_of(wp::SuspensionB<double>{0.05, 0.06, -0.07, 0.08}), 1000, c);
  EXPECT_TRUE(dec.sample_ready());
  EXPECT_NEAR(dec.measured()[wa::InputDecoder<float>::kHeave], -0.07f, 1e-5f);
  EXPECT_NEAR(dec.measured()[wa::InputDecoder<float>::kRoll], 0.08f, 1e-5f);
  EXPECT_NEAR(dec.measured()[5], 0.06f, 1e-5f);
  EXPECT_TRUE(dec.deflection_fresh(1000 + config.deflection_timeout_us));
  EXPECT_FALSE(dec.deflection_fresh(1001 + config.deflection_timeout_us));

  dec.handle(frame_of(wp::Ccvs<double>{72.0}), 2000, c);
  EXPECT_NEAR(dec.speed_mps(), 20.0f, 1e-3f);
  // A frame from a source not on the allow-list, and one with a value out of range.
  dec.handle(frame_of(wp::Ccvs<double>{36.0}, 0x77), 2000, c);
  EXPECT_EQ(c.rejected_source, 1u);
  wh::CanFrame bad = frame_of(wp::SuspensionA<double>{0.01, 0.02, 0.03, 0.04});
  wp::insert_raw(bad.data, 16, 16, wp::error_raw(16));
  dec.handle(bad, 3000, c);
  EXPECT_EQ(c.rejected_value, 1u);
  EXPECT_NEAR(dec.measured()[1], 0.02f, 1e-5f) << "a rejected frame changes no value";
  EXPECT_NEAR(dec.speed_mps(), 20.0f, 1e-3f);
  EXPECT_EQ(c.frames_received, 5u);

  dec.begin_step();
  EXPECT_FALSE(dec.sample_ready());
}

TEST(InputDecoder, TheTruckSensorFramesAreAcceptedNotRejected) {
  // GIVEN a decoder and one frame of each message of the truck's own sensor set, from its
  // default source, its values in range
  const wa::EcuConfig config = wa::default_ecu_config();
  wa::InputDecoder<float> dec(config);
  wa::EcuCounters c;
  const wh::CanFrame frames[] = {
      frame_of(wp::Ari<double>{1.5, -2.0, 3.25}),
      frame_of(wp::Accs<double>{-1.2, 0.4, 9.81}),
      frame_of(wp::Ssi<double>{0.5, -1.0, 0.0}),
      frame_of(wp::RideHeightA<double>{0.01, -0.01, 0.02, -0.02}),
      frame_of(wp::RideHeightB<double>{0.01, -0.01, 0.02, -0.02}),
      frame_of(wp::RideHeightC<double>{0.01, -0.01, 0.02, -0.02}),
      frame_of(wp::SemitrailerImu<double>{0.5, -0.5, 1.0, 9.8}),
      frame_of(wp::Vdc2<double>{0.3, 0.05, -1.5, -0.8}),  // VDC2 with every signal, as the truck sends it
  };
  // WHEN it takes them
  for (const wh::CanFrame& f : frames) dec.handle(f, 1000, c);
  // THEN none is rejected; only the slope sensor (whose attitude carries the road's grade,
  // which no estimator state has) counts as known but unused, and VDC2's lateral
  // acceleration is still used
  EXPECT_EQ(c.frames_received, 8u);
  EXPECT_EQ(c.rejected_total(), 0u);
  EXPECT_EQ(c.frames_ignored, 1u);
  EXPECT_NEAR(dec.lateral_accel_mps2(), -1.5f, 1e-3f);
  EXPECT_TRUE(dec.lateral_fresh(1000));
  // AND the pitch estimators' inputs carry the frames' values in SI units, each group handed
  // over once it is complete
  const float deg = 0.017453292f;
  EXPECT_NEAR(dec.tractor_roll_rate_radps(), -2.0f * deg, 1e-4f);
  EXPECT_NEAR(dec.tractor_pitch_rate_radps(), 1.5f * deg, 1e-4f);
  EXPECT_NEAR(dec.tractor_vertical_mps2(), 9.81f, 1e-2f);
  EXPECT_NEAR(dec.tractor_longitudinal_mps2(), 0.4f, 1e-2f);
  EXPECT_NEAR(dec.trailer_pitch_rate_radps(), -0.5f * deg, 1e-4f);
  EXPECT_NEAR(dec.ride_heights_m()[0], 0.01f, 1e-5f);
  EXPECT_NEAR(dec.ride_heights_m()[11], -0.02f, 1e-5f);
  EXPECT_TRUE(dec.ride_heights_fresh(1000));
  std::uint64_t instant_us = 0;
  EXPECT_TRUE(dec.take_ride_heights(instant_us));
  EXPECT_FALSE(dec.take_ride_heights(instant_us)) << "a group is handed over once";
  EXPECT_TRUE(dec.take_tractor_rates(instant_us));
  EXPECT_TRUE(dec.take_tractor_accel(instant_us));
  EXPECT_TRUE(dec.take_trailer_imu(instant_us));
  EXPECT_FALSE(dec.ride_heights_fresh(1000 + config.ride_height_timeout_us + 1));
  // AND they are known messages, checked like every input: a wrong length or a source not on
  // the allow-list is rejected (an unknown PGN would only be ignored)
  wh::CanFrame short_frame = frames[0];
  short_frame.dlc = 6;
  dec.handle(short_frame, 2000, c);
  EXPECT_EQ(c.rejected_dlc, 1u);
  dec.handle(frame_of(wp::RideHeightA<double>{0.0, 0.0, 0.0, 0.0}, 0x77), 2000, c);
  EXPECT_EQ(c.rejected_source, 1u);
  // AND no road frame came: the pitch estimators' sample (paced by the road) is not ready
  EXPECT_FALSE(dec.sample_ready());
}

TEST(InputDecoder, ARepeatedRoadSampleIsStale) {
  const wa::EcuConfig config = wa::default_ecu_config();
  wa::InputDecoder<float> dec(config);
  wa::EcuCounters c;
  dec.handle(frame_of(wp::RoadPreview<double>{0.01, 0.02, 7.0}), 1000, c);
  EXPECT_EQ(dec.pending_counter(), 7);
  float l = 0, r = 0;
  EXPECT_TRUE(dec.take_preview(l, r));
  EXPECT_FALSE(dec.take_preview(l, r)) << "a sample is handed over once";
  dec.handle(frame_of(wp::RoadPreview<double>{0.05, 0.05, 7.0}), 2000, c);
  EXPECT_EQ(c.stale_frames, 1u);
  EXPECT_FALSE(dec.take_preview(l, r));
  dec.handle(frame_of(wp::RoadPreview<double>{0.05, 0.05, 8.0}), 3000, c);
  EXPECT_TRUE(dec.take_preview(l, r));
  EXPECT_NEAR(l, 0.05f, 1e-5f);
}

TEST(EcuApp, TheStatusFrameCarriesTheHealthBits) {
  QueueBus bus;
  wa::EcuConfig config = wa::default_ecu_config();
  config.estimator = wa::EstimatorKind::kSeed8Dof;  // its deflection frames: the seed's
  wa::EcuApp<float> app(config, wheelload::observer::reference_vehicle(), bus);
  // Deflections and speed, no road: not valid, and the status frame says why.
  for (std::uint64_t t = 0; t < 120000; t += 1000) {
    bus.inbox.push_back(frame_of(wp::SuspensionA<double>{0.001 * static_cast<double>(t % 7), 0, 0, 0}));
    bus.inbox.push_back(frame_of(wp::SuspensionB<double>{0, 0.001 * static_cast<double>(t % 5), 0, 0}));
    if (t % 100000 == 0) bus.inbox.push_back(frame_of(wp::Ccvs<double>{10.0}));
    app.tick(t);
  }
  const wa::InputHealth h = app.health();
  EXPECT_TRUE(h.deflection_fresh());
  EXPECT_TRUE(h.speed_fresh());
  EXPECT_FALSE(h.road_fresh());
  EXPECT_FALSE(h.loads_valid());
  EXPECT_EQ(app.loads_valid(), h.loads_valid());
  EXPECT_EQ(app.deflection_plausible(), h.deflection_plausible());
  const wh::CanFrame* status = nullptr;
  for (const wh::CanFrame& f : bus.sent) {
    if (wp::pgn_of(f.id) == wp::kMessages[wp::kMsgStatus].pgn) status = &f;
  }
  ASSERT_NE(status, nullptr);
  wp::Status<float> s;
  ASSERT_TRUE(wp::all_valid(s, wp::decode_view(status->data, s)));
  EXPECT_EQ(s.deflection_fresh, h.deflection_fresh() ? 1.0f : 0.0f);
  EXPECT_EQ(s.speed_fresh, h.speed_fresh() ? 1.0f : 0.0f);
  EXPECT_EQ(s.lateral_accel_fresh, h.lateral_fresh() ? 1.0f : 0.0f);
  EXPECT_EQ(s.road_fresh, h.road_fresh() ? 1.0f : 0.0f);
  EXPECT_EQ(s.loads_valid, h.loads_valid() ? 1.0f : 0.0f);
  EXPECT_EQ(s.deflection_plausible, h.deflection_plausible() ? 1.0f : 0.0f);
  EXPECT_EQ(s.observer_converged, h.converged() ? 1.0f : 0.0f);
}

TEST(InputDecoder, EachTruckSampleIsHandedOverWithItsInstant) {
  // GIVEN latencies of 10 ms (ride heights) and 5 ms (IMUs) and a sample's frames received at
  // 50 ms (the ride heights' first frame at 49 ms)
  wa::EcuConfig config = wa::default_ecu_config();
  config.ride_height_latency_us = 10000;
  config.imu_latency_us = 5000;
  wa::InputDecoder<float> dec(config);
  wa::EcuCounters c;
  dec.handle(frame_of(wp::RideHeightA<double>{0.01, -0.01, 0.02, -0.02}), 49000, c);
  dec.handle(frame_of(wp::RideHeightB<double>{0.01, -0.01, 0.02, -0.02}), 50000, c);
  dec.handle(frame_of(wp::RideHeightC<double>{0.01, -0.01, 0.02, -0.02}), 50000, c);
  dec.handle(frame_of(wp::Ari<double>{1.5, -2.0, 3.25}), 50000, c);
  dec.handle(frame_of(wp::Accs<double>{-1.2, 0.4, 9.81}), 52000, c);
  // THEN each group's instant is when its sensor measured: the receive time of the sample's
  // first frame minus the group's latency
  std::uint64_t instant_us = 0;
  ASSERT_TRUE(dec.take_ride_heights(instant_us));
  EXPECT_EQ(instant_us, 39000u);
  ASSERT_TRUE(dec.take_tractor_rates(instant_us));
  EXPECT_EQ(instant_us, 45000u);
  ASSERT_TRUE(dec.take_tractor_accel(instant_us));
  EXPECT_EQ(instant_us, 47000u);
  // AND a group that did not come is not handed over
  EXPECT_FALSE(dec.take_trailer_imu(instant_us));
}

TEST(EcuConfig, TheInputPeriodsOfABusProfileSetTheSensorPeriodsAndTimeouts) {
  // GIVEN the input periods of issue 16's three profiles (ms; 0: in the FD sensor frame)
  const auto table = [](std::uint16_t rh, std::uint16_t ari, std::uint16_t accs, std::uint16_t trailer,
                        std::uint16_t road) {
    std::array<std::uint16_t, wp::kMessageCount> t{};
    for (int m = 0; m < wp::kMessageCount; ++m) t[m] = wp::kMessages[m].period_ms;
    t[wp::kMsgRideHeightA] = t[wp::kMsgRideHeightB] = t[wp::kMsgRideHeightC] = rh;
    t[wp::kMsgAri] = ari;
    t[wp::kMsgAccs] = accs;
    t[wp::kMsgSemitrailerImu] = trailer;
    t[wp::kMsgRoadPreview] = road;
    return t;
  };
  const auto apply = [](const std::array<std::uint16_t, wp::kMessageCount>& t, std::uint16_t fd_ms) {
    wa::EcuConfig c = wa::default_ecu_config();
    std::uint16_t raw[wp::kMessageCount];
    for (int m = 0; m < wp::kMessageCount; ++m) raw[m] = t[m];
    wa::apply_input_periods(c, raw, fd_ms);
    return c;
  };
  // WHEN the j1939-500k periods are applied THEN they are the defaults, periods and timeouts
  const wa::EcuConfig d = wa::default_ecu_config();
  const wa::EcuConfig c500 = apply(table(10, 10, 20, 20, 10), 0);
  EXPECT_EQ(c500.ride_height_period_us, d.ride_height_period_us);
  EXPECT_EQ(c500.tractor_rate_period_us, d.tractor_rate_period_us);
  EXPECT_EQ(c500.tractor_accel_period_us, d.tractor_accel_period_us);
  EXPECT_EQ(c500.trailer_imu_period_us, d.trailer_imu_period_us);
  EXPECT_EQ(c500.road_period_us, d.road_period_us);
  EXPECT_EQ(c500.ride_height_timeout_us, d.ride_height_timeout_us);
  EXPECT_EQ(c500.imu_timeout_us, d.imu_timeout_us);
  EXPECT_EQ(c500.road_timeout_us, d.road_timeout_us);
  // AND at 250 kbit/s (everything at 50 Hz) each timeout covers 3 periods and the latency
  const wa::EcuConfig c250 = apply(table(20, 20, 20, 20, 20), 0);
  EXPECT_EQ(c250.ride_height_period_us, 20000u);
  EXPECT_EQ(c250.tractor_rate_period_us, 20000u);
  EXPECT_GE(c250.ride_height_timeout_us, 3u * 20000u + c250.ride_height_latency_us);
  EXPECT_GE(c250.imu_timeout_us, 3u * 20000u + c250.imu_latency_us);
  EXPECT_GE(c250.road_timeout_us, 2u * 20000u);
  // AND on CAN FD the sensor frame's 1 ms carries ride heights, ARI, ACCS and the road: the
  // groups are corrected with the mean of fd_average_samples frames, the road with each
  const wa::EcuConfig cfd = apply(table(0, 0, 0, 10, 0), 1);
  EXPECT_EQ(cfd.ride_height_period_us, 1000u * cfd.fd_average_samples);
  EXPECT_EQ(cfd.tractor_accel_period_us, 1000u * cfd.fd_average_samples);
  EXPECT_EQ(cfd.trailer_imu_period_us, 10000u);
  EXPECT_EQ(cfd.road_period_us, 1000u);
  // AND each is a configuration the firmware runs with
  EXPECT_EQ(wa::config_problem(c500), nullptr);
  EXPECT_EQ(wa::config_problem(c250), nullptr);
  EXPECT_EQ(wa::config_problem(cfd), nullptr);
  // AND a message in neither its own frame nor an FD frame is refused, the field named
  const char* why = wa::config_problem(apply(table(0, 10, 20, 20, 10), 0));
  ASSERT_NE(why, nullptr);
  EXPECT_NE(std::string(why).find("ride_height_period_us"), std::string::npos) << why;
}
