// Behaviour of the sliding-mode observer: finite-time reaching of the sliding surface (the
// seed's section 3.2), the linear decay rate the tuning rule promises inside the boundary layer,
// float/double agreement, no heap in step(), and rejection of non-finite inputs.
//
// The assertions on heap use need Eigen's runtime check, which is an assert: keep it on here.
#undef NDEBUG
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#include <Eigen/Core>

#include "wheelload/observer/load_estimator.hpp"
#include "wheelload/observer/sliding_mode_observer.hpp"
#include "wheelload/plant/plant.hpp"

namespace wo = wheelload::observer;
using Model8 = wo::VehicleModel<double, 1>;
using Vec8 = Model8::Vector;

// Counts global operator new calls, so a test can show that step() makes none.
static long g_new_calls = 0;
void* operator new(std::size_t n) {
  ++g_new_calls;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

const wo::VehicleParams kParams = wo::reference_vehicle();
constexpr double kPi = 3.14159265358979323846;

// Road of the test: each wheel sees a 1.5 Hz + 9 Hz sine (body and wheel-hop bands), the
// trailing axles delayed, so every mode of the model moves.
wo::ModelInputs<double> road_at(double t) {
  wo::ModelInputs<double> in;
  for (int i = 0; i < wo::kWheelCount; ++i) {
    const double d = 0.25 * wo::axle_of(i) + (i % 2) * 0.05;
    in.road_m[i] = 0.01 * std::sin(2 * kPi * 1.5 * (t - d)) + 0.002 * std::sin(2 * kPi * 9.0 * (t - d));
    in.road_rate_mps[i] = 0.01 * 2 * kPi * 1.5 * std::cos(2 * kPi * 1.5 * (t - d)) +
                          0.002 * 2 * kPi * 9.0 * std::cos(2 * kPi * 9.0 * (t - d));
  }
  in.lateral_accel_mps2 = 0.5 * std::sin(2 * kPi * 0.3 * t);
  return in;
}

Vec8 noise_band() {
  Vec8 b;
  b << 9e-4, 9e-4, 9e-4, 9e-4, 9e-4, 9e-4, 1.5e-3, 9e-4;
  return b;
}

// Runs the exact 8-dof plant (RK4 at 10 kHz) with the observer at 1 kHz and calls
// check(t, truth q, truth q', observer) after each observer step.
template <class Obs, class Check>
void run_exact(Obs& obs, double seconds, const Vec8& x1_offset, Check&& check) {
  auto plant = wheelload::plant::make_plant(wheelload::plant::PlantKind::kEightDof, kParams);
  const double dt = 1e-3;
  auto truth = plant->outputs(road_at(0.0));
  using S = typename Obs::S;
  obs.reset((truth.measured_q + x1_offset).template cast<S>(), truth.measured_qd.template cast<S>());
  for (int k = 0; k < static_cast<int>(seconds / dt); ++k) {
    const double t = k * dt;
    const auto in = road_at(t);
    wo::ModelInputs<S> ins;
    ins.road_m = in.road_m.cast<S>();
    ins.road_rate_mps = in.road_rate_mps.cast<S>();
    ins.lateral_accel_mps2 = static_cast<S>(in.lateral_accel_mps2);
    ASSERT_EQ(obs.step(truth.measured_q.template cast<S>(), ins, static_cast<S>(dt)), wo::StepStatus::kOk);
    for (int sub = 0; sub < 10; ++sub) plant->advance(t + sub * 1e-4, 1e-4, road_at);
    truth = plant->outputs(road_at(t + dt));
    check(t + dt, truth.measured_q, truth.measured_qd, obs);
  }
}

}  // namespace

TEST(SlidingModeObserver, PureSignReachesTheSlidingSurfaceInFiniteTimeThenVelocityErrorDecays) {
  // GIVEN the seed's pure-sign observer on its own model, started 10 mm (and 5 mrad) off with
  // exact velocities, and gains meeting the reaching condition h1_i > |x~2_i|
  const Model8 model(kParams);
  auto gains = wo::tune_gains<double, 8>(noise_band(), 2 * kPi * 15.0, 1.0, wo::SwitchFunction::kSign);
  wo::SlidingModeObserver<Model8> obs(model, gains);
  Vec8 offset = Vec8::Constant(0.010);
  offset[7] = 0.005;
  // The seed's bound: V1_i' = x~1_i (x~2_i - h1_i sign(x~1_i)). x~2 starts at zero and the
  // H2 term drives it with the sign that speeds the reaching up, so x~1_i reaches zero before
  // |x~1_i(0)| / h1_i.
  double t_bound = 0.0;
  for (int i = 0; i < 8; ++i) t_bound = std::max(t_bound, std::abs(offset[i]) / gains.h1[i]);
  double t_reached = -1.0, peak_rate_err = 0.0, late_rate_err = 0.0;
  int late_n = 0;
  // WHEN it runs for 3 s
  run_exact(obs, 3.0, offset, [&](double t, const Vec8& q, const Vec8& qd, const auto& o) {
    const Vec8 e1 = q - o.x1();
    // On the discrete sliding surface x~1 stays within one switching step h1 dt (plus the
    // plant's motion over the step).
    const bool on_surface = (e1.cwiseAbs().array() <= 2.5 * gains.h1.array() * 1e-3).all();
    if (t_reached < 0 && on_surface) t_reached = t;
    const double rate_err = (qd - o.x2()).cwiseQuotient(gains.h1).cwiseAbs().maxCoeff();
    peak_rate_err = std::max(peak_rate_err, rate_err);
    if (t > 2.0) {
      late_rate_err += rate_err;
      ++late_n;
    }
  });
  // THEN the surface is reached in finite time within the seed's bound (one step of slack for
  // the sampling)
  ASSERT_GT(t_reached, 0.0) << "never reached the sliding surface";
  EXPECT_LE(t_reached, t_bound + 2e-3);
  // AND afterwards the velocity error decays: late in the run it is a small fraction of its peak
  EXPECT_LT(late_rate_err / late_n, 0.2 * peak_rate_err);
}

TEST(SlidingModeObserver, BoundaryLayerErrorDecaysAtTheTunedBandwidth) {
  // GIVEN the boundary-layer observer tuned for omega = 2 pi 15 rad/s, zeta = 1, on its exact
  // model, started inside its layer (half of phi off) with exact velocities
  const Model8 model(kParams);
  const double omega = 2 * kPi * 15.0;
  const auto gains = wo::tune_gains<double, 8>(noise_band(), omega, 1.0, wo::SwitchFunction::kSaturation);
  wo::SlidingModeObserver<Model8> obs(model, gains);
  const Vec8 offset = 0.5 * noise_band();
  std::vector<double> t_s, err;
  run_exact(obs, 0.2, offset, [&](double t, const Vec8& q, const Vec8&, const auto& o) {
    t_s.push_back(t);
    err.push_back((o.x1()[0] - q[0]) / offset[0]);
  });
  // THEN the error follows the linear analysis of the layer, e'' + 2 omega e' + omega^2 e = 0
  // with e(0) = e0 and e'(0) = -(h1/phi) e0 = -2 omega e0 (the injection acts at once, the
  // velocity error starts at zero): e(t) = e0 (1 - omega t) exp(-omega t). The tolerance covers
  // the Euler discretisation (omega dt = 0.09).
  const auto err_at = [&](double t) {
    for (std::size_t k = 0; k < t_s.size(); ++k)
      if (t_s[k] >= t - 1e-12) return err[k];
    return err.back();
  };
  for (double wt : {0.5, 1.0, 2.0, 3.0, 6.0}) {
    const double t = std::round(wt / omega / 1e-3) * 1e-3;  // on the observer's grid
    EXPECT_NEAR(err_at(t), (1.0 - omega * t) * std::exp(-omega * t), 0.06) << "at omega t = " << omega * t;
  }
}

TEST(SlidingModeObserver, FloatAndDoubleObserversAgree) {
  // GIVEN the same measurements fed to a float and a double observer
  const Model8 md(kParams);
  const wo::VehicleModel<float, 1> mf(kParams);
  const auto gd = wo::tune_gains<double, 8>(noise_band(), 2 * kPi * 15.0, 1.0, wo::SwitchFunction::kSaturation);
  wo::ObserverGains<float, 8> gf{gd.h1.cast<float>(), gd.h2.cast<float>(), gd.boundary_layer.cast<float>(), gd.switching};
  wo::SlidingModeObserver<Model8> od(md, gd);
  wo::SlidingModeObserver<wo::VehicleModel<float, 1>> of(mf, gf);
  auto plant = wheelload::plant::make_plant(wheelload::plant::PlantKind::kEightDof, kParams);
  od.reset(Vec8::Constant(0.01), Vec8::Zero());
  of.reset(Eigen::Matrix<float, 8, 1>::Constant(0.01f), Eigen::Matrix<float, 8, 1>::Zero());
  double worst_pct = 0.0;
  // WHEN both run for 5 s
  for (int k = 0; k < 5000; ++k) {
    const double t = k * 1e-3;
    const auto in = road_at(t);
    const auto y = plant->outputs(in).measured_q;
    wo::ModelInputs<float> inf{in.road_m.cast<float>(), in.road_rate_mps.cast<float>(), static_cast<float>(in.lateral_accel_mps2)};
    if (k > 500) {
      const auto ld = wo::estimate_loads(md, od.x1(), od.x2(), in);
      const auto lf = wo::estimate_loads(mf, of.x1(), of.x2(), inf);
      for (int i = 0; i < 6; ++i) {
        worst_pct = std::max(worst_pct, 100.0 * std::abs(double(lf.load_N[i]) - ld.load_N[i]) / md.static_load_N(i));
      }
    }
    od.step(y, in, 1e-3);
    of.step(y.cast<float>(), inf, 1e-3f);
    for (int sub = 0; sub < 10; ++sub) plant->advance(t + sub * 1e-4, 1e-4, road_at);
  }
  // THEN the loads differ by less than 0.1 % of each wheel's static load (issue 5's budget)
  EXPECT_LT(worst_pct, 0.1);
  RecordProperty("float_vs_double_worst_pct", std::to_string(worst_pct));
}

TEST(SlidingModeObserver, StepMakesNoHeapAllocation) {
  // GIVEN an observer, Eigen's runtime allocation check armed and the global new counter
  const Model8 model(kParams);
  wo::SlidingModeObserver<Model8> obs(
      model, wo::tune_gains<double, 8>(noise_band(), 2 * kPi * 15.0, 1.0, wo::SwitchFunction::kSaturation));
  const auto in = road_at(0.3);
  const long before = g_new_calls;
  Eigen::internal::set_is_malloc_allowed(false);
  // WHEN it steps and estimates loads
  for (int k = 0; k < 100; ++k) {
    obs.step(Vec8::Constant(0.001 * k), in, 1e-3);
    (void)wo::estimate_loads(model, obs.x1(), obs.x2(), in);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  // THEN nothing was allocated
  EXPECT_EQ(g_new_calls, before);
}

TEST(SlidingModeObserverDeathTest, TheHeapCheckDoesFire) {
  // The no-heap test above is only meaningful if Eigen's check is live in this build.
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::MatrixXd m(20, 20);
        m.setZero();
      },
      "");
}

TEST(SlidingModeObserver, NonFiniteInputIsRejectedAndTheStateKept) {
  // GIVEN a running observer
  const Model8 model(kParams);
  wo::SlidingModeObserver<Model8> obs(
      model, wo::tune_gains<double, 8>(noise_band(), 2 * kPi * 15.0, 1.0, wo::SwitchFunction::kSaturation));
  const auto in = road_at(0.1);
  ASSERT_EQ(obs.step(Vec8::Zero(), in, 1e-3), wo::StepStatus::kOk);
  const Vec8 x1 = obs.x1(), x2 = obs.x2();
  // WHEN a measurement, an input or the time step is NaN / infinite / zero
  Vec8 bad = Vec8::Zero();
  bad[3] = std::nan("");
  auto bad_in = in;
  bad_in.lateral_accel_mps2 = std::numeric_limits<decltype(bad_in.lateral_accel_mps2)>::infinity();
  // THEN each step is rejected and the state is untouched, and a good step works again
  EXPECT_EQ(obs.step(bad, in, 1e-3), wo::StepStatus::kRejectedInput);
  EXPECT_EQ(obs.step(Vec8::Zero(), bad_in, 1e-3), wo::StepStatus::kRejectedInput);
  EXPECT_EQ(obs.step(Vec8::Zero(), in, 0.0), wo::StepStatus::kRejectedInput);
  EXPECT_EQ(obs.x1(), x1);
  EXPECT_EQ(obs.x2(), x2);
  EXPECT_EQ(obs.step(Vec8::Zero(), in, 1e-3), wo::StepStatus::kOk);
  EXPECT_TRUE(obs.x1().allFinite());
}
