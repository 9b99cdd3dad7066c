#pragma once
/// The payload as the application reports it (issue 15, docs/calibration.md "Payload"): the pitch
/// estimator's payload states (observer/pitch_estimator.hpp, payload_state) turned into a mass
/// and a centre of gravity, whether that estimate has settled, whether it is plausible for the
/// vehicle described, a trailer change at standstill, and the static axle weights VW and CVW
/// carry (a running mean over up to `weights_window_s`).
///
/// States (WL_STATUS_B PayloadState): learning from the first start (or a trailer change) until
/// the mass has moved less than payload_settle_kg over payload_learn_us; settled then; restarted
/// (sent as the 2-bit error code) while the estimate is implausible, and learning again once it
/// is plausible. The loads are valid only while settled. A restart of the estimator after an
/// input gap keeps the payload: a truck does not lose its load when a frame is late.
///
/// Observable (docs/calibration.md): the payload's mass, its longitudinal and its lateral
/// position (from the static part of the ride heights). Its CG height is not estimated: the
/// static deflections do not depend on it and the roll response in turns mixes it with the roll
/// stiffness; the description's design height is assumed.
///
/// Contract: no heap, no exceptions; time is an argument.
#include <cmath>
#include <cstdint>

#include "wheelload/app/ecu_config.hpp"
#include "wheelload/app/output_encoder.hpp"
#include "wheelload/observer/vehicle_description.hpp"

namespace wheelload::app {

template <typename S>
class PayloadMonitor {
 public:
  using Forces = Eigen::Matrix<S, 3, 1>;
  using Stations = Eigen::Matrix<S, observer::kWheelCount, 1>;

  PayloadMonitor(const observer::VehicleDescription& d, const EcuConfig& c)
      : g_(S(d.vehicle.gravity_mps2)),
        design_mass_kg_(S(d.design_payload.mass_kg)),
        design_x_m_(S(d.design_payload.cg_x_m)),
        body_x_m_(S(d.vehicle.semitrailer.cg_x_m)),
        max_kg_(S(d.max_payload_kg)),
        rear_axle_x_m_(S(d.vehicle.axle[2].x_m)),
        kingpin_x_m_(S(d.vehicle.fifth_wheel.x_m)),
        trailer_sprung_kg_(S(d.vehicle.semitrailer.mass_kg)),
        trailer_unsprung_kg_(S(2.0 * d.vehicle.axle[2].unsprung_mass_kg)),
        learn_us_(c.payload_learn_us),
        settle_kg_(S(c.payload_settle_kg)),
        jump_kg_(S(c.payload_jump_kg)),
        standstill_mps_(S(c.standstill_speed_mps)),
        window_(static_cast<std::uint32_t>(c.weights_window_s * 1e6f / static_cast<float>(c.ride_height_period_us))) {
    for (int j = 0; j < observer::kAxleCount; ++j) axles_in_group_[j] = d.geometry.axles_in_group[j];
    if (window_ == 0) window_ = 1;
  }

  /// Has a payload estimate to keep across an estimator restart.
  bool has_estimate() const { return has_estimate_; }
  const Forces& forces() const { return forces_; }

  /// Starts learning at now_us (the first start, a trailer change, an implausible estimate).
  void restart(std::uint64_t now_us) {
    state_ = PayloadState::kLearning;
    learn_start_us_ = now_us;
    checkpoint_us_ = now_us;
    has_checkpoint_ = false;
    weights_n_ = 0;
    standing_since_learn_ = true;
    weighed_at_standstill_ = false;
    ++restarts_;
  }

  /// The estimate was settled with the truck at standstill (no road vibration to bias it): the
  /// application holds it while the truck drives.
  bool weighed_at_standstill() const { return weighed_at_standstill_ && state_ == PayloadState::kSettled; }

  /// After each correction with ride heights: the payload states `w`, the estimated static
  /// station loads, and the payload states a static fit of this sample alone gives
  /// (`w_instant`). `speed_mps` < 0: not known. Returns true when a trailer change is detected
  /// (the caller restarts the estimator at w_instant).
  bool update(std::uint64_t now_us, const Forces& w, const Stations& static_N, const Forces& w_instant, S speed_mps) {
    if (!w.allFinite() || !static_N.allFinite()) return false;
    forces_ = w;
    has_estimate_ = true;
    estimate_ = to_payload(w);
    const bool plausible = is_plausible(estimate_);
    if (!plausible) {
      state_ = PayloadState::kRestarted;
      ++implausible_samples_;
      return false;
    }
    if (state_ == PayloadState::kRestarted) restart(now_us);
    // A trailer change or a crane at standstill: the ride heights' static fit leaves the estimate.
    const bool standing = speed_mps >= S(0) && speed_mps < standstill_mps_;
    if (standing && w_instant.allFinite()) {
      const Payload inst = to_payload(w_instant);
      if (std::abs(inst.mass_kg - estimate_.mass_kg) > jump_kg_) {
        restart(now_us);
        forces_ = w_instant;
        estimate_ = inst;
        ++trailer_changes_;
        return true;
      }
    }
    // Weighed at standstill: settled there with the truck standing since the learning began.
    if (!standing) standing_since_learn_ = false;
    if (state_ == PayloadState::kLearning) {
      // Settled once the mass has moved less than settle_kg over one learning interval.
      if (!has_checkpoint_) {
        checkpoint_kg_ = estimate_.mass_kg;
        checkpoint_us_ = now_us;
        has_checkpoint_ = true;
      } else if (now_us - checkpoint_us_ >= learn_us_) {
        if (std::abs(estimate_.mass_kg - checkpoint_kg_) < settle_kg_ && now_us - learn_start_us_ >= learn_us_) {
          state_ = PayloadState::kSettled;
          weighed_at_standstill_ = standing_since_learn_;
        }
        checkpoint_kg_ = estimate_.mass_kg;
        checkpoint_us_ = now_us;
      }
    }
    // The weights: a running mean of the static loads since the (re)start, over up to the window.
    if (weights_n_ < window_) ++weights_n_;
    const S a = S(1) / S(weights_n_);
    for (int i = 0; i < observer::kWheelCount; ++i) mean_N_[i] = weights_n_ == 1 ? static_N[i] : mean_N_[i] + a * (static_N[i] - mean_N_[i]);
    mean_mass_kg_ = weights_n_ == 1 ? estimate_.mass_kg : mean_mass_kg_ + a * (estimate_.mass_kg - mean_mass_kg_);
    return false;
  }

  PayloadState state() const { return state_; }
  bool settled() const { return state_ == PayloadState::kSettled; }

  struct Payload {
    S mass_kg, cg_x_m, cg_y_m;
  };
  const Payload& estimate() const { return estimate_; }

  /// VW and CVW: each real axle's static weight (its group's load shared equally by the group's
  /// axles), the semitrailer's mass with its payload, the payload, the sums.
  StaticWeights weights(bool valid) const {
    StaticWeights w;
    int a = 0;
    S total = S(0), tractor = S(0);
    for (int j = 0; j < observer::kAxleCount; ++j) {
      const S group_kg = (mean_N_[2 * j] + mean_N_[2 * j + 1]) / g_;
      total += group_kg;
      if (j < 2) tractor += group_kg;
      for (int k = 0; k < axles_in_group_[j] && a < observer::kRealAxleCount; ++k, ++a)
        w.axle_kg[a] = static_cast<float>(group_kg / S(axles_in_group_[j]));
    }
    const S payload = mean_mass_kg_ < S(0) ? S(0) : mean_mass_kg_;  // an empty trailer's estimate dips below 0
    w.payload_kg = static_cast<float>(payload);
    w.semitrailer_kg = static_cast<float>(trailer_sprung_kg_ - design_mass_kg_ + payload + trailer_unsprung_kg_);
    w.gcw_kg = static_cast<float>(total);
    w.powered_kg = static_cast<float>(tractor);
    w.valid = valid && weights_n_ > 0 && settled();
    return w;
  }

  std::uint32_t restarts() const { return restarts_; }
  std::uint32_t trailer_changes() const { return trailer_changes_; }
  std::uint32_t implausible_samples() const { return implausible_samples_; }

 private:
  // The payload states are the generalised forces beyond the design payload's on the
  // semitrailer's heave (minus the extra weight), roll (minus weight x lateral offset) and pitch
  // (weight x its distance ahead of the body's CG), payload_state in pitch_estimator.hpp.
  Payload to_payload(const Forces& w) const {
    Payload p;
    p.mass_kg = design_mass_kg_ - w[0] / g_;
    const S weight = p.mass_kg * g_;
    if (p.mass_kg > S(500)) {
      p.cg_y_m = -w[1] / weight;
      p.cg_x_m = body_x_m_ + (w[2] + design_mass_kg_ * g_ * (design_x_m_ - body_x_m_)) / weight;
    } else {
      // Too light to place: the position of a few hundred kilograms is not resolved.
      p.cg_y_m = S(0);
      p.cg_x_m = design_x_m_;
    }
    return p;
  }
  bool is_plausible(const Payload& p) const {
    if (!(p.mass_kg > S(-0.1) * max_kg_ && p.mass_kg < S(1.15) * max_kg_)) return false;
    if (!(std::abs(p.cg_y_m) < S(0.6))) return false;
    return p.cg_x_m > rear_axle_x_m_ - S(4) && p.cg_x_m < kingpin_x_m_ + S(1.5);
  }

  S g_, design_mass_kg_, design_x_m_, body_x_m_, max_kg_, rear_axle_x_m_, kingpin_x_m_;
  S trailer_sprung_kg_, trailer_unsprung_kg_;
  std::uint32_t learn_us_;
  S settle_kg_, jump_kg_, standstill_mps_;
  std::uint32_t window_;
  std::uint8_t axles_in_group_[observer::kAxleCount] = {1, 2, 3};
  PayloadState state_ = PayloadState::kLearning;
  Forces forces_ = Forces::Zero();
  bool has_estimate_ = false;
  Payload estimate_{S(0), S(0), S(0)};
  std::uint64_t learn_start_us_ = 0, checkpoint_us_ = 0;
  S checkpoint_kg_ = S(0);
  bool has_checkpoint_ = false;
  bool standing_since_learn_ = true, weighed_at_standstill_ = false;
  Stations mean_N_ = Stations::Zero();
  S mean_mass_kg_ = S(0);
  std::uint32_t weights_n_ = 0;
  std::uint32_t restarts_ = 0, trailer_changes_ = 0, implausible_samples_ = 0;
};

}  // namespace wheelload::app
