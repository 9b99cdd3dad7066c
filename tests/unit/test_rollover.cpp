// The rollover monitor (issue 17, app/rollover_monitor.hpp): predicted LTR, time to rollover,
// graded warnings, recommended speed and the lateral-acceleration baseline, on a small test
// vehicle (a steering-to-lateral-acceleration lag, a roll lag, an LTR gain per axle that is NOT
// the monitor's prior, so it must learn it); and WL_ROLLOVER through the codec and the
// application.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "wheelload/app/ecu_app.hpp"
#include "wheelload/app/rollover_monitor.hpp"
#include "wheelload/hal/memory/memory_can_bus.hpp"
#include "wheelload/harness/bus_frames.hpp"
#include "wheelload/harness/scorer.hpp"
#include "wheelload/harness/setup.hpp"
#include "wheelload/scenario/scenario.hpp"
#include "wheelload/observer/vehicle_description.hpp"
#include "wheelload/protocol/messages.hpp"

namespace wa = wheelload::app;
namespace wp = wheelload::protocol;
namespace wo = wheelload::observer;
namespace wh = wheelload::harness;
using wheelload::hal::CanFrame;
using wheelload::hal::CanStatus;
using wheelload::hal::memory::MemoryCanBus;

namespace {

constexpr double kDt = 0.01;  // 100 Hz steps
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The test vehicle: road-wheel angle -> a_y (steady gain with its own understeer, first-order
// lag) -> each axle's LTR (its own gain, first-order roll lag), yaw rate = a_y / v.
struct TestTruck {
  double wheelbase_m = 4.0, understeer_s2pm = 0.003, steering_ratio = 20.0;
  double lateral_lag_s = 0.25, roll_lag_s = 0.2;
  double gain[3] = {0.10, 0.11, 0.14};  // LTR per m/s^2 (the semitrailer's highest)
  double speed_mps = 20.0;
  double ay = 0.0, ay_f[3] = {0, 0, 0};
  double swa_rad = 0.0;
  // The semitrailer's a_y follows the tractor's this far behind (a lag of d / v); 0: the same.
  double trailer_lag_m = 0.0, ay_trailer = 0.0;
  double steady_ay(double swa) const {
    const double v = speed_mps;
    return v * v * (swa / steering_ratio) / (wheelbase_m + understeer_s2pm * v * v);
  }
  void settle() {
    ay = steady_ay(swa_rad);
    ay_trailer = ay;
    for (double& a : ay_f) a = ay;
  }
  void advance(double dt) {
    ay += (1.0 - std::exp(-dt / lateral_lag_s)) * (steady_ay(swa_rad) - ay);
    ay_trailer = trailer_lag_m > 0.0 ? ay_trailer + (1.0 - std::exp(-dt * speed_mps / trailer_lag_m)) * (ay - ay_trailer) : ay;
    for (int i = 0; i < 3; ++i) ay_f[i] += (1.0 - std::exp(-dt / roll_lag_s)) * ((i == 2 ? ay_trailer : ay) - ay_f[i]);
  }
  double ltr(int i) const { return gain[i] * ay_f[i]; }
  double worst_ltr() const {
    double w = 0.0;
    for (int i = 0; i < 3; ++i)
      if (std::abs(ltr(i)) > std::abs(w)) w = ltr(i);
    return w;
  }
  wa::RolloverInputs<double> inputs() const {
    wa::RolloverInputs<double> in;
    for (int i = 0; i < 3; ++i) in.axle_ltr[i] = ltr(i);
    in.loads_valid = true;
    in.lateral_accel_mps2 = ay;
    in.lateral_fresh = true;
    in.yaw_rate_radps = ay / speed_mps;
    in.steering_wheel_angle_rad = swa_rad;
    in.steering_fresh = true;
    in.speed_mps = speed_mps;
    in.speed_fresh = true;
    return in;
  }
};

// The monitor's vehicle: priors 20-30 % off the test truck's gains; K's prior the default (0.004, the
// test truck's is 0.003).
wa::RolloverVehicle test_vehicle() {
  wa::RolloverVehicle v;
  v.wheelbase_m = 4.0f;
  v.ltr_gain_prior[0] = 0.08f;
  v.ltr_gain_prior[1] = 0.09f;
  v.ltr_gain_prior[2] = 0.11f;
  v.track_m = 2.0f;
  v.design_cg_height_m = 2.0f;
  return v;
}

// A steady turn of `seconds` at the truck's steering (the monitor learns its K and gains).
void hold(TestTruck& truck, wa::RolloverMonitor<double>& m, double seconds) {
  for (int k = 0; k < static_cast<int>(seconds / kDt + 0.5); ++k) {
    truck.advance(kDt);
    m.step(truck.inputs(), kDt);
  }
}

// A warm-up that excites the gains: left and right turns of rising size, 40 s.
void warm_up(TestTruck& truck, wa::RolloverMonitor<double>& m) {
  const double swa[] = {0.4, -0.4, 0.8, -0.8, 1.2, -1.2, 0.6, -0.6};
  for (double s : swa) {
    truck.swa_rad = s;
    hold(truck, m, 5.0);
  }
  truck.swa_rad = 0.0;
  hold(truck, m, 5.0);
}

// After the warm-up, a steady turn at the steering-wheel angle `swa_rad`, held for `seconds`.
void warm_up_and_turn(TestTruck& truck, wa::RolloverMonitor<double>& m, double swa_rad, double seconds) {
  warm_up(truck, m);
  truck.swa_rad = swa_rad;
  hold(truck, m, seconds);
}

}  // namespace

TEST(RolloverMonitor, SteadyTurnPredictsTheCurrentLtrAndNoRollover) {
  // GIVEN a monitor that has seen some turns WHEN the truck holds a steady turn (constant
  // steering, a_y and yaw rate) for 10 s THEN the predicted LTR is the current one, no wheel
  // lifts within the horizon, and the level is 0
  const wa::RolloverConfig c;
  wa::RolloverMonitor<double> m(c, test_vehicle());
  TestTruck truck;
  warm_up_and_turn(truck, m, 1.0, 10.0);
  const auto& s = m.state();
  ASSERT_TRUE(s.ltr_available);
  EXPECT_NEAR(s.ltr_worst_now, truck.worst_ltr(), 1e-9);
  EXPECT_GT(std::abs(truck.worst_ltr()), 0.2);
  EXPECT_NEAR(s.ltr_predicted, s.ltr_worst_now, 0.01);
  EXPECT_NEAR(s.ltr_peak, s.ltr_worst_now, 0.01);
  EXPECT_FALSE(s.has_time_to_rollover);
  EXPECT_EQ(s.level, 0);
  // AND it has learnt the truck: its understeer and the semitrailer's gain
  EXPECT_NEAR(m.understeer_s2pm(), truck.understeer_s2pm, 0.0005);
  EXPECT_NEAR(m.ltr_gain(2), truck.gain[2], 0.1 * truck.gain[2]);
}

TEST(RolloverMonitor, RampTimeToRolloverMatchesTheCrossing) {
  // GIVEN a truck whose steering ramps steadily, so that a_y and the LTR ramp (behind their
  // lags) until the semitrailer's |LTR| reaches the lift LTR
  const wa::RolloverConfig c;
  wa::RolloverMonitor<double> m(c, test_vehicle());
  TestTruck truck;
  warm_up(truck, m);
  const double swa_rate = 0.25;  // rad/s at the steering wheel
  // The truck's own crossing, run ahead on a copy.
  double t_cross = -1.0;
  {
    TestTruck ahead = truck;
    for (int k = 1; k < 2000 && t_cross < 0.0; ++k) {
      ahead.swa_rad += swa_rate * kDt;
      ahead.advance(kDt);
      if (std::abs(ahead.worst_ltr()) >= static_cast<double>(c.lift_ltr)) t_cross = k * kDt;
    }
  }
  ASSERT_GT(t_cross, 3.0);
  // WHEN the monitor runs along the ramp THEN, once the crossing is within the steering trend's
  // reach plus the lags (a ramp sustained for more than 3 s is carried on for
  // sustained_trend_max_s, 1.5 s: 1.7 s with the lags), its time to rollover is the time left to
  // the crossing within 0.15 s
  ASSERT_GT(t_cross, static_cast<double>(c.sustained_trend_max_s / c.sustained_trend_fraction) + 2.0);
  const double reach_s = static_cast<double>(c.sustained_trend_max_s) + 0.2;
  int checked = 0;
  for (int k = 1; k * kDt < t_cross - 0.05; ++k) {
    truck.swa_rad += swa_rate * kDt;
    truck.advance(kDt);
    const auto& s = m.step(truck.inputs(), kDt);
    const double left = t_cross - k * kDt;
    if (left <= reach_s && left >= 0.2) {
      ASSERT_TRUE(s.has_time_to_rollover) << "at " << left << " s before the crossing";
      EXPECT_NEAR(s.time_to_rollover_s, left, 0.15) << "at " << left << " s before the crossing";
      ++checked;
    }
    if (left > 3.5) {
      EXPECT_FALSE(s.has_time_to_rollover) << "beyond the horizon, at " << left << " s";
    }
  }
  EXPECT_GT(checked, static_cast<int>(0.9 * (reach_s - 0.2) / kDt));
  // AND the warning rose through the levels to imminent before the crossing
  EXPECT_EQ(m.state().level, 3);
}

TEST(RolloverMonitor, ShortSteeringSwingIsNotCarriedOnAsARamp) {
  // GIVEN the same steering rate as a ramp WHEN it lasts only 0.4 s (a lane change's swing) THEN
  // the trend is carried on for steering_trend_s only: the prediction once the steering stops is
  // the settled LTR of the steering reached plus at most the short trend, not the ramp's
  const wa::RolloverConfig c;
  wa::RolloverMonitor<double> m(c, test_vehicle());
  TestTruck truck;
  warm_up(truck, m);
  double peak_pred = 0.0;
  for (int k = 0; k < 40; ++k) {
    truck.swa_rad += 2.0 * kDt;  // 2 rad/s for 0.4 s: to 0.8 rad
    truck.advance(kDt);
    const auto& s = m.step(truck.inputs(), kDt);
    peak_pred = std::max(peak_pred, std::abs(s.ltr_peak));
  }
  TestTruck settled = truck;
  settled.swa_rad += 2.0 * static_cast<double>(c.steering_trend_s);  // the short trend's reach
  settled.settle();
  EXPECT_LT(peak_pred, 1.1 * std::abs(settled.worst_ltr()));
  // AND a long ramp at 0.25 rad/s, 4 s, is carried on further (sustained_trend_max_s)
  TestTruck ramp;
  wa::RolloverMonitor<double> m2(c, test_vehicle());
  warm_up(ramp, m2);
  for (int k = 0; k < 400; ++k) {
    ramp.swa_rad += 0.25 * kDt;
    ramp.advance(kDt);
    m2.step(ramp.inputs(), kDt);
  }
  TestTruck far = ramp, near = ramp;
  far.swa_rad += 0.25 * static_cast<double>(c.sustained_trend_max_s);
  far.settle();
  near.swa_rad += 0.25 * static_cast<double>(c.steering_trend_s);
  near.settle();
  ASSERT_GT(std::abs(far.worst_ltr()), std::abs(near.worst_ltr()) + 0.12);
  EXPECT_GT(std::abs(m2.state().ltr_peak), std::abs(near.worst_ltr()) + 0.05);
  EXPECT_NEAR(std::abs(m2.state().ltr_peak), std::abs(far.worst_ltr()), 0.1 * std::abs(far.worst_ltr()));
}

TEST(RolloverMonitor, RoughRoadLoadTransferRaisesNoWarning) {
  // GIVEN a truck in a moderate steady turn (LTR about 0.35) on a rough road: the estimated LTR
  // carries the road's load transfer, +-0.55 at 1.5-6 Hz, so that its |LTR| passes the warning
  // and imminent thresholds (0.8, 0.9) many times a second
  const wa::RolloverConfig c;
  wa::RolloverMonitor<double> m(c, test_vehicle());
  TestTruck truck;
  warm_up_and_turn(truck, m, 0.7, 5.0);
  ASSERT_GT(std::abs(truck.worst_ltr()), 0.3);
  ASSERT_LT(std::abs(truck.worst_ltr()), 0.4);
  int over = 0, worst_level = 0;
  double max_err = 0.0, last_worst_in = 0.0;
  const double kPi = 3.14159265358979;
  for (int k = 0; k < 3000; ++k) {  // 30 s
    const double t = k * kDt;
    truck.advance(kDt);
    wa::RolloverInputs<double> in = truck.inputs();
    for (int i = 0; i < 3; ++i)
      in.axle_ltr[i] += 0.25 * std::sin(2 * kPi * 1.5 * t + i) + 0.2 * std::sin(2 * kPi * 3.7 * t + 2 * i) +
                        0.1 * std::sin(2 * kPi * 6.1 * t);
    over += std::abs(in.axle_ltr[2]) >= static_cast<double>(c.warning_ltr);
    last_worst_in = in.axle_ltr[0];
    for (int i = 1; i < 3; ++i)
      if (std::abs(in.axle_ltr[i]) > std::abs(last_worst_in)) last_worst_in = in.axle_ltr[i];
    const auto& s = m.step(in, kDt);
    if (k > 200) {
      worst_level = std::max<int>(worst_level, s.level);
      max_err = std::max(max_err, std::abs(s.ltr_predicted - truck.worst_ltr()));
    }
  }
  ASSERT_GT(over, 100);
  // WHEN the monitor runs THEN it raises no warning (an advisory at most) and its prediction
  // stays near the turn's LTR: the road's load transfer is not a roll towards lift-off
  EXPECT_LE(worst_level, 1);
  EXPECT_LT(max_err, 0.2);
  // AND the current LTR is published as estimated, not filtered (the last step's worst axle)
  EXPECT_NEAR(m.state().ltr_worst_now, last_worst_in, 1e-12);
}

TEST(RolloverMonitor, StepSteerPredictionLeadsTheCurrentLtr) {
  // GIVEN a truck going straight WHEN the driver turns the wheel quickly (1.2 rad in 0.2 s)
  // THEN while a_y and the roll still lag, the LTR predicted 0.5 s ahead is well ahead of the
  // current one and not below the truck's LTR 0.5 s later (the steering's trend may carry it
  // past); once the turn has settled it is the truck's LTR 0.5 s later
  const wa::RolloverConfig c;
  wa::RolloverMonitor<double> m(c, test_vehicle());
  TestTruck truck;
  warm_up(truck, m);
  std::vector<double> now, pred;
  for (int k = 0; k < 400; ++k) {
    if (k < 20) truck.swa_rad += 1.2 / 20.0;
    truck.advance(kDt);
    const auto& s = m.step(truck.inputs(), kDt);
    now.push_back(truck.worst_ltr());
    pred.push_back(s.ltr_predicted);
  }
  for (int k = 5; k < 40; ++k) {
    EXPECT_GT(pred[k], now[k] + 0.05) << "at " << k * kDt << " s";
    EXPECT_GT(pred[k], 0.9 * now[k + 50]) << "at " << k * kDt << " s";
  }
  for (int k = 150; k < 350; ++k) EXPECT_NEAR(pred[k], now[k + 50], 0.05 * std::abs(now[k + 50])) << "at " << k * kDt << " s";
}

TEST(RolloverMonitor, TheSemitrailersPredictionFollowsItsPathDelayBehindTheTractor) {
  // GIVEN a truck at 40 km/h whose semitrailer's a_y follows the tractor's 4.2 m behind (its
  // axle the most loaded by a_y), no semitrailer IMU, and two monitors: one told the delay (the
  // CG distance, as rollover_vehicle gives it), one not
  const wa::RolloverConfig c;
  wa::RolloverVehicle told = test_vehicle(), untold = test_vehicle();
  told.trailer_lag_distance_m = 4.2f;
  untold.trailer_lag_distance_m = 0.0f;
  wa::RolloverMonitor<double> m_told(c, told), m_untold(c, untold);
  TestTruck truck;
  truck.speed_mps = 11.1;
  truck.trailer_lag_m = 4.2;
  truck.settle();
  // One step of the truck and both monitors: the two predictions and the truth now.
  struct Sample {
    double told, untold, truth;
  };
  const auto step = [&] {
    truck.advance(kDt);
    const double told_ltr = m_told.step(truck.inputs(), kDt).ltr_predicted;
    const double untold_ltr = m_untold.step(truck.inputs(), kDt).ltr_predicted;
    return Sample{told_ltr, untold_ltr, truck.worst_ltr()};
  };
  // Both learn the truck's gains in six steady turns of 6 s each.
  for (double s : {1.0, -1.0, 2.0, -2.0, 1.5, -1.5, 0.0}) {
    truck.swa_rad = s;
    for (int k = 0; k < static_cast<int>(6.0 / kDt + 0.5); ++k) step();
  }
  // WHEN the driver changes lane, one 3 s sine of the steering wheel to about 2 m/s^2
  std::vector<Sample> run;
  for (int k = 0; k < 500; ++k) {
    const double t = k * kDt;
    truck.swa_rad = t < 3.0 ? 1.5 * std::sin(2.0 * 3.14159265358979 * t / 3.0) : 0.0;
    run.push_back(step());
  }
  // THEN the prediction 0.5 s ahead is nearer the truth 0.5 s later when the delay is known
  // (the untold one has the semitrailer catch up with the tractor's predicted a_y at once,
  // and its first swing's peak comes too early and too high), and it overshoots the swing's
  // peak less: its peak is nearer the true one
  double se_told = 0.0, se_untold = 0.0, peak_true = 0.0, peak_told = 0.0, peak_untold = 0.0;
  for (std::size_t k = 0; k + 50 < run.size(); ++k) {
    se_told += std::pow(run[k].told - run[k + 50].truth, 2);
    se_untold += std::pow(run[k].untold - run[k + 50].truth, 2);
    peak_true = std::max(peak_true, std::abs(run[k].truth));
    peak_told = std::max(peak_told, std::abs(run[k].told));
    peak_untold = std::max(peak_untold, std::abs(run[k].untold));
  }
  EXPECT_LT(se_told, 0.5 * se_untold);
  EXPECT_LT(peak_told, peak_untold);
  EXPECT_LT(std::abs(peak_told - peak_true), std::abs(peak_untold - peak_true));
}

TEST(GradedLatch, DitheringAroundAThresholdDoesNotChatterAndHoldsItsMinimum) {
  // GIVEN the default debounce, clear period, margins and hold
  const wa::RolloverConfig c;
  wa::GradedLatch latch;
  // WHEN the raw level dithers between 1 and 2, each for less than the rise debounce (a signal
  // around the warning threshold, inside the clear margin), for 10 s
  const int debounce_steps = static_cast<int>(static_cast<double>(c.rise_debounce_s) / kDt + 0.5);
  ASSERT_GE(debounce_steps, 2);
  const int half = debounce_steps / 2;
  int changes = 0, last = latch.level();
  for (int k = 0; k < 1000; ++k) {
    const int raw = (k / half) % 2 == 0 ? 2 : 1;
    latch.update(raw, 2, kDt, c);  // within the margin the warning is not clear
    if (latch.level() != last) ++changes;
    last = latch.level();
  }
  // THEN the level rose once (to the highest level that held for the whole debounce: 1) and
  // never fell
  EXPECT_EQ(changes, 1);
  EXPECT_EQ(latch.level(), 1);
  // AND a warning dithering in and out of its clear margin (sticky 2 or 1 every 50 ms, a tenth
  // of the clear period) once raised does not fall: the clear period is never complete
  for (int k = 0; k < 20; ++k) latch.update(2, 2, kDt, c);
  ASSERT_EQ(latch.level(), 2);
  changes = 0;
  last = latch.level();
  for (int k = 0; k < 1000; ++k) {
    latch.update(1, (k / 5) % 2 == 0 ? 2 : 1, kDt, c);
    if (latch.level() != last) ++changes;
    last = latch.level();
  }
  EXPECT_EQ(changes, 0);
  // AND a short pulse (a step below the rise debounce) raises nothing
  wa::GradedLatch quiet;
  for (int k = 0; k < debounce_steps - 1; ++k) quiet.update(3, 3, kDt, c);
  for (int k = 0; k < 100; ++k) quiet.update(0, 0, kDt, c);
  EXPECT_EQ(quiet.level(), 0);
  // AND a level raised by a 0.2 s event is held for the minimum hold time, then falls one
  // level at a time
  wa::GradedLatch held;
  double t = 0.0, fell_to_2 = -1.0, fell_to_0 = -1.0;
  double raised = -1.0;
  for (int k = 0; k < 20; ++k) {
    t += kDt;
    held.update(3, 3, kDt, c);
    if (held.level() == 3 && raised < 0.0) raised = t;
  }
  ASSERT_EQ(held.level(), 3);
  for (int k = 0; k < 1000; ++k) {
    t += kDt;
    held.update(0, 0, kDt, c);
    if (held.level() == 2 && fell_to_2 < 0.0) fell_to_2 = t;
    if (held.level() == 0 && fell_to_0 < 0.0) fell_to_0 = t;
    EXPECT_GE(held.level(), 0);
  }
  EXPECT_GE(fell_to_2 - raised, static_cast<double>(c.min_hold_s) - 0.02);
  EXPECT_GT(fell_to_0, fell_to_2 + 2.0 * static_cast<double>(c.min_hold_s) - 0.05);  // 3 -> 2 -> 1 -> 0, each held
}

TEST(GradedLatch, EachLevelRisesOnItsOwnDebounceNotAfterTheLevelBelow) {
  // GIVEN the default debounce
  const wa::RolloverConfig c;
  const double debounce = static_cast<double>(c.rise_debounce_s);
  ASSERT_GE(debounce, 3.0 * kDt);
  // WHEN an advisory's condition holds from 0 s and a warning's from 0.02 s on, without a break
  // (a J-turn: the predicted lift comes closer evaluation by evaluation)
  wa::GradedLatch latch;
  double advisory_s = -1.0, warning_s = -1.0;
  for (int k = 1; k <= 50; ++k) {
    const double t = k * kDt;
    const int raw = t <= 0.02 + 1e-9 ? 1 : 2;
    latch.update(raw, raw, kDt, c);
    if (latch.level() >= 1 && advisory_s < 0.0) advisory_s = t;
    if (latch.level() >= 2 && warning_s < 0.0) warning_s = t;
  }
  // THEN the advisory rises one debounce after its condition began, and the warning one
  // debounce after its own began: not a second debounce after the advisory was raised
  EXPECT_NEAR(advisory_s, debounce, 0.5 * kDt);
  EXPECT_NEAR(warning_s, 0.02 + debounce, 0.5 * kDt);
  // AND a break in the warning's condition starts its debounce again (the advisory's goes on)
  wa::GradedLatch broken;
  int highest = 0;
  for (int k = 1; k <= 50; ++k) {
    const int raw = (k % 4 == 0) ? 1 : 2;  // the warning's condition breaks every 40 ms
    highest = std::max(highest, broken.update(raw, raw, kDt, c));
  }
  EXPECT_EQ(highest, 1);
}

TEST(RolloverMonitor, RecommendedSpeedBringsThePredictedPeakToTheMargin) {
  // GIVEN a steady turn whose LTR is above the margin
  const wa::RolloverConfig c;
  wa::RolloverMonitor<double> m(c, test_vehicle());
  TestTruck truck;
  warm_up_and_turn(truck, m, 1.6, 10.0);
  const double radius_m = truck.speed_mps * truck.speed_mps / truck.ay;
  ASSERT_GT(std::abs(m.state().ltr_peak), static_cast<double>(c.rec_speed_margin) + 0.1);
  ASSERT_TRUE(m.state().recommended_speed_available);
  const double v_rec = m.state().recommended_speed_mps;
  EXPECT_LT(v_rec, truck.speed_mps);
  // WHEN the same path (the same radius) is driven at the recommended speed
  truck.speed_mps = v_rec;
  // (the steering that holds the radius at this speed: the truck's understeer)
  truck.swa_rad = truck.steering_ratio * (truck.wheelbase_m + truck.understeer_s2pm * v_rec * v_rec) / radius_m;
  hold(truck, m, 15.0);
  // THEN the predicted peak |LTR| is at the margin
  const double margin = static_cast<double>(c.rec_speed_margin);
  EXPECT_NEAR(std::abs(m.state().ltr_peak), margin, 0.03);
  EXPECT_NEAR(std::abs(truck.worst_ltr()), margin, 0.03);
  // AND going straight there is no recommended speed
  truck.swa_rad = 0.0;
  hold(truck, m, 5.0);
  EXPECT_FALSE(m.state().recommended_speed_available);
}

TEST(RolloverMonitor, InvalidLoadsAndStaleInputsAreNotAvailable) {
  const wa::RolloverConfig c;
  wa::RolloverMonitor<double> m(c, test_vehicle());
  TestTruck truck;
  warm_up_and_turn(truck, m, 2.0, 5.0);
  ASSERT_GE(m.state().level, 1);
  // WHEN the loads become invalid THEN the LTRs are not available, the level goes on from the
  // lateral acceleration and the learnt gains
  wa::RolloverInputs<double> in = truck.inputs();
  in.loads_valid = false;
  for (int k = 0; k < 100; ++k) m.step(in, kDt);
  EXPECT_FALSE(m.state().ltr_available);
  EXPECT_GE(m.state().level, 1);
  // WHEN VDC2 goes stale THEN nothing is available, and the warning is not held
  in.lateral_fresh = false;
  in.steering_fresh = false;
  m.step(in, kDt);
  EXPECT_EQ(m.state().level, -1);
  EXPECT_FALSE(m.state().ltr_available);
  EXPECT_FALSE(m.state().has_time_to_rollover);
  EXPECT_FALSE(m.state().recommended_speed_available);
  EXPECT_FALSE(m.state().baseline_available);
  // AND when it comes back straight, the old warning does not return
  truck.swa_rad = 0.0;
  truck.settle();
  for (int k = 0; k < 100; ++k) m.step(truck.inputs(), kDt);
  EXPECT_EQ(m.state().level, 0);
}

TEST(RolloverMonitor, NoNaNOutOfNaNOrInfiniteInputs) {
  const wa::RolloverConfig c;
  wa::RolloverMonitor<double> m(c, test_vehicle());
  TestTruck truck;
  warm_up(truck, m);
  const double bad[] = {kNaN, kInf, -kInf, 1e30};
  for (int field = 0; field < 7; ++field) {
    for (double b : bad) {
      wa::RolloverInputs<double> in = truck.inputs();
      switch (field) {
        case 0: in.axle_ltr[2] = b; break;
        case 1: in.lateral_accel_mps2 = b; break;
        case 2: in.yaw_rate_radps = b; break;
        case 3: in.steering_wheel_angle_rad = b; break;
        case 4: in.speed_mps = b; break;
        case 5: in.trailer_lateral_mps2 = b; in.trailer_lateral_fresh = true; break;
        default: in.cg_height_m = b; break;
      }
      for (int k = 0; k < 20; ++k) {
        const auto& s = m.step(in, k == 0 ? b : kDt);  // a bad dt too, once
        for (double v : {s.ltr_predicted, s.ltr_peak, s.ltr_worst_now, s.time_to_rollover_s, s.recommended_speed_mps,
                         s.baseline_threshold_mps2})
          ASSERT_TRUE(std::isfinite(v)) << "field " << field << " input " << b;
        ASSERT_GE(s.level, -1);
        ASSERT_LE(s.level, 3);
      }
      // and it recovers on good inputs (a level raised by garbage, e.g. an LTR of 1e30, falls
      // one level a second)
      for (int k = 0; k < 500; ++k) m.step(truck.inputs(), kDt);
      EXPECT_TRUE(std::isfinite(m.ltr_gain(2)));
      EXPECT_EQ(m.state().level, 0) << "field " << field << " input " << b;
    }
  }
}

TEST(RolloverMonitor, AnEvaluationDueOnABusyStepRunsAtTheNextOne) {
  // GIVEN the default 10 ms evaluation period, 1 ms steps, valid loads and a lateral
  // acceleration that rises all the time (so that every evaluation changes the prediction)
  const wa::RolloverConfig c;
  ASSERT_NEAR(c.evaluate_period_s, 0.01f, 1e-6f);
  const auto run = [&](auto busy, int& evaluations, int& on_busy, int& longest_gap) {
    wa::RolloverMonitor<double> m(c, test_vehicle());
    wa::RolloverInputs<double> in;
    in.loads_valid = true;
    in.lateral_fresh = true;
    double last_pred = kNaN;
    int last_eval = 0;
    evaluations = on_busy = longest_gap = 0;
    for (int k = 1; k <= 2000; ++k) {
      in.lateral_accel_mps2 = 0.001 * k;
      for (double& l : in.axle_ltr) l = 0.1 * in.lateral_accel_mps2;
      const bool b = busy(k);
      const double pred = m.step(in, 0.001, b).ltr_predicted;
      if (pred != last_pred && k > 1) {
        ++evaluations;
        if (b) ++on_busy;
        longest_gap = std::max(longest_gap, k - last_eval);
        last_eval = k;
      }
      if (k == 1) last_eval = 1;  // the first step evaluates at once (nothing was available)
      last_pred = pred;
    }
  };
  int evaluations = 0, on_busy = 0, gap = 0;
  // WHEN every 20th step is busy (a load burst every 20 ms) THEN no evaluation runs on a busy
  // step, one period apart as before (the one that fell on a busy step ran a step later)
  run([](int k) { return k % 20 == 1; }, evaluations, on_busy, gap);  // on the evaluations' phase
  EXPECT_EQ(on_busy, 0);
  EXPECT_GE(evaluations, 195);
  EXPECT_LE(gap, 11);
  // WHEN every step is busy THEN an evaluation still runs at least every second period
  run([](int) { return true; }, evaluations, on_busy, gap);
  EXPECT_GE(evaluations, 95);
  EXPECT_LE(gap, 20);
  // WHEN no step is busy THEN every 10 ms
  run([](int) { return false; }, evaluations, on_busy, gap);
  EXPECT_GE(evaluations, 198);
  EXPECT_LE(gap, 10);
}

TEST(RolloverMonitor, BaselineTriggersOnTheLoadScaledThreshold) {
  // GIVEN the semitrailer's CG at 2.0 m (design) or 2.5 m (a heavier payload) WHEN a_y rises
  // THEN the baseline triggers at a lower a_y with the higher CG, after its debounce
  const wa::RolloverConfig c;
  const auto trigger_ay = [&](double cg_m) {
    wa::RolloverMonitor<double> m(c, test_vehicle());
    wa::RolloverInputs<double> in;
    in.lateral_fresh = true;
    for (int k = 0; k < 1000; ++k) {
      in.lateral_accel_mps2 = 0.01 * k;  // 1 m/s^3
      in.cg_height_m = cg_m;
      if (m.step(in, kDt).baseline_triggered) return in.lateral_accel_mps2;
    }
    return kNaN;
  };
  const double low = trigger_ay(2.0), high = trigger_ay(2.5);
  // the threshold, plus the debounce's time at 1 m/s^3
  EXPECT_NEAR(low, 0.6 * 9.80665 * 2.0 / (2.0 * 2.0) + 1.0 * static_cast<double>(c.rise_debounce_s), 0.03);
  EXPECT_LT(high, low - 0.4);
  // AND a non-finite CG height gives the design's
  EXPECT_NEAR(trigger_ay(kNaN), low, 1e-9);
}

TEST(RolloverConfig, BadSettingsAreRefusedWithAReason) {
  wa::RolloverConfig c;
  EXPECT_EQ(wa::rollover_config_problem(c), nullptr);
  c.warning_ttr_s = 5.0f;  // above advisory
  ASSERT_NE(wa::rollover_config_problem(c), nullptr);
  EXPECT_NE(std::string(wa::rollover_config_problem(c)).find("ttr"), std::string::npos);
  wa::EcuConfig e = wa::default_ecu_config();
  e.rollover.horizon_step_s = 0.0f;
  EXPECT_NE(wa::config_problem(e), nullptr);
}

TEST(RolloverConfig, EverySettingIsReachedByItsNameAndNoNameTwice) {
  // GIVEN the settings table WHEN each field is set through it to a value of its own THEN each
  // lands in a field of its own (two names on one field would leave a value overwritten)
  wa::RolloverConfig c;
  float v = 1000.0f;
  for (const wa::RolloverSetting& s : wa::kRolloverSettings) c.*(s.field) = (v += 1.0f);
  v = 1000.0f;
  for (const wa::RolloverSetting& s : wa::kRolloverSettings) {
    EXPECT_EQ(c.*(s.field), (v += 1.0f)) << s.name;
    for (const wa::RolloverSetting& t : wa::kRolloverSettings) {
      if (&s != &t) {
        EXPECT_STRNE(s.name, t.name);
      }
    }
  }
  // AND the names are the fields': two that the thresholds' docs name
  const auto field = [](const std::string& name) -> float wa::RolloverConfig::* {
    const wa::RolloverSetting* s = wa::find_rollover_setting(name.data(), name.size());
    return s != nullptr ? s->field : nullptr;
  };
  EXPECT_EQ(field("baseline_margin"), &wa::RolloverConfig::baseline_margin);
  EXPECT_EQ(field("warning_ltr"), &wa::RolloverConfig::warning_ltr);
  // AND the look-up takes the whole name, not a prefix of it, nor one cut at a NUL of its own
  for (const wa::RolloverSetting& s : wa::kRolloverSettings) EXPECT_EQ(field(s.name), s.field) << s.name;
  EXPECT_EQ(field("warning_lt"), nullptr);
  EXPECT_EQ(field("warning_ltrx"), nullptr);
  EXPECT_EQ(field(""), nullptr);
  EXPECT_EQ(field(std::string("lift_ltr\0x", 10)), nullptr);
  EXPECT_EQ(wa::find_rollover_setting(nullptr, 0), nullptr);
}

TEST(RolloverConfig, AScenarioSetsTheMonitorByNameAndABadSettingSaysWhere) {
  namespace ws = wheelload::scenario;
  const auto config = [](const std::string& rollover) {
    const ws::Scenario s = ws::parse_scenario(R"({"name": "t", "rollover": )" + rollover + "}", "t.json", ".");
    return wh::ecu_config_for(s);
  };
  // GIVEN a scenario's rollover object WHEN the ECU's configuration is made THEN its settings are
  // the firmware's, the rest keep their defaults
  const wa::EcuConfig c = config(R"({"baseline_margin": 0.45, "warning_ltr": 0.75})");
  const wa::RolloverConfig defaults;
  EXPECT_FLOAT_EQ(c.rollover.baseline_margin, 0.45f);
  EXPECT_FLOAT_EQ(c.rollover.warning_ltr, 0.75f);
  EXPECT_FLOAT_EQ(c.rollover.advisory_ltr, defaults.advisory_ltr);
  // AND it survives the scenario's round trip through JSON
  const ws::Scenario s = ws::parse_scenario(R"({"name": "t", "rollover": {"lift_ltr": 0.85}})", "t.json", ".");
  const ws::Scenario back = ws::parse_scenario(ws::scenario_to_json(s), "back.json", ".");
  EXPECT_FLOAT_EQ(wh::ecu_config_for(back).rollover.lift_ltr, 0.85f);
  // AND an unknown name, a value the firmware refuses, or a non-number is an error that names
  // the scenario (its file, once loaded from one) and the field
  const auto message = [&](const std::string& rollover) {
    try {
      config(rollover);
    } catch (const ws::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string unknown = message(R"({"baseline_margn": 0.5})");
  EXPECT_NE(unknown.find("scenario 't': rollover.baseline_margn: not a setting"), std::string::npos) << unknown;
  const std::string refused = message(R"({"warning_ltr": 0.5})");  // below advisory_ltr 0.6
  EXPECT_NE(refused.find("scenario 't': rollover: the firmware cannot run with it: rollover: the ltr thresholds"),
            std::string::npos)
      << refused;
  const std::string text = message(R"({"warning_ltr": "high"})");
  EXPECT_NE(text.find("t.json: rollover.warning_ltr: expected a number"), std::string::npos) << text;
  EXPECT_NE(message(R"([0.5])").find("t.json: rollover: expected an object"), std::string::npos);
}

TEST(RolloverFrame, RoundTripsThroughTheCodecWithItsNotAvailableFields) {
  // GIVEN a monitor state with a time to rollover and one without, and the LTRs not available
  wa::RolloverState<double> s;
  s.ltr_available = true;
  s.ltr_predicted = 1.1234;
  s.ltr_worst_now = -0.4567;
  s.has_time_to_rollover = true;
  s.time_to_rollover_s = 1.26;
  s.level = 2;
  s.recommended_speed_available = true;
  s.recommended_speed_mps = 15.0;
  s.baseline_available = true;
  s.baseline_triggered = true;
  wp::Rollover<double> v;
  std::uint8_t data[8];
  wp::encode_view(v, data, wa::rollover_fields(s, v));
  wp::Rollover<double> back;
  const wp::FieldMask valid = wp::decode_view(data, back);
  EXPECT_TRUE(wp::all_valid(back, valid));
  EXPECT_NEAR(back.predicted_ltr, 1.1234, 1e-4);
  EXPECT_NEAR(back.worst_axle_ltr, -0.4567, 1e-4);
  EXPECT_NEAR(back.time_to_rollover_s, 1.26, 0.01);
  EXPECT_EQ(back.warning_level, 2.0);
  EXPECT_NEAR(back.recommended_speed_kmh, 54.0, 1.0 / 256.0);
  EXPECT_EQ(back.baseline_trigger, 1.0);
  EXPECT_EQ(data[7] >> 5, 0x7);  // bits 61-63 reserved: ones
  // AND a predicted LTR beyond the signal's range saturates (not the error code)
  s.ltr_predicted = 7.5;
  wp::encode_view(v, data, wa::rollover_fields(s, v));
  EXPECT_TRUE(wp::all_valid(back, wp::decode_view(data, back)));
  EXPECT_NEAR(back.predicted_ltr, 3.2255, 1e-4);
  // WHEN nothing is available THEN every field says so
  const wa::RolloverState<double> none;
  wp::encode_view(v, data, wa::rollover_fields(none, v));
  EXPECT_EQ(wp::decode_view(data, back), 0u);
}

// A VDC2 frame from the brake controller with this lateral acceleration, the rest zero.
static CanFrame vdc2_frame(double lateral_accel_mps2) {
  CanFrame f;
  f.id = wp::make_j1939_id(2, 0xF009, wp::kSaBrakes, wp::kGlobalAddress);
  f.extended = true;
  f.dlc = 8;
  wp::encode_view(wp::Vdc2<double>{0.0, 0.0, lateral_accel_mps2, 0.0}, f.data);
  return f;
}

// The next WL_ROLLOVER frame on `bus` (other frames are dropped), decoded: false when none is left.
static bool receive_rollover(MemoryCanBus::Node& bus, wp::Rollover<double>& v, wp::FieldMask& valid) {
  CanFrame f;
  while (bus.receive(f) == CanStatus::kOk) {
    if (wp::find_message(wp::pgn_of(f.id)) != wp::kMsgRollover) continue;
    valid = wp::decode_view(f.data, v);
    return true;
  }
  return false;
}

TEST(RolloverFrame, EcuAppSendsWlRolloverAtItsPeriod) {
  // GIVEN the application on the default profile with only VDC2 (2 s) WHEN it runs THEN
  // WL_ROLLOVER goes out every 50 ms, its level 0 and the LTRs not available (no loads); and
  // without VDC2 its level is not available
  MemoryCanBus hub(2, 4096);
  wa::EcuApp<float> app(wa::default_ecu_config(), wo::reference_vehicle(), hub.node(1));
  int frames = 0, level_na = 0, level0 = 0, ltr_na = 0;
  for (int k = 0; k < 2000; ++k) {
    const std::uint64_t t_us = static_cast<std::uint64_t>(k) * 1000u;
    hub.set_time_us(t_us);
    if (k < 1000 && k % 10 == 0) hub.node(0).send(vdc2_frame(0.5));
    app.tick(t_us);
    wp::Rollover<double> v;
    wp::FieldMask valid = 0;
    while (receive_rollover(hub.node(0), v, valid)) {
      ++frames;
      if (valid & wp::field_bit(&wp::Rollover<double>::warning_level)) {
        if (v.warning_level == 0.0) ++level0;
      } else {
        ++level_na;
      }
      if ((valid & wp::field_bit(&wp::Rollover<double>::predicted_ltr)) == 0) ++ltr_na;
    }
  }
  // 40 at the period, and one more at once when the level went to not available.
  EXPECT_EQ(frames, 41);
  EXPECT_EQ(ltr_na, 41);
  EXPECT_GE(level0, 19);        // the first second (VDC2 fresh)
  EXPECT_GE(level_na, 20);      // the second (VDC2 timed out after 50 ms)
  EXPECT_EQ(app.rollover().level, -1);
}

TEST(RolloverFrame, ALevelChangeGoesOutAtOnce) {
  // GIVEN the application on the default profile with VDC2 every 10 ms, its lateral
  // acceleration 0.5 m/s^2, 6 m/s^2 from 1 s to 2 s (above the baseline's threshold; the
  // warning level follows the learnt LTR model), 0.5 again (the level falls one at a time),
  // then VDC2 gone at 4 s
  // WHEN it runs THEN every change of the warning level or the baseline's trigger is on the bus
  // in the step it happens, not at the next 50 ms period, and the periodic frames go on
  MemoryCanBus hub(2, 4096);
  wa::EcuApp<float> app(wa::default_ecu_config(), wo::reference_vehicle(), hub.node(1));
  int changes = 0, changes_sent_at_once = 0, frames = 0;
  int sent_level = -2;
  bool sent_trigger = false;
  for (int k = 0; k < 5000; ++k) {
    const std::uint64_t t_us = static_cast<std::uint64_t>(k) * 1000u;
    hub.set_time_us(t_us);
    if (k < 4000 && k % 10 == 0) hub.node(0).send(vdc2_frame(k >= 1000 && k < 2000 ? 6.0 : 0.5));
    app.tick(t_us);
    int got_level = -2;
    bool got_trigger = false, got = false;
    wp::Rollover<double> v;
    wp::FieldMask valid = 0;
    while (receive_rollover(hub.node(0), v, valid)) {
      ++frames;
      got = true;
      got_level = (valid & wp::field_bit(&wp::Rollover<double>::warning_level)) ? static_cast<int>(v.warning_level) : -1;
      got_trigger = (valid & wp::field_bit(&wp::Rollover<double>::baseline_trigger)) && v.baseline_trigger == 1.0;
    }
    const int level = app.rollover().level;
    const bool trigger = app.rollover().baseline_triggered;
    if (sent_level != -2 && (level != sent_level || trigger != sent_trigger)) {
      ++changes;
      if (got && got_level == level && got_trigger == trigger) ++changes_sent_at_once;
    }
    if (got) {
      sent_level = got_level;
      sent_trigger = got_trigger;
    }
  }
  // The rise (level and trigger), the trigger's and the level's falls, not available at the end.
  EXPECT_GE(changes, 4);
  EXPECT_EQ(changes_sent_at_once, changes);
  EXPECT_GE(frames, 100);                // the periodic ones go on (5 s at 50 ms)
  EXPECT_LE(frames, 100 + changes + 1);  // and at most one more a change
}

TEST(RolloverFrame, TheHarnessReadsItIntoTheEstimate) {
  // GIVEN WL_ROLLOVER frames as the ECU sends them, one with every field and one with none
  const auto frame = [](const wa::RolloverState<double>& r) {
    wp::Rollover<double> v;
    CanFrame f;
    f.id = wp::make_j1939_id(3, 0xFF2A, wp::kSaWheelload, wp::kGlobalAddress);
    f.extended = true;
    f.dlc = 8;
    wp::encode_view(v, f.data, wa::rollover_fields(r, v));
    return f;
  };
  wa::RolloverState<double> s;
  s.ltr_available = true;
  s.ltr_predicted = 0.71;
  s.ltr_worst_now = 0.52;
  s.has_time_to_rollover = true;
  s.time_to_rollover_s = 2.2;
  s.level = 1;
  s.recommended_speed_available = true;
  s.recommended_speed_mps = 12.5;
  s.baseline_available = true;
  // WHEN the harness absorbs them THEN the estimate carries the values, and NaN / -1 for "not
  // available"
  wh::EcuReport report;
  EXPECT_EQ(wh::absorb_ecu_frame(frame(s), report), wp::kMsgRollover);
  wh::Estimate e = wh::estimate_from_report(report, true);
  EXPECT_NEAR(e.ltr_predicted, 0.71, 1e-4);
  EXPECT_NEAR(e.time_to_rollover_s, 2.2, 0.01);
  EXPECT_EQ(e.warning_level, 1);
  EXPECT_NEAR(e.recommended_speed_mps, 12.5, 0.01);
  EXPECT_EQ(e.baseline_triggered, 0);
  wh::absorb_ecu_frame(frame(wa::RolloverState<double>{}), report);
  e = wh::estimate_from_report(report, true);
  EXPECT_TRUE(std::isnan(e.ltr_predicted));
  EXPECT_TRUE(std::isnan(e.time_to_rollover_s));
  EXPECT_TRUE(std::isnan(e.recommended_speed_mps));
  EXPECT_EQ(e.warning_level, -1);
  EXPECT_EQ(e.baseline_triggered, -1);
}
