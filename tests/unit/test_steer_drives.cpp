// The steering-driven drives through the harness: the scenario's steering wheel, the yaw-plane
// model's lateral accelerations into the truck plant, the plant's truth in the rows, and a run
// that ends cleanly when the truck rolls over (docs/scenarios.md, "Steering-driven manoeuvres").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "wheelload/harness/estimators.hpp"
#include "wheelload/harness/simulation.hpp"
#include "wheelload/harness/steer_drive.hpp"
#include "wheelload/plant/truck_plant.hpp"
#include "wheelload/plant/yaw_plane.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace wh = wheelload::harness;
namespace wp = wheelload::plant;
namespace ws = wheelload::scenario;
namespace wo = wheelload::observer;

namespace {
constexpr double kG = 9.81;

ws::Scenario steer_ramp() {
  ws::Scenario s = ws::builtin_scenario("default");
  s.name = "steer-ramp-test";
  s.duration_s = 30.0;
  s.speed = {{0.0, 80.0 / 3.6}};
  s.road.kind = ws::RoadSpec::Kind::kFlat;
  s.manoeuvre = {};
  s.manoeuvre.kind = ws::Manoeuvre::Kind::kSteerRamp;
  s.manoeuvre.start_s = 2.0;
  s.manoeuvre.amplitude_rad = 3.0;
  s.manoeuvre.rate_radps = 0.1;
  s.observer.model = "8dof";
  return s;
}

wh::RunResult run(const ws::Scenario& s) {
  const wo::VehicleParams p = wo::reference_vehicle();
  auto est = wh::make_observer_estimator(s, p);
  wh::RunOptions o;
  o.keep_rows = true;
  return wh::run(s, p, *est, o);
}

double total_weight_N() {
  const wp::TruckDescription d = wp::describe_truck(wo::reference_vehicle());
  double m = d.tractor.mass_kg + d.semitrailer.mass_kg;
  for (const auto& a : d.axle) m += 2.0 * a.unsprung_mass_kg;
  return m * kG;
}
}  // namespace

TEST(SteerDrives, SteeringWheelAngleOfEachKind) {
  ws::Manoeuvre m;
  m.start_s = 1.0;
  m.amplitude_rad = 1.0;
  m.rate_radps = 2.0;
  m.kind = ws::Manoeuvre::Kind::kJTurn;
  EXPECT_EQ(ws::steering_wheel_angle_rad(m, 0.9), 0.0);
  EXPECT_NEAR(ws::steering_wheel_angle_rad(m, 1.25), 0.5, 1e-12);
  EXPECT_NEAR(ws::steering_wheel_angle_rad(m, 5.0), 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(ws::lateral_accel_mps2(m, 2.0)));  // the yaw-plane model gives it
  m.kind = ws::Manoeuvre::Kind::kFishhook;
  m.hold_s = 0.5;
  m.counter_amplitude_rad = 1.5;
  EXPECT_NEAR(ws::steering_wheel_angle_rad(m, 1.9), 1.0, 1e-12);   // held
  EXPECT_NEAR(ws::steering_wheel_angle_rad(m, 2.25), 0.5, 1e-12);  // on its way back at 2 rad/s
  EXPECT_NEAR(ws::steering_wheel_angle_rad(m, 9.0), -1.5, 1e-12);  // further the other way
  m.kind = ws::Manoeuvre::Kind::kSteerLaneChange;
  m.period_s = 2.0;
  m.gap_s = 1.0;
  m.sines = 1;
  EXPECT_NEAR(ws::steering_wheel_angle_rad(m, 1.5), 1.0, 1e-12);
  EXPECT_EQ(ws::steering_wheel_angle_rad(m, 4.5), 0.0);
  m.sines = 2;
  EXPECT_NEAR(ws::steering_wheel_angle_rad(m, 4.5), -1.0, 1e-12);  // the mirrored sine
}

TEST(SteerDrives, SteeringLeadsTheLateralAcceleration) {
  // A J-turn: the steering wheel is at its held angle before the lateral acceleration is at
  // half its steady value (what a_y-driven drives cannot show: their steering follows a_y).
  const wp::TruckDescription d = wp::describe_truck(wo::reference_vehicle());
  const wp::TruckPlant statics(d);
  ws::Manoeuvre m;
  m.kind = ws::Manoeuvre::Kind::kJTurn;
  m.start_s = 1.0;
  m.amplitude_rad = 0.8;
  m.rate_radps = 8.0;  // at the held angle 0.1 s after the start
  const wh::SteerDrive drive(m, {{0.0, 22.0}}, wp::yaw_plane_params(d, statics.static_tyre_load_N()), 10.0, 0.001);
  const double steady = drive.at(10.0).tractor_lateral_accel_mps2;
  ASSERT_GT(steady, 0.5);
  double half_at = 0.0;
  for (double t = 1.0; t < 10.0; t += 0.001) {
    if (drive.at(t).tractor_lateral_accel_mps2 >= 0.5 * steady) {
      half_at = t;
      break;
    }
  }
  EXPECT_GT(half_at - 1.1, 0.1);
  // And the semitrailer's follows the tractor's later still.
  double trailer_half_at = 0.0;
  const double trailer_steady = drive.at(10.0).semitrailer_lateral_accel_mps2;
  for (double t = 1.0; t < 10.0; t += 0.001) {
    if (drive.at(t).semitrailer_lateral_accel_mps2 >= 0.5 * trailer_steady) {
      trailer_half_at = t;
      break;
    }
  }
  EXPECT_GT(trailer_half_at, half_at);
}

TEST(SteerDrives, SteerRampRunsThroughFirstLiftAndEndsCleanlyAtRollover) {
  const ws::Scenario s = steer_ramp();
  wh::RunResult r;
  ASSERT_NO_THROW(r = run(s));
  const wh::Summary& sum = r.summary;
  ASSERT_TRUE(sum.first_wheel_lift_s.has_value());
  ASSERT_TRUE(sum.rolled_over_at_s.has_value());
  EXPECT_GT(*sum.rolled_over_at_s, *sum.first_wheel_lift_s);
  EXPECT_LT(*sum.rolled_over_at_s, s.duration_s);
  EXPECT_DOUBLE_EQ(sum.duration_s, *sum.rolled_over_at_s);
  ASSERT_FALSE(r.rows.empty());
  EXPECT_LE(r.rows.back().t_s, *sum.rolled_over_at_s);
  EXPECT_GT(r.rows.back().t_s, *sum.rolled_over_at_s - 0.1);  // the rows up to the end
  EXPECT_TRUE(std::isfinite(sum.ltr_rms_error));
  const double W = total_weight_N();
  const wh::Row* at_lift = nullptr;
  for (const wh::Row& row : r.rows) {
    for (double f : row.station_load_true_N) ASSERT_TRUE(std::isfinite(f) && f >= 0.0) << "t = " << row.t_s;
    ASSERT_TRUE(std::isfinite(row.semitrailer_lateral_accel_mps2));
    const double total = std::accumulate(row.station_load_true_N.begin(), row.station_load_true_N.end(), 0.0);
    // The seed's wheel loads are the stations' sums.
    EXPECT_NEAR(total, row.load_true_N.sum(), 1e-6 * W);
    const bool lifted = *std::min_element(row.station_load_true_N.begin(), row.station_load_true_N.end()) <= 0.0;
    if (row.t_s < *sum.first_wheel_lift_s) {
      EXPECT_FALSE(lifted) << "t = " << row.t_s;
    } else if (at_lift == nullptr) {
      at_lift = &row;
      // A slow ramp is quasi-steady: the tyres carry the weight (no vertical inertia to speak of).
      EXPECT_NEAR(total, W, 0.01 * W);
    }
  }
  ASSERT_NE(at_lift, nullptr);
  // The static rollover threshold's neighbourhood: the plant's steady turn lifts the first
  // wheel at 4.55-4.6 m/s^2 (TruckPlant test SteadyTurnPastAnAxlesLiftOff...).
  EXPECT_GT(at_lift->lateral_accel_mps2, 4.3);
  EXPECT_LT(at_lift->lateral_accel_mps2, 4.9);
  std::printf("first lift at %.3f s: tractor a_y %.3f, semitrailer a_y %.3f m/s^2; rolled over at %.3f s\n",
              *sum.first_wheel_lift_s, at_lift->lateral_accel_mps2, at_lift->semitrailer_lateral_accel_mps2,
              *sum.rolled_over_at_s);
}

TEST(SteerDrives, AyDrivenDrivesKeepTheirLateralAccelerationAndLegacyPlantsHaveNoStations) {
  ws::Scenario s = ws::builtin_scenario("default");
  s.duration_s = 1.0;
  s.manoeuvre.start_s = 0.2;
  s.manoeuvre.period_s = 0.5;
  s.observer.model = "8dof";
  // A flat road: on the default ISO 8608 class C road at 80 km/h a tyre of the truck plant
  // leaves the road for an instant at 3.1 s (a real lift, which first_wheel_lift_s reports).
  s.road.kind = ws::RoadSpec::Kind::kFlat;
  for (const char* plant : {"truck", "10dof"}) {
    s.plant = plant;
    if (s.plant != "truck") s.bus_profile.clear();
    const wh::RunResult r = run(s);
    EXPECT_FALSE(r.summary.rolled_over_at_s.has_value());
    EXPECT_FALSE(r.summary.first_wheel_lift_s.has_value());
    for (const wh::Row& row : r.rows) {
      EXPECT_EQ(row.semitrailer_lateral_accel_mps2, row.lateral_accel_mps2);
      EXPECT_EQ(row.lateral_accel_mps2, ws::lateral_accel_mps2(s.manoeuvre, row.t_s));
      for (double f : row.station_load_true_N) EXPECT_EQ(std::isnan(f), s.plant != "truck") << plant;
    }
  }
}

TEST(SteerDrives, ScenarioFileReadsAndWritesTheSteeringKinds) {
  const std::string text = R"({"manoeuvre": {"type": "fishhook", "start_s": 1, "amplitude_rad": 1.0,
                                "rate_radps": 12, "hold_s": 0.5}})";
  const ws::Scenario s = ws::parse_scenario(text, "fishhook.json", "");
  EXPECT_EQ(s.manoeuvre.kind, ws::Manoeuvre::Kind::kFishhook);
  EXPECT_EQ(s.manoeuvre.counter_amplitude_rad, 1.0);  // the amplitude's unless given
  const ws::Scenario back = ws::parse_scenario(ws::scenario_to_json(s), "written", "");
  EXPECT_EQ(back.manoeuvre.kind, s.manoeuvre.kind);
  EXPECT_EQ(back.manoeuvre.rate_radps, 12.0);
  EXPECT_EQ(back.manoeuvre.hold_s, 0.5);
  // A ramp without a rate, a sines count other than 1 or 2: errors naming the field.
  try {
    ws::parse_scenario(R"({"manoeuvre": {"type": "j_turn", "amplitude_rad": 1.0}})", "x.json", "");
    ADD_FAILURE() << "no error";
  } catch (const ws::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("manoeuvre.rate_radps"), std::string::npos) << e.what();
  }
  try {
    ws::parse_scenario(R"({"manoeuvre": {"type": "steer_lane_change", "amplitude_rad": 1.0, "sines": 3}})", "x.json", "");
    ADD_FAILURE() << "no error";
  } catch (const ws::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("manoeuvre.sines"), std::string::npos) << e.what();
  }
  // An a_y-driven scenario's written file has no steering fields (as before they existed).
  EXPECT_EQ(ws::scenario_to_json(ws::builtin_scenario("default")).find("amplitude_rad"), std::string::npos);
}

TEST(SteerDrives, TheFirmwaresRolloverOutputsAndTheLiftAreTimedAtEveryStepNotAtTheRows) {
  // GIVEN the firmware in process on a J-turn at 80 km/h that lifts a wheel (the rollover
  // bench's drive: the truck plant at its design payload, a smooth road)
  const ws::Scenario s = ws::parse_scenario(R"({"name": "j-turn-80", "duration_s": 5.0,
      "plant": {"model": "truck", "payload_fraction": 1.0}, "speed": {"kmh": 80},
      "manoeuvre": {"type": "j_turn", "start_s": 2, "amplitude_rad": 1.8, "rate_radps": 3.0},
      "road": {"type": "iso8608", "class": "A", "seed": 1}, "seed": 1,
      "output": {"rate_hz": 200, "metrics_start_s": 1.0}})",
                                            "j-turn.json", "");
  const wo::VehicleParams p = wo::reference_vehicle();
  auto est = wh::make_inprocess_ecu_estimator(s, p);
  wh::RunOptions o;
  o.keep_rows = true;
  const wh::RunResult r = wh::run(s, p, *est, o);
  const wh::Summary& sum = r.summary;
  ASSERT_GT(r.rows.size(), 100u);
  const double report_period_s = r.rows[1].t_s - r.rows[0].t_s;
  ASSERT_GT(report_period_s, 0.005);  // the ECU's load period: the rows are that coarse

  // THEN the sustained lift is a run of lifted rows kSustainedLift_s long from its start, at or
  // after the first instantaneous lift
  ASSERT_TRUE(sum.first_wheel_lift_s.has_value());
  ASSERT_TRUE(sum.first_sustained_wheel_lift_s.has_value());
  const double lift = *sum.first_sustained_wheel_lift_s;
  EXPECT_GE(lift, *sum.first_wheel_lift_s);
  int lifted_rows = 0;
  for (const wh::Row& row : r.rows) {
    if (row.t_s < lift - 1e-9 || row.t_s > lift + wh::kSustainedLift_s + 1e-9) continue;
    EXPECT_LE(*std::min_element(row.station_load_true_N.begin(), row.station_load_true_N.end()), 0.0) << row.t_s;
    ++lifted_rows;
  }
  EXPECT_GE(lifted_rows, 2);

  // AND the rollover events are changes, in time order, and the rows are samples of them: at
  // every row the level and trigger are those of the last event at or before it
  ASSERT_FALSE(sum.rollover_events.empty());
  EXPECT_EQ(sum.rollover_events_dropped, 0);
  for (std::size_t i = 1; i < sum.rollover_events.size(); ++i) {
    const auto& a = sum.rollover_events[i - 1];
    const auto& b = sum.rollover_events[i];
    EXPECT_GT(b.t_s, a.t_s);
    EXPECT_TRUE(a.warning_level != b.warning_level || a.baseline_triggered != b.baseline_triggered) << b.t_s;
  }
  std::size_t e = 0;
  for (const wh::Row& row : r.rows) {
    while (e + 1 < sum.rollover_events.size() && sum.rollover_events[e + 1].t_s <= row.t_s + 1e-9) ++e;
    ASSERT_LE(sum.rollover_events[e].t_s, row.t_s + 1e-9);
    EXPECT_EQ(row.warning_level, sum.rollover_events[e].warning_level) << row.t_s;
    EXPECT_EQ(row.baseline_triggered, sum.rollover_events[e].baseline_triggered) << row.t_s;
  }
  // AND the warning is known at the step it arrived: no later than the first row that shows it,
  // and less than one load period before it; and it came before the lift
  double warned_s = -1.0, row_warned_s = -1.0;
  for (const auto& ev : sum.rollover_events)
    if (ev.warning_level >= 2) {
      warned_s = ev.t_s;
      break;
    }
  for (const wh::Row& row : r.rows)
    if (row.warning_level >= 2) {
      row_warned_s = row.t_s;
      break;
    }
  ASSERT_GT(warned_s, 0.0);
  ASSERT_GT(row_warned_s, 0.0);
  EXPECT_LE(warned_s, row_warned_s + 1e-9);
  EXPECT_GT(warned_s, row_warned_s - report_period_s - 1e-9);
  EXPECT_LT(warned_s, lift);
  std::printf("warning at %.3f s (the rows: %.3f s), sustained lift at %.3f s (first hop %.3f s)\n", warned_s,
              row_warned_s, lift, *sum.first_wheel_lift_s);
}
