// The baselines and the chattering measure: what the comparison in docs/results.md rests on.
#include <cmath>
#include <memory>
#include <string>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "wheelload/baselines/baselines.hpp"
#include "wheelload/baselines/ekf.hpp"
#include "wheelload/harness/simulation.hpp"

namespace {

using namespace wheelload;
constexpr double kPi = 3.14159265358979323846;

scenario::Scenario short_scenario(double duration_s, const std::string& plant, bool noise) {
  scenario::Scenario s = scenario::builtin_scenario("default");
  s.duration_s = duration_s;
  s.plant = plant;
  s.sensors.noise_on = noise;
  s.manoeuvre.start_s = 0.5;
  s.metrics_start_s = 0.5;
  return s;
}

// An estimator whose q' is a prescribed signal: to check the chattering measure alone.
class SignalEstimator final : public harness::Estimator {
 public:
  std::string name() const override { return "signal"; }
  void start(const harness::SensorSample&) override {}
  harness::Estimate estimate(const harness::SensorSample& now) override {
    harness::Estimate e;
    e.qd[0] = kAmplitude * std::sin(2 * kPi * 250.0 * now.t_s);  // far above the 20 ms window
    e.qd[1] = kAmplitude * std::sin(2 * kPi * 1.0 * now.t_s);    // far below it
    return e;
  }
  void update(const harness::SensorSample&, double) override {}
  static constexpr double kAmplitude = 0.01;
};

TEST(Chattering, MeasuresTheHighFrequencyPartOfTheEstimatedRatesOnly) {
  // GIVEN estimated rates that are a 250 Hz sine and a 1 Hz sine of the same amplitude
  const auto s = short_scenario(2.0, "8dof", false);
  SignalEstimator est;
  // WHEN the harness scores them
  const auto r = harness::run(s, observer::reference_vehicle(), est);
  // THEN the fast one counts fully (RMS A / sqrt 2; the 21-sample mean of a 4-sample period
  // leaves A/21 at most) and the slow one hardly at all
  EXPECT_NEAR(r.summary.chattering_rms[0], SignalEstimator::kAmplitude / std::sqrt(2.0), 0.06 * SignalEstimator::kAmplitude);
  EXPECT_LT(r.summary.chattering_rms[1], 0.01 * SignalEstimator::kAmplitude);
  EXPECT_EQ(r.summary.chattering_rms[2], 0.0);
}

TEST(Chattering, PureSignChattersMoreThanTheBoundaryLayer) {
  // GIVEN the observer with either switch function on the same noisy run of its own model
  auto s = short_scenario(3.0, "8dof", true);
  const auto p = observer::reference_vehicle();
  auto sat = harness::make_observer_estimator(s, p);
  s.observer.switching = "sign";
  auto sign = harness::make_observer_estimator(s, p);
  // WHEN both run
  const auto a = harness::run(s, p, *sat).summary;
  const auto b = harness::run(s, p, *sign).summary;
  // THEN the sign's switching shows in the heave and roll rates (whose true high-frequency
  // content is small), at about h2 dt = omega^2 phi dt or more
  EXPECT_GT(b.chattering_rms[6], 1.5 * a.chattering_rms[6]);
  EXPECT_GT(b.chattering_rms[7], 1.5 * a.chattering_rms[7]);
}

TEST(DirectEstimator, IsTheHarnessBaselineEq5OnTheRawMeasurement) {
  // GIVEN the direct estimator WHEN it runs THEN its load errors are the harness's own
  // direct_load_rms_error_pct, figure for figure (both evaluate eq. 5 on the same y)
  const auto s = short_scenario(2.0, "10dof", true);
  const auto p = observer::reference_vehicle();
  auto est = baselines::make_direct_estimator(s, p);
  const auto m = harness::run(s, p, *est).summary;
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(m.wheel_load_rms_error_pct[i], m.direct_load_rms_error_pct[i], 1e-9) << i;
}

TEST(Ekf, OnItsOwnModelFiltersTheSensorNoiseAndBeatsEq5) {
  // GIVEN the EKF on the 8-dof plant with realistic noise (sigma 0.3 mm on every deflection)
  const auto s = short_scenario(3.0, "8dof", true);
  const auto p = observer::reference_vehicle();
  auto est = baselines::make_ekf_estimator(s, p);
  // WHEN it runs
  const auto m = harness::run(s, p, *est).summary;
  // THEN its deflection estimates are well inside the sensor's noise, it converges within the
  // 0.1 s target, and its loads beat the raw measurement's on every wheel
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(m.state_rms_error[i], 0.5 * s.sensors.deflection_m.sigma) << i;
    EXPECT_LT(m.wheel_load_rms_error_pct[i], 0.5 * m.direct_load_rms_error_pct[i]) << i;
  }
  ASSERT_TRUE(m.settling_time_s.has_value());
  EXPECT_LE(*m.settling_time_s, 0.1);
}

TEST(Ekf, CovarianceStaysSymmetricPositiveDefiniteAndTheStateSettlesAtRest) {
  // GIVEN the filter started 10 mm / 5 mrad off a vehicle at rest on a flat road
  using Ekf = baselines::ExtendedKalmanFilter;
  const Ekf::Model model(observer::reference_vehicle());
  Ekf::Vec8 r = Ekf::Vec8::Constant(9e-8);
  Ekf::Vec8 qa = Ekf::Vec8::Constant(0.08);
  Ekf ekf(model, qa, r);
  Ekf::Vec8 q0 = Ekf::Vec8::Constant(0.01);
  q0[7] = 0.005;
  Ekf::Vec16 p0 = Ekf::Vec16::Constant(0.01);
  ekf.reset(q0, Ekf::Vec8::Zero(), p0);
  const Ekf::Model::Inputs flat;
  // WHEN it runs 2 s on exact zero measurements
  for (int k = 0; k < 2000; ++k) {
    ASSERT_TRUE(ekf.correct(Ekf::Vec8::Zero()));
    ekf.predict(flat, 1e-3);
  }
  // THEN the state has settled at rest, P is symmetric positive definite, and its position
  // variances are below the measurement's (the filter adds information)
  EXPECT_LT(ekf.q().cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(ekf.qd().cwiseAbs().maxCoeff(), 1e-4);
  const Ekf::Mat16& P = ekf.covariance();
  EXPECT_LT((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-18);
  EXPECT_EQ(Eigen::LLT<Ekf::Mat16>(P).info(), Eigen::Success);
  for (int i = 0; i < 8; ++i) EXPECT_LT(P(i, i), r[i]) << i;
}

}  // namespace
