// The truck's own sensors (harness/truck_sensors.hpp): one channel's noise, bias,
// quantisation, latency and sample-and-hold; the suite's mapping of the plant's truth to the
// readings (and that nothing reads a body's heave); the scenario's sensors.truck fields.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "wheelload/harness/truck_sensors.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace {

namespace wh = wheelload::harness;
namespace ws = wheelload::scenario;

ws::TruckChannelSpec channel(double sigma, double bias, double quantum, double rate_hz, double latency_s) {
  ws::TruckChannelSpec c;
  c.sigma = sigma;
  c.bias = bias;
  c.quantum = quantum;
  c.rate_hz = rate_hz;
  c.latency_s = latency_s;
  return c;
}

constexpr double kStep_s = 1e-3;  // a 1 kHz simulation step

TEST(SensorChannel, TheNoiseHasTheSpecifiedSigmaAndTheBiasIsItsMean) {
  // GIVEN a channel with sigma 0.02, bias 0.005, no quantum, sampling every step
  wh::SensorChannel ch(channel(0.02, 0.005, 0.0, 1000.0, 0.0), 1.0, kStep_s, 7);
  // WHEN it reads a constant truth of 1.0 for 20,000 samples
  const int n = 20000;
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const double e = ch.update(k * kStep_s, 1.0) - 1.0;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  // THEN the error's mean is the bias and its spread the sigma (standard errors 1.4e-4 and 0.7 %)
  EXPECT_NEAR(mean, 0.005, 6e-4);
  EXPECT_NEAR(sd, 0.02, 0.02 * 0.03);
}

TEST(SensorChannel, NoiseScaleMultipliesSigmaAndZeroTurnsItOff) {
  wh::SensorChannel doubled(channel(0.01, 0.0, 0.0, 1000.0, 0.0), 2.0, kStep_s, 3);
  wh::SensorChannel off(channel(0.01, 0.0, 0.0, 1000.0, 0.0), 0.0, kStep_s, 3);
  double sum2 = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const double e = doubled.update(k * kStep_s, 0.0);
    sum2 += e * e;
    EXPECT_EQ(off.update(k * kStep_s, 0.25), 0.25);
  }
  EXPECT_NEAR(std::sqrt(sum2 / 20000), 0.02, 0.02 * 0.03);
}

TEST(SensorChannel, ReadingsAreWholeQuantaAndRoundToTheNearest) {
  // GIVEN a noiseless channel with a 1 mm quantum
  wh::SensorChannel ch(channel(0.0, 0.0, 1e-3, 1000.0, 0.0), 1.0, kStep_s, 1);
  // WHEN the truth lies between steps THEN the reading is the nearest step
  EXPECT_DOUBLE_EQ(ch.update(0.000, 0.0123), 0.012);
  EXPECT_DOUBLE_EQ(ch.update(0.001, 0.0127), 0.013);
  EXPECT_DOUBLE_EQ(ch.update(0.002, -0.0004), 0.0);
  // AND with noise every reading is still a whole number of quanta
  wh::SensorChannel noisy(channel(0.01, 0.0, 1e-3, 1000.0, 0.0), 1.0, kStep_s, 2);
  for (int k = 0; k < 1000; ++k) {
    const double r = noisy.update(k * kStep_s, 0.0031);
    EXPECT_NEAR(r / 1e-3, std::round(r / 1e-3), 1e-9) << r;
  }
}

TEST(SensorChannel, AStepInTheTruthAppearsExactlyTheLatencyLater) {
  for (const double latency_s : {0.0, 0.005, 0.020}) {
    // GIVEN a noiseless channel sampling every step with this latency
    wh::SensorChannel ch(channel(0.0, 0.0, 0.0, 1000.0, latency_s), 1.0, kStep_s, 1);
    // WHEN the truth steps from 0 to 1 at t = 0.100 s
    double first_seen = -1.0;
    for (int k = 0; k < 300; ++k) {
      const double t = k * kStep_s;
      if (ch.update(t, t >= 0.100 - 1e-12 ? 1.0 : 0.0) == 1.0 && first_seen < 0.0) first_seen = t;
    }
    // THEN the reading changes latency_s after it
    EXPECT_NEAR(first_seen, 0.100 + latency_s, 1e-9) << "latency " << latency_s;
  }
}

TEST(SensorChannel, ItSendsAtItsRateTheMeanOfItsPeriodAndHoldsBetween) {
  // GIVEN a noiseless 100 Hz channel updated every 1 ms step, the truth a ramp of 1 per second
  wh::SensorChannel ch(channel(0.0, 0.0, 0.0, 100.0, 0.0), 1.0, kStep_s, 1);
  std::vector<double> changes_at;
  double last = std::nan("");
  for (int k = 0; k < 100; ++k) {
    const double t = k * kStep_s;
    const double r = ch.update(t, t);
    if (!(r == last)) changes_at.push_back(t);
    // THEN between outputs it holds the mean of its last period's ten 1 ms samples: the ramp
    // 4.5 ms late at each output instant (every 10 ms; the first output has one sample)
    const double t_out = std::floor(k / 10.0) * 0.010;
    EXPECT_NEAR(r, k < 10 ? 0.0 : t_out - 0.0045, 1e-12) << "t " << t;
    last = r;
  }
  // AND it changes only at its output instants: 10 changes in 100 ms
  ASSERT_EQ(changes_at.size(), 10u);
  for (std::size_t i = 0; i < changes_at.size(); ++i) EXPECT_NEAR(changes_at[i], 0.010 * static_cast<double>(i), 1e-12);
}

TEST(SensorChannel, HoldsOneValuePerOutputPeriod) {
  // GIVEN a noisy 100 Hz channel on 1 ms steps WHEN read 10 steps of one output period
  wh::SensorChannel ch(channel(0.05, 0.0, 0.0, 100.0, 0.0), 1.0, kStep_s, 9);
  const double first = ch.update(0.0, 0.0);
  // THEN the reading does not change within the period
  for (int k = 1; k < 10; ++k) EXPECT_EQ(ch.update(k * kStep_s, 0.0), first);
  EXPECT_NE(ch.update(0.010, 0.0), first);
}

// The variance of a channel's sent values (one per output period) over `seconds` of a constant truth.
double sent_variance(double rate_hz, double seconds, std::uint64_t seed) {
  wh::SensorChannel ch(channel(0.01, 0.0, 0.0, rate_hz, 0.0), 1.0, kStep_s, seed);
  const int period_steps = static_cast<int>(std::lround(1000.0 / rate_hz));
  const int steps = static_cast<int>(std::lround(seconds * 1000.0));
  double sum = 0.0, sum2 = 0.0;
  long n = 0;
  for (int k = 0; k < steps; ++k) {
    const double r = ch.update(k * kStep_s, 0.0);
    if (k >= period_steps && k % period_steps == 0) {  // each full period's output once
      sum += r;
      sum2 += r * r;
      ++n;
    }
  }
  const double mean = sum / static_cast<double>(n);
  return sum2 / static_cast<double>(n) - mean * mean;
}

TEST(SensorChannel, ASlowerSensorKeepsItsNoiseDensity) {
  // GIVEN the same channel (sigma 0.01 at 1 kHz) at 1 kHz and at 100 Hz, 200 s of a constant truth
  const double v1k = sent_variance(1000.0, 200.0, 11);  // 200,000 values
  const double v100 = sent_variance(100.0, 200.0, 12);  // 20,000 values
  // THEN the 1 kHz values carry the configured sigma (standard error of the variance 0.3 %)
  EXPECT_NEAR(v1k, 1e-4, 1e-4 * 0.015);
  // AND the 100 Hz values, each the mean of ten internal samples, a tenth of its variance (the
  // ratio's standard error about 1 %: 5 of them allowed)
  EXPECT_NEAR(v100 / v1k, 0.1, 0.1 * 0.05);
}

TEST(SensorChannel, AFasterThanInternalRateChannelSamplesAtItsOwnRate) {
  // GIVEN a noiseless 2 kHz channel on 0.5 ms steps WHEN the truth is a ramp
  wh::SensorChannel ch(channel(0.0, 0.0, 0.0, 2000.0, 0.0), 1.0, 0.5e-3, 1);
  EXPECT_EQ(ch.internal_rate_hz(), 2000.0);
  // THEN every step's reading is that step's truth (one internal sample per output)
  for (int k = 0; k < 50; ++k) EXPECT_NEAR(ch.update(k * 0.5e-3, k * 0.5e-3), k * 0.5e-3, 1e-12);
}

TEST(SensorChannel, RefusesWhatItCannotSimulate) {
  const auto message = [](const ws::TruckChannelSpec& c, double step_s) {
    try {
      wh::SensorChannel ch(c, 1.0, step_s, 1);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(channel(0.0, 0.0, 0.0, 0.0, 0.0), kStep_s).find("rate_hz"), std::string::npos);
  EXPECT_NE(message(channel(0.0, 0.0, 0.0, 100.0, -0.1), kStep_s).find("latency_s"), std::string::npos);
  EXPECT_NE(message(channel(0.0, 0.0, 0.0, 100.0, 0.0), 0.0).find("step_s"), std::string::npos);
  // AND updates faster than the step it was sized for would lose the delayed truth: refused
  wh::SensorChannel ch(channel(0.0, 0.0, 0.0, 1000.0, 0.010), 1.0, 1e-3, 1);
  EXPECT_THROW(
      {
        for (int k = 0; k < 100; ++k) ch.update(k * 1e-4, 0.0);
      },
      std::logic_error);
}

// A plant truth with every channel distinct.
wheelload::plant::TruckOutputs some_truth() {
  wheelload::plant::TruckOutputs o;
  for (int i = 0; i < wh::kTruckStationCount; ++i) o.ride_height_m[static_cast<std::size_t>(i)] = 0.001 * (i + 1);
  o.tractor_imu = {0.011, -0.012, 0.3, -1.4, 9.7, 0.021, -0.022};
  o.semitrailer_imu = {0.031, -0.032, 0.5, -1.6, 9.6, 0.041, -0.042};
  o.body_heave_m = {0.05, 0.07};
  o.legacy_heave_m = 0.05;
  return o;
}

// A sensor set with no noise, no quantum, no latency, sampling every step: readings = truth.
ws::SensorSpec ideal_sensors() {
  ws::SensorSpec s;
  s.noise_on = false;
  ws::TruckSensorSpec& t = s.truck;
  for (ws::TruckChannelSpec* c : {&t.ride_height_m, &t.angular_rate_radps, &t.specific_force_mps2, &t.attitude_rad,
                                  &t.steering_wheel_angle_rad, &t.wheel_speed_mps, &t.road_preview_m}) {
    *c = channel(0.0, 0.0, 0.0, 1000.0, 0.0);
  }
  return s;
}

TEST(TruckSensorSuite, EachReadingIsItsChannelsTruth) {
  // GIVEN ideal sensors WHEN the suite reads one step of truth
  wh::TruckSensorSuite suite(ideal_sensors(), 1, kStep_s);
  const wheelload::plant::TruckOutputs truth = some_truth();
  const wh::TruckKinematics kin{22.0, 0.07, 0.9, 0.012, -0.013};
  const wh::TruckReadings& r = suite.update(0.0, truth, kin);
  // THEN every channel carries its own truth
  for (int i = 0; i < wh::kTruckStationCount; ++i) {
    EXPECT_EQ(r.ride_height_m[static_cast<std::size_t>(i)], truth.ride_height_m[static_cast<std::size_t>(i)]) << i;
  }
  EXPECT_EQ(r.tractor_imu.roll_rate_radps, 0.011);
  EXPECT_EQ(r.tractor_imu.pitch_rate_radps, -0.012);
  EXPECT_EQ(r.tractor_imu.yaw_rate_radps, 0.07);  // from the kinematics: the plant has no yaw
  EXPECT_EQ(r.tractor_imu.accel_x_mps2, 0.3);
  EXPECT_EQ(r.tractor_imu.accel_y_mps2, -1.4);
  EXPECT_EQ(r.tractor_imu.accel_z_mps2, 9.7);
  EXPECT_EQ(r.tractor_roll_rad, 0.021);
  EXPECT_EQ(r.tractor_pitch_rad, -0.022);
  ASSERT_TRUE(r.has_semitrailer_imu);
  EXPECT_EQ(r.semitrailer_imu.roll_rate_radps, 0.031);
  EXPECT_EQ(r.semitrailer_imu.pitch_rate_radps, -0.032);
  EXPECT_EQ(r.semitrailer_imu.accel_y_mps2, -1.6);
  EXPECT_EQ(r.semitrailer_imu.accel_z_mps2, 9.6);
  EXPECT_EQ(r.steering_wheel_angle_rad, 0.9);
  EXPECT_EQ(r.speed_mps, 22.0);
  EXPECT_EQ(r.preview_left_m, 0.012);
  EXPECT_EQ(r.preview_right_m, -0.013);
}

TEST(TruckSensorSuite, NoReadingDependsOnABodysAbsoluteHeave) {
  // GIVEN two truths that differ only in the bodies' heave (and the legacy heave point's)
  wheelload::plant::TruckOutputs a = some_truth(), b = some_truth();
  b.body_heave_m = {0.25, -0.30};
  b.legacy_heave_m = 0.25;
  b.legacy_heave_rate_mps = 1.0;
  // WHEN two suites with the same seed read them
  wh::TruckSensorSuite sa(ws::SensorSpec{}, 5, kStep_s), sb(ws::SensorSpec{}, 5, kStep_s);
  const wh::TruckKinematics kin{20.0, 0.0, 0.0, 0.0, 0.0};
  for (int k = 0; k < 50; ++k) {
    const wh::TruckReadings ra = sa.update(k * kStep_s, a, kin);
    const wh::TruckReadings rb = sb.update(k * kStep_s, b, kin);
    // THEN they read the same: no sensor of the set sees the heave
    EXPECT_EQ(ra.ride_height_m, rb.ride_height_m);
    EXPECT_EQ(ra.tractor_imu.accel_z_mps2, rb.tractor_imu.accel_z_mps2);
    EXPECT_EQ(ra.tractor_roll_rad, rb.tractor_roll_rad);
    EXPECT_EQ(ra.semitrailer_imu.accel_z_mps2, rb.semitrailer_imu.accel_z_mps2);
  }
}

TEST(TruckSensorSuite, TheSeedGivesTheNoiseAndTheSemitrailerImuIsOptional) {
  const wheelload::plant::TruckOutputs truth = some_truth();
  const wh::TruckKinematics kin{20.0, 0.0, 0.0, 0.0, 0.0};
  wh::TruckSensorSuite s1(ws::SensorSpec{}, 1, kStep_s), s1b(ws::SensorSpec{}, 1, kStep_s), s2(ws::SensorSpec{}, 2, kStep_s);
  const wh::TruckReadings r1 = s1.update(0.0, truth, kin);
  EXPECT_EQ(r1.ride_height_m, s1b.update(0.0, truth, kin).ride_height_m) << "same seed, same readings";
  EXPECT_NE(r1.ride_height_m, s2.update(0.0, truth, kin).ride_height_m) << "another seed, other noise";
  // AND the channels' noise streams are independent: neighbouring stations differ in error
  EXPECT_NE(r1.ride_height_m[0] - truth.ride_height_m[0], r1.ride_height_m[1] - truth.ride_height_m[1]);
  ws::SensorSpec without;
  without.truck.semitrailer_imu = false;
  wh::TruckSensorSuite s3(without, 1, kStep_s);
  EXPECT_FALSE(s3.update(0.0, truth, kin).has_semitrailer_imu);
}

TEST(TruckSensorSuite, TheDefaultsSampleAtTheirRatesWithTheirLatencies) {
  // GIVEN the default sensor set with noise off WHEN a ride height steps at t = 0.1 s
  ws::SensorSpec s;
  s.noise_on = false;
  wh::TruckSensorSuite suite(s, 1, kStep_s);
  wheelload::plant::TruckOutputs truth = some_truth();
  const wh::TruckKinematics kin{};
  double seen = -1.0;
  for (int k = 0; k < 300; ++k) {
    const double t = k * kStep_s;
    truth.ride_height_m[0] = t >= 0.1 - 1e-12 ? 0.02 : 0.0;
    if (suite.update(t, truth, kin).ride_height_m[0] == 0.02 && seen < 0.0) seen = t;
  }
  // THEN it is read in full at the first 100 Hz output whose whole period lies at least the 10 ms
  // latency after it (the output at 0.110 s averages 0.091..0.100 s of truth: 0.002; at 0.120 s
  // all of 0.101..0.110 s)
  EXPECT_NEAR(seen, 0.120, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// The scenario's sensors.truck

TEST(ScenarioTruckSensors, FieldsAreReadWrittenAndCheckedWithTheirPath) {
  // GIVEN a scenario setting some of the truck's channels
  const ws::Scenario s = ws::parse_scenario(
      R"({"sensors": {"truck": {"ride_height": {"sigma_m": 0.001, "latency_s": 0.02, "rate_hz": 50},
                                "angular_rate": {"bias_radps": 0.002}, "semitrailer_imu": false}}})",
      "test.json", "");
  // THEN those fields are taken, the rest keep their defaults
  EXPECT_EQ(s.sensors.truck.ride_height_m.sigma, 0.001);
  EXPECT_EQ(s.sensors.truck.ride_height_m.latency_s, 0.02);
  EXPECT_EQ(s.sensors.truck.ride_height_m.rate_hz, 50.0);
  EXPECT_EQ(s.sensors.truck.ride_height_m.quantum, ws::TruckSensorSpec{}.ride_height_m.quantum);
  EXPECT_EQ(s.sensors.truck.angular_rate_radps.bias, 0.002);
  EXPECT_FALSE(s.sensors.truck.semitrailer_imu);
  // AND what scenario_to_json writes reads back the same
  const ws::Scenario back = ws::parse_scenario(ws::scenario_to_json(s), "back.json", "");
  EXPECT_EQ(back.sensors.truck.ride_height_m.latency_s, 0.02);
  EXPECT_EQ(back.sensors.truck.angular_rate_radps.bias, 0.002);
  EXPECT_EQ(back.sensors.truck.wheel_speed_mps.quantum, ws::TruckSensorSpec{}.wheel_speed_mps.quantum);
  EXPECT_FALSE(back.sensors.truck.semitrailer_imu);
  // AND a bad value or an unknown field is refused naming its full path
  const auto error_of = [](const std::string& text) {
    try {
      ws::parse_scenario(text, "bad.json", "");
    } catch (const ws::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of(R"({"sensors": {"truck": {"attitude": {"latency_s": -1}}}})"),
            "bad.json: sensors.truck.attitude.latency_s: value -1 is outside [0, 1]");
  EXPECT_EQ(error_of(R"({"sensors": {"truck": {"wheel_speed": {"sigma_m": 0.1}}}})"),
            "bad.json: sensors.truck.wheel_speed.sigma_m: unknown field (see docs/scenarios.md)");
  EXPECT_EQ(error_of(R"({"sensors": {"truck": {"heave": {}}}})"),
            "bad.json: sensors.truck.heave: unknown field (see docs/scenarios.md)");
}

}  // namespace

TEST(TruckSensorSuite, AStandingTruckReadsZeroSpeedNeverANegativeOne) {
  // GIVEN the default (noisy) wheel-speed channel WHEN the truck stands, then creeps
  ws::SensorSpec spec;
  wh::TruckSensorSuite suite(spec, 1, kStep_s);
  const wheelload::plant::TruckOutputs truth = some_truth();
  int negative = 0, nonzero_standing = 0;
  for (int k = 0; k < 5000; ++k) {
    const wh::TruckReadings& r = suite.update(k * kStep_s, truth, wh::TruckKinematics{0.0, 0.0, 0.0, 0.0, 0.0});
    negative += r.speed_mps < 0.0;
    nonzero_standing += r.speed_mps != 0.0;
  }
  // THEN it reads exactly 0 (below the sensor's lowest detectable speed, and never backwards:
  // CCVS cannot carry a negative speed, the ECU would reject the frame and time the speed out)
  EXPECT_EQ(negative, 0);
  EXPECT_EQ(nonzero_standing, 0);
  // AND a crawl at 0.02 m/s, below the noise's sigma, never reads negative either
  for (int k = 5000; k < 10000; ++k) {
    negative += suite.update(k * kStep_s, truth, wh::TruckKinematics{0.2, 0.0, 0.0, 0.0, 0.0}).speed_mps < 0.0;
  }
  EXPECT_EQ(negative, 0);
}

// ---------------------------------------------------------------------------------------------
// The bus profile (scenario bus.profile) and the rates it gives the truck's channels

#include "wheelload/harness/bus_profile_inputs.hpp"
#include "wheelload/protocol/bus_profiles.hpp"

namespace {

std::string scenario_error(const std::string& text) {
  try {
    ws::parse_scenario(text, "s.json", "");
  } catch (const ws::ScenarioError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(ScenarioBusProfile, TheScenarioNamesAreTheProtocolsProfiles) {
  const std::vector<std::string> names = ws::bus_profile_names();
  ASSERT_EQ(names.size(), static_cast<std::size_t>(wheelload::protocol::kBusProfileCount));
  for (int i = 0; i < wheelload::protocol::kBusProfileCount; ++i) {
    EXPECT_EQ(names[static_cast<std::size_t>(i)], wheelload::protocol::bus_profile(static_cast<wheelload::protocol::BusProfileId>(i)).name);
  }
  EXPECT_EQ(names[0], wheelload::protocol::bus_profile(wheelload::protocol::kDefaultBusProfile).name);
}

TEST(ScenarioBusProfile, TheTruckDefaultsTo500kTheLegacyPlantsHaveNone) {
  EXPECT_EQ(ws::builtin_scenario("default").bus_profile, "j1939-500k");
  EXPECT_EQ(ws::parse_scenario(R"({"bus": {"profile": "j1939-fd"}})", "s.json", "").bus_profile, "j1939-fd");
  EXPECT_EQ(ws::parse_scenario(R"({"plant": "8dof"})", "s.json", "").bus_profile, "");
  // AND a bad name or a profile on a legacy plant is refused naming the field
  EXPECT_NE(scenario_error(R"({"bus": {"profile": "j1939-1m"}})").find("bus.profile"), std::string::npos);
  EXPECT_NE(scenario_error(R"({"plant": "10dof", "bus": {"profile": "j1939-250k"}})").find("bus.profile"), std::string::npos);
  EXPECT_NE(scenario_error(R"({"bus": {"rate": 5}})").find("bus.rate"), std::string::npos);
  // AND it survives writing and reading back; a rate the profile set is not pinned in the file
  const ws::Scenario s = ws::parse_scenario(R"({"bus": {"profile": "j1939-250k"}})", "s.json", "");
  const std::string text = ws::scenario_to_json(s);
  const ws::Scenario back = ws::parse_scenario(text, "back.json", "");
  EXPECT_EQ(back.bus_profile, "j1939-250k");
  EXPECT_FALSE(back.sensors.truck.ride_height_m.rate_given) << text;
  EXPECT_FALSE(back.sensors.truck.semitrailer_imu_rate_given) << text;
}

TEST(ScenarioBusProfile, EachChannelSamplesAtItsProfilesRateUnlessTheScenarioGivesOne) {
  ws::Scenario s = ws::builtin_scenario("default");
  const auto rates = [&] {
    const ws::TruckSensorSpec t = wh::truck_sensors_for(s).truck;
    return std::vector<double>{t.ride_height_m.rate_hz, t.angular_rate_radps.rate_hz, t.specific_force_mps2.rate_hz,
                               t.semitrailer_imu_rate_hz, t.road_preview_m.rate_hz};
  };
  EXPECT_EQ(rates(), (std::vector<double>{100, 100, 50, 50, 100}));
  ws::set_bus_profile(s, "j1939-250k");
  EXPECT_EQ(rates(), (std::vector<double>{50, 50, 50, 50, 50}));
  ws::set_bus_profile(s, "j1939-fd");
  EXPECT_EQ(rates(), (std::vector<double>{1000, 1000, 1000, 100, 1000}));
  // AND a rate the scenario gives wins over the profile's
  s = ws::parse_scenario(R"({"sensors": {"truck": {"ride_height": {"rate_hz": 1000}}}})", "s.json", "");
  EXPECT_EQ(rates()[0], 1000.0);
  EXPECT_EQ(rates()[1], 100.0);
  // AND --bus-profile on a legacy plant is refused
  ws::Scenario legacy = ws::parse_scenario(R"({"plant": "8dof"})", "s.json", "");
  EXPECT_THROW(ws::set_bus_profile(legacy, "j1939-500k"), ws::ScenarioError);
  EXPECT_THROW(ws::set_bus_profile(s, "can-2m"), ws::ScenarioError);
}
