#pragma once
/// Wheel vertical loads, eq. (11) of the seed (with the tyre damping the model carries), and the
/// Load Transfer Ratio LTR = (F_right - F_left) / (F_right + F_left), per axle and for the whole
/// vehicle. |LTR| = 1 is wheel lift-off; LTR > 0 when load moves to the right (a left turn).
#include "wheelload/observer/vehicle_model.hpp"

namespace wheelload::observer {

template <typename S>
struct LoadEstimate {
  WheelVector<S> load_N = WheelVector<S>::Zero();  ///< F_ni, >= 0, seed's wheel order
  S axle_ltr[kAxleCount] = {S(0), S(0), S(0)};
  S vehicle_ltr = S(0);
  /// One-sigma error band of each wheel's load (N, >= 0, seed's wheel order): the estimator's
  /// covariance of that load plus the declared parameter uncertainty. 0 = no band reported (an
  /// estimator that reports none).
  WheelVector<S> load_sigma_N = WheelVector<S>::Zero();
};

/// LTR of a left/right load pair; 0 when neither wheel carries load (both lifted: undefined,
/// and the firmware flags it separately), so the result is always finite and in [-1, 1].
template <typename S>
S load_transfer_ratio(S left_N, S right_N) {
  const S sum = left_N + right_N;
  if (!(sum > S(0))) return S(0);
  return (right_N - left_N) / sum;
}

/// Loads and LTRs of the model's state (q, q') under the inputs.
template <class Model>
LoadEstimate<typename Model::Scalar> estimate_loads(const Model& model, const typename Model::Vector& q,
                                                    const typename Model::Vector& qd,
                                                    const typename Model::Inputs& in) {
  using S = typename Model::Scalar;
  LoadEstimate<S> out;
  S left = S(0), right = S(0);
  for (int i = 0; i < kWheelCount; ++i) {
    out.load_N[i] = model.tyre_load_N(q, qd, in, i);
    (side_sign(i) > 0 ? left : right) += out.load_N[i];
  }
  for (int j = 0; j < kAxleCount; ++j) {
    out.axle_ltr[j] = load_transfer_ratio(out.load_N[2 * j], out.load_N[2 * j + 1]);
  }
  out.vehicle_ltr = load_transfer_ratio(left, right);
  return out;
}

}  // namespace wheelload::observer
