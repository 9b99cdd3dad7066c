// Issue 16: the outputs at each bus profile's rates (app/output_encoder.hpp with
// EcuConfig::bus_profile), the diagnostics only on request, WL_OUTPUT_FD on the FD profile, and
// the input decoder's WL_SENSOR_FD case against the classic frames carrying the same sample.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "wheelload/app/ecu_config.hpp"
#include "wheelload/app/input_decoder.hpp"
#include "wheelload/app/output_encoder.hpp"
#include "wheelload/hal/can_bus.hpp"
#include "wheelload/protocol/bus_profiles.hpp"
#include "wheelload/protocol/messages.hpp"

namespace wa = wheelload::app;
namespace wh = wheelload::hal;
namespace wo = wheelload::observer;
namespace wp = wheelload::protocol;

namespace {

/// Records every frame sent.
class RecordingBus : public wh::CanBus {
 public:
  wh::CanStatus send(const wh::CanFrame& f) override {
    frames.push_back(f);
    return wh::CanStatus::kOk;
  }
  wh::CanStatus receive(wh::CanFrame&) override { return wh::CanStatus::kEmpty; }
  std::vector<wh::CanFrame> frames;
};

wp::MessageId id_of(const wh::CanFrame& f) { return wp::find_message(wp::pgn_of(f.id)); }

struct EncoderBench {
  explicit EncoderBench(wp::BusProfileId profile) : config(wa::default_ecu_config()) {
    wa::apply_bus_profile(config, profile);
  }
  wa::EcuConfig config;
  RecordingBus bus;
  wo::LoadEstimate<float> loads;
  wo::VehicleModel<float, 1>::Vector x1 = wo::VehicleModel<float, 1>::Vector::Zero();
  wo::VehicleModel<float, 1>::Vector x2 = wo::VehicleModel<float, 1>::Vector::Zero();
  wa::EcuCounters counters;

  wa::OutputSnapshot<float> snapshot(std::int16_t sample, wa::PendingRequests rq = {}) {
    wa::InputHealth h;
    h.set(wa::InputHealth::kLoadsValid, true);
    wa::OutputSnapshot<float> s{loads, x1, x2, true, h, sample, counters};
    s.requests = rq;
    return s;
  }
};

/// Frames per message over `steps` 1 ms steps with the sample counter running: one count per
/// road frame, at the profile's road period (the steps between carry no counter, as in the ECU).
std::vector<int> count_frames(wa::OutputEncoder<float>& enc, EncoderBench& b, int steps) {
  const int ticks = static_cast<int>(wa::sample_counter_ticks(b.config));
  for (int k = 0; k < steps; ++k) {
    const int counter = k % ticks == 0 ? (k / ticks) % wp::kSampleCounterModulo : -1;
    enc.send_due(b.snapshot(static_cast<std::int16_t>(counter)), b.counters);
  }
  std::vector<int> n(wp::kMessageCount, 0);
  for (const wh::CanFrame& f : b.bus.frames) {
    const wp::MessageId id = id_of(f);
    if (id < wp::kMessageCount) ++n[id];
  }
  return n;
}

}  // namespace

TEST(OutputProfiles, EachProfileSendsExactlyItsFramesAtItsPeriods) {
  // GIVEN each bus profile WHEN the encoder runs 10 s of 1 ms steps with nothing changing THEN
  // every output went out 10 s / its profile period times (VW six frames each period), the
  // ones with period 0 never, and WL_STATUS / WL_STATUS_B only at their period (nothing changed).
  for (int p = 0; p < wp::kBusProfileCount; ++p) {
    const auto id = static_cast<wp::BusProfileId>(p);
    const wp::BusProfile& profile = wp::bus_profile(id);
    SCOPED_TRACE(profile.name);
    EncoderBench b(id);
    wa::OutputEncoder<float> enc(b.config, b.bus);
    const std::vector<int> n = count_frames(enc, b, 10000);
    for (int m = 0; m < wp::kMessageCount; ++m) {
      if (wp::kMessages[m].direction != wp::Direction::kFromEcu) continue;
      // DM1 goes out through app/diagnostic_messages.hpp, not the encoder (test_diagnostics).
      if (m == wp::kMsgDm1) continue;
      const int period = profile.period_ms[m];
      const int expected = period == 0 ? 0 : 10000 / period * wp::frames_per_period(static_cast<wp::MessageId>(m));
      EXPECT_EQ(n[m], expected) << wp::kMessages[m].name << " at " << period << " ms";
    }
  }
}

TEST(OutputProfiles, FramesAreClassicOrFdAsTheTableSays) {
  // GIVEN the FD profile WHEN its frames go out THEN WL_OUTPUT_FD is a 32-byte FD frame with
  // bit-rate switch, every other frame classic; the classic profiles send no FD frame at all.
  for (int p = 0; p < wp::kBusProfileCount; ++p) {
    const auto id = static_cast<wp::BusProfileId>(p);
    EncoderBench b(id);
    wa::OutputEncoder<float> enc(b.config, b.bus);
    count_frames(enc, b, 1000);
    ASSERT_FALSE(b.bus.frames.empty());
    for (const wh::CanFrame& f : b.bus.frames) {
      const wp::MessageId m = id_of(f);
      ASSERT_LT(m, wp::kMessageCount);
      EXPECT_EQ(f.fd, wp::kMessages[m].fd) << wp::kMessages[m].name;
      EXPECT_EQ(f.brs, wp::kMessages[m].fd) << wp::kMessages[m].name;
      EXPECT_EQ(f.dlc, wp::kMessages[m].dlc) << wp::kMessages[m].name;
      if (!wp::bus_profile(id).fd) {
        EXPECT_FALSE(f.fd) << "an FD frame on a classic bus";
      }
    }
  }
}

TEST(OutputProfiles, DiagnosticsGoOutOnlyOnRequestAndOnce) {
  // GIVEN the default profile WHEN 1 s passes THEN no WL_RATES_* / WL_STATE_* frame; WHEN one
  // step carries a request for WL_STATE_B THEN exactly one WL_STATE_B goes out at that step,
  // and none after it.
  EncoderBench b(wp::kDefaultBusProfile);
  wa::OutputEncoder<float> enc(b.config, b.bus);
  b.x1[4] = 0.0123f;
  const auto diagnostics = [&b]() {
    int n = 0;
    for (const wh::CanFrame& f : b.bus.frames) {
      const wp::MessageId m = id_of(f);
      if (m == wp::kMsgRatesA || m == wp::kMsgRatesB || m == wp::kMsgStateA || m == wp::kMsgStateB) ++n;
    }
    return n;
  };
  count_frames(enc, b, 1000);
  EXPECT_EQ(diagnostics(), 0);
  wa::PendingRequests rq;
  rq.request(wp::kMsgStateB);
  b.bus.frames.clear();
  enc.send_due(b.snapshot(5, rq), b.counters);
  ASSERT_EQ(diagnostics(), 1);
  for (const wh::CanFrame& f : b.bus.frames) {
    if (id_of(f) != wp::kMsgStateB) continue;
    wp::StateB<float> v;
    wp::decode_view(f.data, v);
    EXPECT_NEAR(v.q5_m, 0.0123f, 1e-5f);
  }
  count_frames(enc, b, 1000);
  EXPECT_EQ(diagnostics(), 1) << "a request is answered once";
}

TEST(OutputProfiles, OutputFdCarriesWhatTheClassicFramesCarry) {
  // GIVEN the same estimate WHEN sent by the default profile (WL_LOADS_A/B, WL_LTR,
  // WL_LOAD_SIGMA, each on request at one step) and by the FD profile (WL_OUTPUT_FD) THEN the
  // FD frame decodes to the same loads, LTRs, bands, ModelConsistent and AnsweredSample.
  const auto fill = [](EncoderBench& b) {
    for (int i = 0; i < 6; ++i) {
      b.loads.load_N[i] = 20000.0f + 1234.5f * static_cast<float>(i);
      b.loads.load_sigma_N[i] = 300.0f + 40.0f * static_cast<float>(i);
    }
    b.loads.axle_ltr[0] = 0.12f;
    b.loads.axle_ltr[1] = -0.23f;
    b.loads.axle_ltr[2] = 0.34f;
    b.loads.vehicle_ltr = 0.05f;
  };
  EncoderBench classic(wp::BusProfileId::kJ1939_500k);
  fill(classic);
  wa::OutputEncoder<float> enc_classic(classic.config, classic.bus);
  wa::PendingRequests rq;
  for (wp::MessageId m : {wp::kMsgLoadsA, wp::kMsgLoadsB, wp::kMsgLtr, wp::kMsgLoadSigma}) rq.request(m);
  enc_classic.send_due(classic.snapshot(57, rq), classic.counters);
  EncoderBench fd(wp::BusProfileId::kJ1939Fd);
  fill(fd);
  wa::OutputEncoder<float> enc_fd(fd.config, fd.bus);
  wa::PendingRequests rq_fd;
  rq_fd.request(wp::kMsgOutputFd);
  enc_fd.send_due(fd.snapshot(57, rq_fd), fd.counters);

  wp::LoadsA<float> a;
  wp::LoadsB<float> lb;
  wp::Ltr<float> ltr;
  wp::LoadSigma<float> sigma;
  int found = 0;
  for (const wh::CanFrame& f : classic.bus.frames) {
    switch (id_of(f)) {
      case wp::kMsgLoadsA: found += wp::decode_view(f.data, a) == wp::every_field<wp::LoadsA<float>>(); break;
      case wp::kMsgLoadsB: found += wp::decode_view(f.data, lb) == wp::every_field<wp::LoadsB<float>>(); break;
      case wp::kMsgLtr: found += wp::decode_view(f.data, ltr) == wp::every_field<wp::Ltr<float>>(); break;
      case wp::kMsgLoadSigma: found += wp::decode_view(f.data, sigma) == wp::every_field<wp::LoadSigma<float>>(); break;
      default: break;
    }
  }
  ASSERT_EQ(found, 4) << "the four classic frames, every field valid";
  wp::OutputFd<float> o;
  int fd_frames = 0;
  for (const wh::CanFrame& f : fd.bus.frames) {
    if (id_of(f) != wp::kMsgOutputFd) continue;
    ++fd_frames;
    EXPECT_TRUE(f.fd);
    EXPECT_EQ(wp::decode_view(f.data, o), wp::every_field<wp::OutputFd<float>>());
  }
  ASSERT_EQ(fd_frames, 1);
  EXPECT_EQ(o.f1_N, a.f1_N);
  EXPECT_EQ(o.f2_N, a.f2_N);
  EXPECT_EQ(o.f3_N, a.f3_N);
  EXPECT_EQ(o.f4_N, a.f4_N);
  EXPECT_EQ(o.f5_N, lb.f5_N);
  EXPECT_EQ(o.f6_N, lb.f6_N);
  EXPECT_EQ(o.vehicle_ltr, lb.vehicle_ltr);
  EXPECT_EQ(o.axle1_ltr, ltr.axle1_ltr);
  EXPECT_EQ(o.axle2_ltr, ltr.axle2_ltr);
  EXPECT_EQ(o.axle3_ltr, ltr.axle3_ltr);
  EXPECT_EQ(o.f1_sigma_N, sigma.f1_sigma_N);
  EXPECT_EQ(o.f6_sigma_N, sigma.f6_sigma_N);
  EXPECT_EQ(o.model_consistent, sigma.model_consistent);
  EXPECT_EQ(o.answered_sample, lb.answered_sample);
  EXPECT_EQ(o.loads_valid, 1.0f);
}

namespace {

/// A classic frame of message `id` from its default source, `view` encoded.
template <class View>
wh::CanFrame frame_of(const View& v, bool fd = false) {
  const wp::MessageDef& m = wp::kMessages[View::kId];
  wh::CanFrame f;
  f.id = wp::make_j1939_id(m.priority, m.pgn, m.default_source);
  f.extended = true;
  f.dlc = m.dlc;
  f.fd = fd;
  f.brs = fd;
  wp::encode_view(v, f.data);
  return f;
}

}  // namespace

TEST(SensorFdInput, AnFdSampleDecodesToTheSameValuesAsTheClassicFrames) {
  // GIVEN one truck-sensor sample, on the grid of both encodings (0.1 mm, 1/128 deg/s,
  // 0.01 m/s^2, 0.01 mm road) WHEN it arrives as WL_SENSOR_FD in one decoder and as
  // WL_RIDE_HEIGHT_A/B/C, ARI, ACCS and WL_ROAD_PREVIEW in another THEN both decoders hold the
  // same ride heights, rates, specific forces, road preview and sample counter, and both
  // report a whole ride-height set and tractor IMU sample.
  wa::EcuConfig config = wa::default_ecu_config();
  config.fd_average_samples = 1;  // one frame, one sample set (the averaging has its own test)
  wa::InputDecoder<float> from_fd(config), from_classic(config);
  wa::EcuCounters c_fd, c_classic;
  float rh[12];
  for (int k = 0; k < 12; ++k) rh[k] = -0.05f + 0.0087f * static_cast<float>(k);
  const float roll = 3.5f, pitch = -1.25f, vertical = 9.81f, longitudinal = -0.73f, left = 0.01234f, right = -0.00321f;
  wp::SensorFd<float> s;
  for (int k = 0; k < 12; ++k) s.*wp::SensorFd<float>::kRideHeights[k] = rh[k];
  s.roll_rate_degps = roll;
  s.pitch_rate_degps = pitch;
  s.vertical_mps2 = vertical;
  s.longitudinal_mps2 = longitudinal;
  s.road_left_m = left;
  s.road_right_m = right;
  s.sample_counter = 42;
  from_fd.handle(frame_of(s, true), 1000, c_fd);
  from_classic.handle(frame_of(wp::RideHeightA<float>{rh[0], rh[1], rh[2], rh[3]}), 1000, c_classic);
  from_classic.handle(frame_of(wp::RideHeightB<float>{rh[4], rh[5], rh[6], rh[7]}), 1000, c_classic);
  from_classic.handle(frame_of(wp::RideHeightC<float>{rh[8], rh[9], rh[10], rh[11]}), 1000, c_classic);
  from_classic.handle(frame_of(wp::Ari<float>{pitch, roll, 0.0f}), 1000, c_classic);
  from_classic.handle(frame_of(wp::Accs<float>{0.0f, longitudinal, vertical}), 1000, c_classic);
  from_classic.handle(frame_of(wp::RoadPreview<float>{left, right, 42.0f}), 1000, c_classic);
  EXPECT_EQ(c_fd.rejected_total(), 0u);
  EXPECT_EQ(c_classic.rejected_total(), 0u);
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(from_fd.ride_heights_m()[k], from_classic.ride_heights_m()[k], 2e-6f) << k;
  EXPECT_NEAR(from_fd.tractor_roll_rate_radps(), from_classic.tractor_roll_rate_radps(), 1e-6f);
  EXPECT_NEAR(from_fd.tractor_pitch_rate_radps(), from_classic.tractor_pitch_rate_radps(), 1e-6f);
  // float: ACCS's -320 m/s^2 offset leaves about 3e-5 of rounding in the classic value.
  EXPECT_NEAR(from_fd.tractor_vertical_mps2(), from_classic.tractor_vertical_mps2(), 1e-4f);
  EXPECT_NEAR(from_fd.tractor_longitudinal_mps2(), from_classic.tractor_longitudinal_mps2(), 1e-4f);
  EXPECT_EQ(from_fd.pending_counter(), 42);
  EXPECT_EQ(from_classic.pending_counter(), 42);
  EXPECT_TRUE(from_fd.ride_heights_fresh(1000));
  EXPECT_TRUE(from_fd.tractor_imu_fresh(1000));
  EXPECT_TRUE(from_fd.preview_fresh(1000));
  std::uint64_t fd_at = 0, classic_at = 0;
  EXPECT_TRUE(from_fd.take_ride_heights(fd_at)) << "one FD frame is a whole ride-height set";
  EXPECT_TRUE(from_classic.take_ride_heights(classic_at));
  EXPECT_EQ(fd_at, classic_at) << "the same sample has the same instant in either format";
  EXPECT_TRUE(from_fd.take_tractor_rates(fd_at));
  EXPECT_TRUE(from_fd.take_tractor_accel(fd_at));
  EXPECT_TRUE(from_classic.take_tractor_rates(classic_at));
  EXPECT_TRUE(from_classic.take_tractor_accel(classic_at));
  float l_fd = 0, r_fd = 0, l_c = 0, r_c = 0;
  ASSERT_TRUE(from_fd.take_preview(l_fd, r_fd));
  ASSERT_TRUE(from_classic.take_preview(l_c, r_c));
  EXPECT_NEAR(l_fd, l_c, 1e-7f);
  EXPECT_NEAR(r_fd, r_c, 1e-7f);
}

TEST(SensorFdInput, WrongFrameFormatOrAMissingFieldIsRejectedWhole) {
  // GIVEN WL_SENSOR_FD sent as a classic frame, or WL_RIDE_HEIGHT_A as an FD frame THEN each is
  // refused as the wrong frame (rejected_dlc); GIVEN an FD sample with one ride height not
  // available THEN the frame is rejected for its values and nothing of it is used.
  const wa::EcuConfig config = wa::default_ecu_config();
  wa::InputDecoder<float> d(config);
  wa::EcuCounters c;
  wp::SensorFd<float> s;
  s.vertical_mps2 = 9.81f;
  d.handle(frame_of(s, false), 1000, c);
  EXPECT_EQ(c.rejected_dlc, 1u);
  d.handle(frame_of(wp::RideHeightA<float>{}, true), 1000, c);
  EXPECT_EQ(c.rejected_dlc, 2u);
  EXPECT_FALSE(d.ride_heights_fresh(1000));
  wh::CanFrame f = frame_of(s, true);
  s.steer_left_m = 0.01f;
  wp::encode_view(s, f.data, static_cast<wp::FieldMask>(wp::kAllFields & ~wp::field_bit(&wp::SensorFd<float>::drive2_right_m)));
  d.handle(f, 2000, c);
  EXPECT_EQ(c.rejected_value, 1u);
  EXPECT_FALSE(d.ride_heights_fresh(2000));
  EXPECT_FALSE(d.tractor_imu_fresh(2000));
  EXPECT_EQ(d.ride_heights_m()[0], 0.0f);
}

TEST(SensorFdInput, TheGroupsGetTheMeanOfTheAveragedFramesAtTheirMeanInstant) {
  // GIVEN the default of 10 WL_SENSOR_FD frames per correction, 1 ms apart, each ride height
  // rising by 0.1 mm a frame WHEN nine have arrived THEN no ride-height set is handed over yet;
  // WHEN the tenth arrives THEN the set is the ten frames' mean, its instant the mean receive
  // time less the latency, and the road takes every frame.
  wa::EcuConfig config = wa::default_ecu_config();
  ASSERT_EQ(config.fd_average_samples, 10);
  wa::InputDecoder<float> decoder(config);
  wa::EcuCounters counters;
  std::uint64_t instant_us = 0;
  for (int n = 0; n < 10; ++n) {
    wp::SensorFd<float> s;
    for (int k = 0; k < 12; ++k) s.*wp::SensorFd<float>::kRideHeights[k] = 0.0100f + 1e-4f * static_cast<float>(n);
    s.roll_rate_degps = static_cast<float>(n);
    s.pitch_rate_degps = 0.0f;
    s.vertical_mps2 = 9.81f;
    s.longitudinal_mps2 = 0.0f;
    s.road_left_m = 0.001f * static_cast<float>(n);
    s.road_right_m = 0.0f;
    s.sample_counter = static_cast<float>(n);
    wheelload::hal::CanFrame f;
    f.id = wp::make_j1939_id(3, wp::kMessages[wp::kMsgSensorFd].pgn, wp::kMessages[wp::kMsgSensorFd].default_source);
    f.dlc = wp::kMessages[wp::kMsgSensorFd].dlc;
    f.fd = f.brs = true;
    wp::encode_view(s, f.data);
    decoder.handle(f, 100000u + 1000u * static_cast<std::uint64_t>(n), counters);
    float l = 0, r = 0;
    ASSERT_TRUE(decoder.take_preview(l, r)) << "the road takes frame " << n;
    EXPECT_NEAR(l, 0.001f * static_cast<float>(n), 1e-7f);
    if (n < 9) {
      EXPECT_FALSE(decoder.take_ride_heights(instant_us)) << "after " << n + 1 << " frames";
    }
  }
  ASSERT_TRUE(decoder.take_ride_heights(instant_us));
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(decoder.ride_heights_m()[k], 0.01045f, 3e-5f) << k;  // 13-bit 0.05 mm grid
  EXPECT_NEAR(decoder.tractor_roll_rate_radps(), 4.5f * 3.14159265f / 180.0f, 1e-4f);
  EXPECT_EQ(instant_us, 104500u - config.ride_height_latency_us);
  ASSERT_TRUE(decoder.take_tractor_rates(instant_us));
  EXPECT_EQ(instant_us, 104500u - config.imu_latency_us);
}
