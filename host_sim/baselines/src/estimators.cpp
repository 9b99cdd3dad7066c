// The baseline estimators behind harness::Estimator (baselines.hpp).
#include <algorithm>
#include <cmath>

#include "wheelload/baselines/baselines.hpp"
#include "wheelload/baselines/ekf.hpp"
#include "wheelload/observer/load_estimator.hpp"

namespace wheelload::baselines {
namespace {

using Model = observer::VehicleModel<double, 1>;
using harness::Estimate;
using harness::SensorSample;
using harness::Vec8;
constexpr double kTwoPi = 6.283185307179586;

Model::Inputs model_inputs(const SensorSample& now) {
  Model::Inputs in;
  in.road_m = now.road_m;
  in.road_rate_mps = now.road_rate_mps;
  in.lateral_accel_mps2 = now.lateral_accel_mps2;
  return in;
}

// The datasheet's noise of each measured coordinate, including quantisation (a uniform error
// of one quantum has the variance quantum^2 / 12).
Vec8 measurement_variance(const scenario::SensorSpec& sensors) {
  const auto var = [](const scenario::ChannelNoise& c) { return c.sigma * c.sigma + c.quantum * c.quantum / 12.0; };
  Vec8 r;
  for (int i = 0; i < observer::kWheelCount; ++i) r[i] = var(sensors.deflection_m);
  r[6] = var(sensors.heave_m);
  r[7] = var(sensors.roll_rad);
  return r;
}

class EkfEstimator final : public harness::Estimator {
 public:
  EkfEstimator(const scenario::Scenario& s, const observer::VehicleParams& p, const EkfTuning& t)
      : model_(p), ekf_(model_, accel_sigma(s, t), measurement_variance(s.sensors)), spec_(s.observer), tuning_(t),
        meas_var_(measurement_variance(s.sensors)) {}

  std::string name() const override { return "ekf-8dof"; }

  void start(const SensorSample& first) override {
    Vec8 q = first.y;
    for (int i = 0; i < observer::kWheelCount; ++i) q[i] += spec_.initial_deflection_error_m;
    q[6] += spec_.initial_heave_error_m;
    q[7] += spec_.initial_roll_error_rad;
    ExtendedKalmanFilter::Vec16 p0;
    for (int i = 0; i < 8; ++i) {
      const double initial = i < observer::kWheelCount ? spec_.initial_deflection_error_m
                             : i == 6                  ? spec_.initial_heave_error_m
                                                       : spec_.initial_roll_error_rad;
      p0[i] = std::max(std::abs(initial), std::sqrt(meas_var_[i]));
      p0[8 + i] = i == 7 ? tuning_.initial_roll_rate_sigma_radps : tuning_.initial_rate_sigma_mps;
    }
    ekf_.reset(q, Vec8::Zero(), p0);
  }

  Estimate estimate(const SensorSample& now) override {
    Estimate e;
    e.q = ekf_.q();
    e.qd = ekf_.qd();
    e.loads = observer::estimate_loads(model_, ekf_.q(), ekf_.qd(), model_inputs(now));
    return e;
  }

  // Correct with this sample, then predict to the next instant: the same one-period latency
  // as the observer, whose step uses y - x1^ and then advances.
  void update(const SensorSample& now, double dt_s) override {
    ekf_.correct(now.y);
    ekf_.predict(model_inputs(now), dt_s);
  }

 private:
  static Vec8 accel_sigma(const scenario::Scenario& s, const EkfTuning& t) {
    const double w = kTwoPi * t.process_bandwidth_hz;
    return (w * w) * measurement_variance(s.sensors).cwiseSqrt();
  }

  Model model_;
  ExtendedKalmanFilter ekf_;
  scenario::ObserverSpec spec_;
  EkfTuning tuning_;
  Vec8 meas_var_;
};

class DirectEstimator final : public harness::Estimator {
 public:
  explicit DirectEstimator(const observer::VehicleParams& p) : model_(p) {}
  std::string name() const override { return "direct-eq5"; }
  void start(const SensorSample&) override {}

  // Eq. 5 needs no state: the loads of this instant come from this instant's measurement, as
  // the harness's own direct_load_rms_error_pct computes them (which this must reproduce).
  Estimate estimate(const SensorSample& now) override {
    Estimate e;
    e.q = now.y;
    e.qd = have_previous_ ? ((now.y - previous_y_) / dt_s_).eval() : Vec8::Zero().eval();
    Model::Inputs in;
    in.road_m = now.road_m;  // no velocity, no road rate: the seed's eq. 5 has no damping term
    e.loads = observer::estimate_loads(model_, now.y, Vec8::Zero().eval(), in);
    return e;
  }
  void update(const SensorSample& now, double dt_s) override {
    previous_y_ = now.y;
    dt_s_ = dt_s;
    have_previous_ = true;
  }

 private:
  Model model_;
  Vec8 previous_y_ = Vec8::Zero();
  double dt_s_ = 1e-3;
  bool have_previous_ = false;
};

}  // namespace

EkfTuning default_ekf_tuning() { return EkfTuning{}; }

std::unique_ptr<harness::Estimator> make_ekf_estimator(const scenario::Scenario& s, const observer::VehicleParams& p,
                                                       const EkfTuning& tuning) {
  return std::make_unique<EkfEstimator>(s, p, tuning);
}

std::unique_ptr<harness::Estimator> make_direct_estimator(const scenario::Scenario&, const observer::VehicleParams& p) {
  return std::make_unique<DirectEstimator>(p);
}

}  // namespace wheelload::baselines
