#pragma once
/// An extended Kalman filter on the seed's 8-dof model, the baseline the sliding-mode observer
/// is compared with (docs/results.md, "Baselines"). Host only: double, fixed-size Eigen.
///
/// State x = (q, q') (16). Process: the model's accelerations, discretised as the observer is
/// (semi-implicit Euler: q'+ = q' + dt a(q, q', u), q+ = q + dt q'+), with the Jacobian of a
/// by central finite differences (32 model evaluations per step). Process noise: a discrete
/// white acceleration on every coordinate, held over the step, of standard deviation
/// sigma_a,i; measurement y = q with the sensors' noise covariance R.
#include <Eigen/Core>

#include "wheelload/observer/vehicle_model.hpp"

namespace wheelload::baselines {

class ExtendedKalmanFilter {
 public:
  using Model = observer::VehicleModel<double, 1>;
  using Vec8 = Model::Vector;
  using Mat8 = Model::Matrix;
  using Vec16 = Eigen::Matrix<double, 16, 1>;
  using Mat16 = Eigen::Matrix<double, 16, 16>;

  /// accel_sigma: sigma_a,i per coordinate (m/s^2, rad/s^2 for roll); meas_variance: R's
  /// diagonal (m^2, rad^2).
  ExtendedKalmanFilter(const Model& model, const Vec8& accel_sigma, const Vec8& meas_variance);

  /// Starts at (q, q') with the covariance diag(p0_sigma^2).
  void reset(const Vec8& q, const Vec8& qd, const Vec16& p0_sigma);
  /// Measurement update with y = q measured. Returns false (state untouched) on a non-finite y.
  bool correct(const Vec8& y);
  /// Time update over dt_s with the model inputs held over the step.
  void predict(const Model::Inputs& in, double dt_s);

  const Vec8& q() const { return q_; }
  const Vec8& qd() const { return qd_; }
  const Mat16& covariance() const { return p_; }
  /// Jacobians of the accelerations at (q, q'): da/dq, da/dq' (central differences).
  void acceleration_jacobians(const Vec8& q, const Vec8& qd, const Model::Inputs& in, Mat8& a_q, Mat8& a_qd) const;

 private:
  Model model_;
  Vec8 accel_var_;
  Vec8 meas_var_;
  Vec8 q_ = Vec8::Zero(), qd_ = Vec8::Zero();
  Mat16 p_ = Mat16::Identity();
  Vec16 p0_sigma_ = Vec16::Ones();
};

}  // namespace wheelload::baselines
