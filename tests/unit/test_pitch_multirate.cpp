// The pitch estimator with each sensor group at its own rate and each sample corrected at its
// own instant (observer/pitch_estimator.hpp, docs/model.md "Multi-rate, time-stamped
// corrections"). The plant is the estimator's own linear model (a second estimator, no
// nonlinear parts, never corrected) driven by a random road, its payload off the design's: the
// true measurements are what it predicts, plus each sensor's noise.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <iostream>
#include <random>
#include <string>

#include "wheelload/app/ecu_app.hpp"
#include "wheelload/app/ecu_config.hpp"
#include "wheelload/observer/pitch_estimator.hpp"

namespace wo = wheelload::observer;
namespace wa = wheelload::app;

namespace {

using Est = wo::PitchEstimator<double>;

struct Rates {
  int ride_height = 10, tractor_rate = 10, tractor_accel = 20, trailer_imu = 20;  // periods, ticks
};

wo::PitchEstimatorTuning tuning(const Rates& r, bool linear = false) {
  wo::PitchEstimatorTuning t;
  t.body_heave_psd = 1e-3;
  t.body_angle_psd = 1e-4;
  t.wheel_psd = 0.1;
  t.ride_height_period_ticks = static_cast<std::uint16_t>(r.ride_height);
  t.tractor_rate_period_ticks = static_cast<std::uint16_t>(r.tractor_rate);
  t.tractor_accel_period_ticks = static_cast<std::uint16_t>(r.tractor_accel);
  t.trailer_imu_period_ticks = static_cast<std::uint16_t>(r.trailer_imu);
  if (linear) {
    t.nonlinear_suspension = false;
    t.asymmetric_dampers = false;
  }
  return t;
}

/// How each group's samples reach the estimator in a run.
struct Delivery {
  int ride_height_age = 10;  ///< ticks between the sample's instant and its correction
  int imu_age = 5;
  /// The delay the estimator is told (-1: the true age, i.e. the sample's time stamp).
  int told_ride_height_delay = -1;
  int told_imu_delay = -1;
};

struct RunResult {
  double rms_error_pct = 0.0;   ///< load error RMS over the last half, % of static, worst wheel
  double worst_error_pct = 0.0; ///< largest error over the last half
  bool finite = true;
};

/// The truth (the linear model on a random road, 2 t more payload on the semitrailer) and an
/// estimator of the same model started at the design payload, for `ticks` ticks at 1 kHz.
RunResult run(const Rates& rates, const Delivery& d, int ticks = 6000, unsigned seed = 7) {
  const wo::VehicleParams vp = wo::reference_vehicle();
  Est truth(vp, {}, {}, tuning(rates, true));
  Est est(vp, {}, {}, tuning(rates, true));
  EXPECT_TRUE(est.design_ok());
  Est::PayloadVector w_true;
  w_true << -2000.0 * 9.81, 0.0, 1500.0;
  truth.reset_to_static(w_true);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  // The road: a sum of sines per wheel path (0.5 to 12 Hz at speed), delayed axle to axle.
  double amp[8], freq[8], phase[8];
  for (int k = 0; k < 8; ++k) {
    freq[k] = 0.5 + 1.5 * k + 0.3 * n(rng);
    amp[k] = 0.006 / (1.0 + 0.5 * k);
    phase[k] = 6.28 * std::uniform_real_distribution<double>(0, 1)(rng);
  }
  const auto road = [&](double t, int side, double& r, double& rate) {
    r = rate = 0.0;
    for (int k = 0; k < 8; ++k) {
      const double ph = 6.283 * freq[k] * t + phase[k] + side * 1.3 * k;
      r += amp[k] * std::sin(ph);
      rate += amp[k] * 6.283 * freq[k] * std::cos(ph);
    }
  };
  const double sig_rh = 3e-4, sig_g = 1.75e-3, sig_a = 0.02;
  std::deque<Est::Meas> truth_history;  // truth_history[k]: the true measurement k ticks ago
  const wo::StaticLoads st = wo::static_loads(vp);
  double sum2[6] = {}, worst = 0.0;
  long count = 0;
  RunResult out;
  Est::Meas w;
  for (int k = 0; k < ticks; ++k) {
    const double t = k * 1e-3;
    Est::Input u = Est::Input::Zero();
    for (int j = 0; j < wo::kAxleCount; ++j) {
      for (int side = 0; side < 2; ++side) road(t - 0.25 * j, side, u[2 * j + side], u[6 + 2 * j + side]);
    }
    u[12] = 1.5 * std::sin(6.283 * 0.3 * t);  // lane changes
    truth.predict(u);
    est.predict(u);
    Est::Meas y = truth.predicted_measurement();
    for (int i = 0; i < 6; ++i) y[i] += sig_rh * n(rng);
    y[6] += sig_g * n(rng);
    y[7] += sig_g * n(rng);
    y[8] += sig_a * n(rng);
    y[9] += sig_g * n(rng);
    y[10] += sig_g * n(rng);
    y[11] += sig_a * n(rng);
    truth_history.push_front(y);
    if (truth_history.size() > 40) truth_history.pop_back();
    // A group's sample measured at tick m (m a multiple of its period) is corrected at m + age.
    const auto deliver = [&](Est::Group g, int period, int age, int told) {
      const int m = k - age;
      if (m < 0 || m % period != 0 || age >= static_cast<int>(truth_history.size())) return;
      est.correct_at(g, truth_history[static_cast<std::size_t>(age)], told < 0 ? age : told, w);
    };
    deliver(Est::kRideHeights, rates.ride_height, d.ride_height_age, d.told_ride_height_delay);
    deliver(Est::kTractorRates, rates.tractor_rate, d.imu_age, d.told_imu_delay);
    deliver(Est::kTractorAccel, rates.tractor_accel, d.imu_age, d.told_imu_delay);
    deliver(Est::kTrailerImu, rates.trailer_imu, d.imu_age, d.told_imu_delay);
    const auto le = est.loads();
    const auto lt = truth.loads();
    if (!le.load_N.allFinite()) out.finite = false;
    if (k >= ticks / 2) {
      for (int i = 0; i < 6; ++i) {
        const double e = (le.load_N[i] - lt.load_N[i]) / st.wheel_N[i] * 100.0;
        sum2[i] += e * e;
        worst = std::max(worst, std::abs(e));
      }
      ++count;
    }
  }
  for (double s2 : sum2) out.rms_error_pct = std::max(out.rms_error_pct, std::sqrt(s2 / static_cast<double>(count)));
  out.worst_error_pct = worst;
  return out;
}

}  // namespace

TEST(PitchMultiRate, TheDesignCoversTheGroupsScheduleAndRefusesOneTooLong) {
  // GIVEN the default schedule (ride heights and ARI at 100 Hz, ACCS and the semitrailer IMU at
  // 50 Hz) THEN the design converges over a 20-tick hyperperiod
  const Est e(wo::reference_vehicle(), {}, {}, tuning(Rates{}));
  ASSERT_TRUE(e.design_ok());
  EXPECT_EQ(e.hyperperiod_ticks(), 20);
  // AND co-prime periods (100 Hz and 30.3 Hz: 10 and 33 ticks) give a 330-tick schedule
  Rates coprime;
  coprime.tractor_accel = 33;
  coprime.trailer_imu = 33;
  const Est c(wo::reference_vehicle(), {}, {}, tuning(coprime));
  ASSERT_TRUE(c.design_ok());
  EXPECT_EQ(c.hyperperiod_ticks(), 330);
  // AND periods whose least common multiple is beyond the bound (7, 11, 13, 17 ticks: 17017)
  // are refused, never designed half-way
  const Est r(wo::reference_vehicle(), {}, {}, tuning(Rates{7, 11, 13, 17}));
  EXPECT_FALSE(r.design_ok());
  EXPECT_EQ(r.hyperperiod_ticks(), 0);
  // AND the application's check names the fields
  wa::EcuConfig cfg = wa::default_ecu_config();
  cfg.ride_height_period_us = 7000;
  cfg.tractor_rate_period_us = 11000;
  cfg.tractor_accel_period_us = 13000;
  cfg.trailer_imu_period_us = 17000;
  cfg.imu_timeout_us = 100000;
  const char* why = wa::config_problem(cfg);
  ASSERT_NE(why, nullptr);
  EXPECT_NE(std::string(why).find("least common multiple"), std::string::npos) << why;
  cfg = wa::default_ecu_config();
  cfg.tractor_accel_period_us = 33333;  // 30 Hz exactly: not a whole number of 1 ms ticks
  why = wa::config_problem(cfg);
  ASSERT_NE(why, nullptr);
  EXPECT_NE(std::string(why).find("tractor_accel_period_us"), std::string::npos) << why;
}

TEST(PitchMultiRate, ASlowerRideHeightSensorCostsAccuracyButTheEstimateConvergesAndStaysBounded) {
  // GIVEN the ride heights at 100, 50 and 20 Hz and the IMU groups at other rates each
  double last = 0.0;
  for (int rh_period : {10, 20, 50}) {
    Rates r;
    r.ride_height = rh_period;
    r.tractor_rate = 20;   // 50 Hz
    r.tractor_accel = 40;  // 25 Hz
    r.trailer_imu = 25;    // 40 Hz
    const RunResult res = run(r, Delivery{});
    std::cout << "[ multirate ] ride heights every " << rh_period << " ms: worst wheel RMS " << res.rms_error_pct
              << " %, largest " << res.worst_error_pct << " %\n";
    // THEN the estimate converges from the wrong payload and stays within bounds
    EXPECT_TRUE(res.finite);
    EXPECT_LT(res.rms_error_pct, 2.0) << rh_period;
    EXPECT_LT(res.worst_error_pct, 8.0) << rh_period;
    // AND a slower sensor is not better than a faster one (up to the noise of one run)
    EXPECT_GE(res.rms_error_pct, 0.8 * last) << rh_period;
    last = res.rms_error_pct;
  }
}

TEST(PitchMultiRate, ALateSampleWithItsInstantIsAsGoodAsOnTimeAndWorseWithoutIt) {
  Rates r;
  // GIVEN every sample delivered on time (the nominal latencies)
  const RunResult on_time = run(r, Delivery{10, 5, -1, -1});
  // WHEN every sample comes 6 ticks later, the estimator told its true instant
  const RunResult late_stamped = run(r, Delivery{16, 11, -1, -1});
  // WHEN the same late samples are taken for on time (no time stamp: the nominal latency)
  const RunResult late_unstamped = run(r, Delivery{16, 11, 10, 5});
  std::cout << "[ multirate ] on time " << on_time.rms_error_pct << " %, late with instant " << late_stamped.rms_error_pct
            << " %, late taken for on time " << late_unstamped.rms_error_pct << " %\n";
  // THEN the stamped late samples give nearly the estimate on-time ones give
  EXPECT_LT(late_stamped.rms_error_pct, 1.25 * on_time.rms_error_pct);
  // AND taking them for on time is measurably worse
  EXPECT_GT(late_unstamped.rms_error_pct, 1.5 * late_stamped.rms_error_pct);
}

TEST(PitchMultiRate, ASampleOlderThanTheHistoryOrFromTheFutureIsNotUsed) {
  Est e(wo::reference_vehicle(), {}, {}, tuning(Rates{}));
  ASSERT_TRUE(e.design_ok());
  for (int k = 0; k < 100; ++k) e.predict(Est::Input::Zero());
  const Est::State before = e.state();
  Est::Meas y = Est::Meas::Constant(0.01), w;
  EXPECT_EQ(e.correct_at(Est::kRideHeights, y, Est::kMaxLatencyTicks + 1, w), Est::SampleUse::kTooOld);
  EXPECT_EQ(e.correct_at(Est::kTractorRates, y, -1, w), Est::SampleUse::kFuture);
  EXPECT_EQ(e.state(), before);
  // AND one inside the history is used
  EXPECT_EQ(e.correct_at(Est::kRideHeights, y, Est::kMaxLatencyTicks, w), Est::SampleUse::kCorrected);
  EXPECT_NE(e.state(), before);
}

TEST(PitchMultiRate, GroupsAtCoPrimeRatesWork) {
  // GIVEN the ride heights and ARI at 100 Hz, ACCS and the semitrailer IMU at 30.3 Hz (33 ticks)
  Rates r;
  r.tractor_accel = 33;
  r.trailer_imu = 33;
  const RunResult res = run(r, Delivery{});
  const RunResult ref = run(Rates{}, Delivery{});
  std::cout << "[ multirate ] co-prime 10/33 ticks: " << res.rms_error_pct << " % (default schedule " << ref.rms_error_pct
            << " %)\n";
  // THEN the estimate converges and stays near the default schedule's
  EXPECT_TRUE(res.finite);
  EXPECT_LT(res.rms_error_pct, 2.0);
  EXPECT_LT(res.rms_error_pct, 1.5 * ref.rms_error_pct);
}

namespace {

// Two estimators of the same design driven alike, then given the same samples in the same
// order: one corrects each at once (correct_at), the other defers them (defer_correction_at)
// and settles once, as EcuApp does with a step's samples.
template <typename S>
struct DeferredPair {
  using E = wo::PitchEstimator<S>;
  E now, deferred;
  explicit DeferredPair(const wo::PitchEstimatorTuning& t)
      : now(wo::reference_vehicle(), {}, {}, t), deferred(wo::reference_vehicle(), {}, {}, t) {
    std::mt19937 rng(3);
    std::normal_distribution<double> n(0.0, 1.0);
    for (int k = 0; k < 200; ++k) {
      typename E::Input u = E::Input::Zero();
      for (int i = 0; i < 6; ++i) u[i] = S(0.004 * std::sin(0.05 * k + i) + 0.001 * n(rng));
      now.predict(u);
      deferred.predict(u);
    }
  }
  static typename E::Meas sample(unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    typename E::Meas y;
    for (int i = 0; i < 6; ++i) y[i] = S(0.002 * n(rng));
    for (int i = 6; i < 12; ++i) y[i] = S(0.02 * n(rng));
    return y;
  }
  // Each (group, delay) in turn; the whitened innovations must agree too.
  void both(typename E::Group g, int delay, unsigned seed) {
    const typename E::Meas y = sample(seed);
    typename E::Meas w_now = E::Meas::Zero(), w_deferred = E::Meas::Zero();
    const auto a = now.correct_at(g, y, delay, w_now);
    const auto b = deferred.defer_correction_at(g, y, delay, w_deferred);
    EXPECT_EQ(a, b);
    EXPECT_TRUE(w_now.isApprox(w_deferred, S(1e-4)) || (w_now - w_deferred).norm() < S(1e-5)) << "group " << int(g) << " delay " << delay;
  }
};

template <typename S>
void expect_same_after_settle(DeferredPair<S>& p, double rel) {
  using E = wo::PitchEstimator<S>;
  p.deferred.settle();
  const typename E::State a = p.now.state(), b = p.deferred.state();
  EXPECT_LE(double((a - b).norm()), rel * double(a.norm()));
  EXPECT_LE(double((p.now.predicted_measurement() - p.deferred.predicted_measurement()).norm()),
            rel * double(p.now.predicted_measurement().norm()) + 1e-12);
  // AND the stored predictions the next samples compare with agree (a sample at each age)
  for (int d = 0; d <= E::kMaxLatencyTicks; ++d) {
    typename E::Meas y = E::Meas::Zero(), w1, w2;
    E n1 = p.now, n2 = p.deferred;
    n1.correct_at(E::kRideHeights, y, d, w1);
    n2.correct_at(E::kRideHeights, y, d, w2);
    EXPECT_LE(double((n1.state() - n2.state()).norm()), rel * double(n1.state().norm()) + 1e-12) << "age " << d;
  }
}

}  // namespace

TEST(PitchMultiRate, DeferredCorrectionsSettledTogetherEqualThemOneByOne) {
  // GIVEN a step's samples at several instants, oldest first, younger first, two at one instant
  DeferredPair<double> p(tuning(Rates{}));
  ASSERT_TRUE(p.now.design_ok());
  p.both(DeferredPair<double>::E::kRideHeights, 10, 1);
  p.both(DeferredPair<double>::E::kTractorRates, 5, 2);
  p.both(DeferredPair<double>::E::kTractorAccel, 5, 3);
  p.both(DeferredPair<double>::E::kTrailerImu, 7, 4);   // older than the walk's position
  p.both(DeferredPair<double>::E::kRideHeights, 0, 5);  // the present
  p.both(DeferredPair<double>::E::kTractorRates, 16, 6);  // the oldest the history keeps
  // THEN, settled, the state and every stored prediction are those of correcting one by one
  expect_same_after_settle(p, 1e-9);
}

TEST(PitchMultiRate, DeferredCorrectionsInFloatAgreeToFloatRounding) {
  DeferredPair<float> p(tuning(Rates{}));
  ASSERT_TRUE(p.now.design_ok());
  p.both(DeferredPair<float>::E::kRideHeights, 10, 1);
  p.both(DeferredPair<float>::E::kTractorImu, 5, 2);
  p.both(DeferredPair<float>::E::kTrailerImu, 5, 3);
  expect_same_after_settle(p, 1e-4);
}

TEST(PitchMultiRate, APendingCorrectionIsInThePayloadAtOnceAndInTheStateAfterSettling) {
  // GIVEN a deferred ride-height sample
  DeferredPair<double> p(tuning(Rates{}));
  using E = DeferredPair<double>::E;
  const E::State before = p.deferred.state();
  E::Meas w;
  ASSERT_EQ(p.deferred.defer_correction_at(E::kRideHeights, E::Meas::Constant(0.003), 10, w), E::SampleUse::kCorrected);
  ASSERT_EQ(p.now.correct_at(E::kRideHeights, E::Meas::Constant(0.003), 10, w), E::SampleUse::kCorrected);
  // THEN the payload forces (a caller weighs with them between samples) already hold it
  EXPECT_LE((p.deferred.payload_forces() - p.now.payload_forces()).norm(), 1e-9 * p.now.payload_forces().norm() + 1e-9);
  // AND the state takes it at settle(), or at the next predict()
  EXPECT_EQ(p.deferred.state(), before);
  E copy = p.deferred;
  copy.predict(E::Input::Zero());
  p.now.predict(E::Input::Zero());
  EXPECT_LE((copy.state() - p.now.state()).norm(), 1e-9 * p.now.state().norm());
}
