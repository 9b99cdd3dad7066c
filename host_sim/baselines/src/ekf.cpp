#include "wheelload/baselines/ekf.hpp"

#include <Eigen/Cholesky>

namespace wheelload::baselines {

namespace {
// Finite-difference steps: small against the states (mm, mrad, cm/s) and far above the
// rounding of accelerations of order 1e2 m/s^2.
constexpr double kStepQ = 1e-6;   // m or rad
constexpr double kStepQd = 1e-5;  // m/s or rad/s
}  // namespace

ExtendedKalmanFilter::ExtendedKalmanFilter(const Model& model, const Vec8& accel_sigma, const Vec8& meas_variance)
    : model_(model), accel_var_(accel_sigma.cwiseProduct(accel_sigma)), meas_var_(meas_variance) {}

void ExtendedKalmanFilter::reset(const Vec8& q, const Vec8& qd, const Vec16& p0_sigma) {
  q_ = q;
  qd_ = qd;
  p0_sigma_ = p0_sigma;
  p_ = p0_sigma.cwiseProduct(p0_sigma).asDiagonal();
}

bool ExtendedKalmanFilter::correct(const Vec8& y) {
  if (!y.allFinite()) return false;
  // H = [I 0]: H P H^T is P's position block and P H^T its first eight columns.
  Mat8 s = p_.topLeftCorner<8, 8>();
  s.diagonal() += meas_var_;
  const Eigen::LLT<Mat8> llt(s);
  const Eigen::Matrix<double, 8, 16> kt = llt.solve(p_.topRows<8>());  // K^T = S^-1 H P
  const Vec8 innovation = y - q_;
  const Vec16 dx = kt.transpose() * innovation;
  q_ += dx.head<8>();
  qd_ += dx.tail<8>();
  // P = (I - K H) P, symmetrised (the short form is accurate enough in double here: the
  // covariance stays well conditioned, checked by the accuracy runs).
  p_ -= kt.transpose() * p_.topRows<8>();
  p_ = (0.5 * (p_ + p_.transpose())).eval();
  return true;
}

void ExtendedKalmanFilter::acceleration_jacobians(const Vec8& q, const Vec8& qd, const Model::Inputs& in, Mat8& a_q,
                                                  Mat8& a_qd) const {
  for (int j = 0; j < 8; ++j) {
    Vec8 qp = q, qm = q;
    qp[j] += kStepQ;
    qm[j] -= kStepQ;
    a_q.col(j) = (model_.accelerations(qp, qd, in) - model_.accelerations(qm, qd, in)) / (2.0 * kStepQ);
    Vec8 vp = qd, vm = qd;
    vp[j] += kStepQd;
    vm[j] -= kStepQd;
    a_qd.col(j) = (model_.accelerations(q, vp, in) - model_.accelerations(q, vm, in)) / (2.0 * kStepQd);
  }
}

void ExtendedKalmanFilter::predict(const Model::Inputs& in, double dt_s) {
  Mat8 a_q, a_qd;
  acceleration_jacobians(q_, qd_, in, a_q, a_qd);
  const Vec8 a = model_.accelerations(q_, qd_, in);
  // Semi-implicit Euler, as the observer: q'+ = q' + dt a, q+ = q + dt q'+.
  qd_ += dt_s * a;
  q_ += dt_s * qd_;
  // F = d(q+, q'+)/d(q, q'):
  //   dq'+/dq = dt A_q            dq'+/dq' = I + dt A_q'
  //   dq+/dq  = I + dt^2 A_q      dq+/dq'  = dt (I + dt A_q')
  Mat16 f;
  const Mat8 vel_row = Mat8::Identity() + dt_s * a_qd;
  f.bottomLeftCorner<8, 8>() = dt_s * a_q;
  f.bottomRightCorner<8, 8>() = vel_row;
  f.topLeftCorner<8, 8>() = Mat8::Identity() + (dt_s * dt_s) * a_q;
  f.topRightCorner<8, 8>() = dt_s * vel_row;
  Mat16 p = f * p_ * f.transpose();
  // A white acceleration w_i held over the step enters q'_i as dt w_i and q_i as dt^2 w_i
  // (semi-implicit Euler): Q_i = sigma_a,i^2 [[dt^4, dt^3], [dt^3, dt^2]].
  const double dt2 = dt_s * dt_s;
  for (int i = 0; i < 8; ++i) {
    p(i, i) += accel_var_[i] * dt2 * dt2;
    p(i, 8 + i) += accel_var_[i] * dt2 * dt_s;
    p(8 + i, i) += accel_var_[i] * dt2 * dt_s;
    p(8 + i, 8 + i) += accel_var_[i] * dt2;
  }
  p_ = 0.5 * (p + p.transpose());
  if (!q_.allFinite() || !qd_.allFinite() || !p_.allFinite()) {
    // Cannot happen with finite inputs; restart from rest with the initial covariance.
    q_.setZero();
    qd_.setZero();
    p_ = p0_sigma_.cwiseProduct(p0_sigma_).asDiagonal();
  }
}

}  // namespace wheelload::baselines
