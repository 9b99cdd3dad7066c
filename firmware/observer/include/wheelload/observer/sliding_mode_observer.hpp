#pragma once
/// The sliding-mode observer of the seed, eq. (10), on x = (x1, x2) = (q, q'):
///
///   x1^' = x2^ + H1 sw(x~1)
///   x2^' = M(x1^)^-1 (Fg - C(x1^, x2^) x2^ - K(x1^)) + H2 sw(x~1),   x~1 = y - x1^,
///
/// with diagonal H1, H2 and sw either the seed's pure sign or a boundary-layer saturation
/// sat(x~1 / phi). Discretised with semi-implicit (symplectic) Euler at the caller's time step;
/// docs/model.md ("Discrete observer") explains the choice and its effect on chattering.
///
/// Contract: fixed-size storage only; step() never allocates, never throws, never returns
/// a non-finite state. Time is an argument: the observer has no clock.
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "wheelload/observer/vehicle_model.hpp"

namespace wheelload::observer {

enum class SwitchFunction : std::uint8_t {
  kSign,        ///< the seed's sign(x~1): finite-time reaching, chattering of size H1 dt
  kSaturation,  ///< sat(x~1 / phi): linear inside the boundary layer |x~1| < phi, no chattering
};

enum class StepStatus : std::uint8_t {
  kOk,
  kRejectedInput,  ///< y, an input or dt was not finite (or dt <= 0): state left untouched
  kReset,          ///< the state became non-finite (should not happen): restarted from y, x2 = 0
};

/// Observer gains. Units per coordinate: H1 in (unit of q_i)/s, H2 in (unit of q_i)/s^2,
/// boundary_layer in the unit of q_i (m or rad).
template <typename S, int N>
struct ObserverGains {
  Eigen::Matrix<S, N, 1> h1;
  Eigen::Matrix<S, N, 1> h2;
  Eigen::Matrix<S, N, 1> boundary_layer;
  SwitchFunction switching = SwitchFunction::kSaturation;
};

/// The project's tuning rule (docs/model.md, "Gains"). Inside the boundary layer the output
/// error obeys e'' + (h1/phi) e' + (h2/phi) e = (model mismatch), so choosing a bandwidth
/// omega and a damping ratio zeta gives h1 = 2 zeta omega phi and h2 = omega^2 phi. phi is the
/// sensor's noise band (3 sigma, at least its quantisation step), so that noise stays inside the
/// layer. The seed's conditions then read: reaching needs |x~2_i| < h1_i, and the layer holds
/// while the unmodelled acceleration stays below h2_i.
template <typename S, int N>
ObserverGains<S, N> tune_gains(const Eigen::Matrix<S, N, 1>& noise_band, S bandwidth_radps, S damping_ratio,
                               SwitchFunction switching) {
  ObserverGains<S, N> g;
  g.boundary_layer = noise_band;
  g.h1 = (S(2) * damping_ratio * bandwidth_radps) * noise_band;
  g.h2 = (bandwidth_radps * bandwidth_radps) * noise_band;
  g.switching = switching;
  return g;
}

template <class Model>
class SlidingModeObserver {
 public:
  using S = typename Model::Scalar;
  static constexpr int kDof = Model::kDof;
  using Vector = typename Model::Vector;
  using Inputs = typename Model::Inputs;
  using Gains = ObserverGains<S, kDof>;

  SlidingModeObserver(const Model& model, const Gains& gains) : model_(model), gains_(gains) {
    x1_.setZero();
    x2_.setZero();
    innovation_.setZero();
  }

  /// Starts the estimate at (x1, x2).
  void reset(const Vector& x1, const Vector& x2) {
    x1_ = x1;
    x2_ = x2;
    innovation_.setZero();
    settled_steps_ = 0;
  }

  /// One observer step over dt_s seconds with the measurement y = q and the model inputs.
  StepStatus step(const Vector& y, const Inputs& in, S dt_s) {
    if (!(dt_s > S(0)) || !std::isfinite(dt_s) || !y.allFinite() || !in.road_m.allFinite() ||
        !in.road_rate_mps.allFinite() || !std::isfinite(in.lateral_accel_mps2)) {
      return StepStatus::kRejectedInput;
    }
    innovation_ = y - x1_;
    Vector sw;
    bool inside = true;
    for (int i = 0; i < kDof; ++i) {
      sw[i] = switch_value(innovation_[i], gains_.boundary_layer[i]);
      inside = inside && std::abs(innovation_[i]) <= gains_.boundary_layer[i];
    }
    settled_steps_ = inside ? (settled_steps_ < 0x7fffffff ? settled_steps_ + 1 : settled_steps_) : 0;
    // Semi-implicit Euler: the velocity estimate first, then the position with the new velocity
    // (stable for the lightly damped wheel-hop modes at the observer's step; forward Euler is not).
    const Vector accel = model_.accelerations(x1_, x2_, in);
    x2_ += dt_s * (accel + gains_.h2.cwiseProduct(sw));
    x1_ += dt_s * (x2_ + gains_.h1.cwiseProduct(sw));
    if (!x1_.allFinite() || !x2_.allFinite()) {
      x1_ = y;
      x2_.setZero();
      settled_steps_ = 0;
      return StepStatus::kReset;
    }
    return StepStatus::kOk;
  }

  const Vector& x1() const { return x1_; }
  const Vector& x2() const { return x2_; }
  /// y - x1^ at the last step (before its update).
  const Vector& innovation() const { return innovation_; }
  /// Consecutive steps with every |y_i - x1^_i| inside its boundary layer.
  std::int32_t settled_steps() const { return settled_steps_; }
  const Model& model() const { return model_; }
  const Gains& gains() const { return gains_; }

 private:
  S switch_value(S e, S phi) const {
    if (gains_.switching == SwitchFunction::kSign || !(phi > S(0))) {
      return (e > S(0)) ? S(1) : ((e < S(0)) ? S(-1) : S(0));
    }
    const S r = e / phi;
    return r > S(1) ? S(1) : (r < S(-1) ? S(-1) : r);
  }

  Model model_;
  Gains gains_;
  Vector x1_, x2_, innovation_;
  std::int32_t settled_steps_ = 0;
};

}  // namespace wheelload::observer
