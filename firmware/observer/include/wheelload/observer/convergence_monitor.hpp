#pragma once
/// Whether an observer's estimate has converged from its start-up error and is still usable,
/// judged on its innovations x~1 = y - x1^ (docs/firmware.md, "ObserverConverged").
///
/// What is judged is each innovation's running mean square in units of its band phi_i (the
/// observer's boundary layer, the sensor's 3 sigma): m_i <- m_i + (x~1_i^2 / phi_i^2 - m_i) / 32,
/// an exponential mean over about 32 steps. Sensor noise alone gives m_i about 1/9 (an
/// innovation of about one sigma); a start-up error or a sensor the model cannot follow gives
/// m_i >> 1. Single samples are not judged: with 8 channels, noise puts some innovation outside
/// its 3-sigma band on about 2 % of the steps, so "every innovation inside its band for 50 steps
/// in a row" held on only 4 % of a nominal drive.
///
///   converged  latches on once every m_i has been below 1 (RMS innovation inside its band) for
///              settle_steps steps in a row after a restart();
///              drops on restart(), or when some m_i has stayed above lost_factor^2 (RMS
///              innovation above lost_factor bands) for lost_steps steps in a row; then it must
///              settle again.
///
/// Fixed-size, no heap, no exceptions, no clock (steps are counted). Cost per step: a multiply,
/// two adds and two compares per coordinate.
#include <cstdint>

#include <Eigen/Core>

namespace wheelload::observer {

template <typename S, int N>
class ConvergenceMonitor {
 public:
  using Vector = Eigen::Matrix<S, N, 1>;

  /// band: phi_i per coordinate (> 0); settle_steps, lost_steps: dwell counts (>= 1);
  /// lost_factor: the wider band, in bands (>= 1).
  ConvergenceMonitor(const Vector& band, std::uint16_t settle_steps, S lost_factor, std::uint16_t lost_steps)
      : settle_steps_(settle_steps), lost_steps_(lost_steps), lost_level_(lost_factor * lost_factor) {
    for (int i = 0; i < N; ++i) inv_band_sq_[i] = S(1) / (band[i] * band[i]);
    restart();
  }

  /// The observer (re)started: not converged, and the running means start at the band's edge
  /// (nothing shown yet), so the first settle_steps of innovations inside it are what counts.
  void restart() {
    mean_sq_.setOnes();
    converged_ = false;
    inside_steps_ = 0;
    outside_steps_ = 0;
  }

  /// One observer step's innovation y - x1^ (non-finite: the step is ignored).
  void update(const Vector& innovation) {
    bool all_inside = true, some_lost = false;
    for (int i = 0; i < N; ++i) {
      const S r2 = innovation[i] * innovation[i] * inv_band_sq_[i];
      if (!(r2 >= S(0)) || r2 > S(1e30)) return;  // NaN or inf: no information
      mean_sq_[i] += (r2 - mean_sq_[i]) * kMeanWeight;
      all_inside = all_inside && mean_sq_[i] < S(1);
      some_lost = some_lost || mean_sq_[i] > lost_level_;
    }
    inside_steps_ = all_inside ? (inside_steps_ < 0xFFFFu ? inside_steps_ + 1 : inside_steps_) : 0;
    outside_steps_ = some_lost ? (outside_steps_ < 0xFFFFu ? outside_steps_ + 1 : outside_steps_) : 0;
    if (!converged_ && inside_steps_ >= settle_steps_) converged_ = true;
    if (converged_ && outside_steps_ >= lost_steps_) {
      converged_ = false;
      inside_steps_ = 0;
    }
  }

  bool converged() const { return converged_; }
  /// The running mean squares of the innovations, in bands^2 (diagnostics, tests).
  const Vector& mean_square() const { return mean_sq_; }

 private:
  static constexpr S kMeanWeight = S(1) / S(32);

  Vector inv_band_sq_, mean_sq_;
  std::uint16_t settle_steps_, lost_steps_;
  S lost_level_;
  bool converged_ = false;
  std::uint16_t inside_steps_ = 0, outside_steps_ = 0;
};

}  // namespace wheelload::observer
