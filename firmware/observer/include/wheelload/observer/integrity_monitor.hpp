#pragma once
/// Does the model still explain the sensors? A test on the normalised innovation squared (NIS):
/// each correction hands over its whitened innovations r (unit variance each while the model
/// holds: the Kalman filter's L^-1 (y - y^) with S = L L^T, or for the seed's observer each
/// innovation over its one-sigma band), and the monitor keeps the mean of r_i^2 over the last
/// corrections as an exponential window of `window` corrections. While the model holds that
/// mean is a chi-square variable divided by its degrees of freedom (about window x entries per
/// correction): mean 1, spread sqrt(2 / dof). A model that no longer explains the sensors (a
/// truck the estimator was not built for, a sensor off its calibration, a wrong parameter
/// set) raises it.
///
///   consistent  false after restart() until the window has filled (`window` corrections) with
///               the mean below `limit`; drops when the mean has been above `limit` for
///               `lost_corrections` corrections in a row; regained after `window` corrections
///               in a row below it.
///
/// Each entry's r_i^2 counts at most 1000 (a 32-sigma innovation), so that one wild sample moves
/// the mean by at most 1000 / (entries x window). The limit is a ratio to the expected value 1: a chi-square test at a false-alarm rate the
/// caller picks (docs/model.md section 14 gives the bound used and why it is wider than the pure
/// chi-square quantile: the estimator's own model error is part of its innovations on a real
/// truck). Fixed-size, no heap, no clock.
#include <cstdint>

namespace wheelload::observer {

template <typename S>
class IntegrityMonitor {
 public:
  /// window: corrections in the exponential mean (>= 1); limit: bound on the mean of r^2 (> 1);
  /// lost_corrections: dwell above the bound before the flag drops (>= 1).
  IntegrityMonitor(std::uint16_t window, S limit, std::uint16_t lost_corrections)
      : weight_(S(1) / S(window < 1 ? 1 : window)), limit_(limit), window_(window < 1 ? 1 : window),
        lost_(lost_corrections < 1 ? 1 : lost_corrections) {
    restart();
  }

  void restart() {
    mean_ = S(1);
    consistent_ = false;
    below_ = 0;
    above_ = 0;
  }

  /// One correction's whitened innovations r[first, first + count). Non-finite entries are not
  /// information and make the call count as nothing.
  template <class Vec>
  void update(const Vec& r, int first, int count) {
    if (count <= 0) return;
    S sum = S(0);
    for (int i = first; i < first + count; ++i) {
      S v = r[i] * r[i];
      if (!(v >= S(0)) || v > S(1e30)) return;
      // One wild sample (a spike, a bit error that passed the frame checks) must not hold the
      // flag down for many windows: each entry counts at most kClip (a 32-sigma innovation). A model that
      // does not explain the sensors is wrong on many samples, and still lifts the mean there.
      if (v > kClip) v = kClip;
      sum += v;
    }
    mean_ += (sum / S(count) - mean_) * weight_;
    if (mean_ <= limit_) {
      above_ = 0;
      if (below_ < 0xFFFFu) ++below_;
      if (!consistent_ && below_ >= window_) consistent_ = true;
    } else {
      below_ = 0;
      if (above_ < 0xFFFFu) ++above_;
      if (consistent_ && above_ >= lost_) consistent_ = false;
    }
  }

  bool consistent() const { return consistent_; }
  /// The windowed mean of r^2 (1 while the model holds; the sigma bands scale with its root).
  S mean_nis() const { return mean_; }
  S limit() const { return limit_; }

 private:
  static constexpr S kClip = S(1000);
  S weight_, limit_;
  std::uint16_t window_, lost_;
  S mean_ = S(1);
  bool consistent_ = false;
  std::uint16_t below_ = 0, above_ = 0;
};

}  // namespace wheelload::observer
