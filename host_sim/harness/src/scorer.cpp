#include "wheelload/harness/scorer.hpp"

#include <algorithm>
#include <cmath>

namespace wheelload::harness {

Estimate estimate_from_report(const EcuReport& r, bool fresh) {
  const auto finite = [](double v) { return std::isfinite(v) ? v : 0.0; };
  Estimate e;
  e.fresh = fresh;
  e.valid = r.loads_valid && r.state_valid;
  for (int i = 0; i < 8; ++i) {
    e.q[i] = finite(r.q[static_cast<std::size_t>(i)]);
    e.qd[i] = finite(r.qd[static_cast<std::size_t>(i)]);
  }
  for (int i = 0; i < 6; ++i) {
    e.loads.load_N[i] = finite(r.load_N[static_cast<std::size_t>(i)]);
    e.loads.load_sigma_N[i] = finite(r.load_sigma_N[static_cast<std::size_t>(i)]);  // n/a: 0, no band
  }
  for (int j = 0; j < 3; ++j) e.loads.axle_ltr[j] = finite(r.axle_ltr[static_cast<std::size_t>(j)]);
  e.loads.vehicle_ltr = finite(r.vehicle_ltr);
  e.axle_weight_kg = r.axle_weight_kg;
  e.ltr_predicted = r.ltr_predicted;
  e.time_to_rollover_s = r.time_to_rollover_s;
  e.warning_level = r.warning_level;
  e.recommended_speed_mps = r.recommended_speed_mps;
  e.baseline_triggered = r.baseline_triggered;
  return e;
}

void Scorer::RunningRms::add(double e) {
  sum_sq += e * e;
  ++n;
  max_abs = std::max(max_abs, std::abs(e));
}

double Scorer::RunningRms::rms() const { return n > 0 ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0; }

void Scorer::HighPassRms::add(const Vec8& x) {
  std::array<double, 8> v{};
  for (int i = 0; i < 8; ++i) v[static_cast<std::size_t>(i)] = x[i];
  window_.push_back(v);
  if (window_.size() < 2 * half_ + 1) return;
  const std::array<double, 8>& centre = window_[half_];
  for (std::size_t i = 0; i < 8; ++i) {
    double mean = 0.0;
    for (const auto& w : window_) mean += w[i];
    mean /= static_cast<double>(window_.size());
    hp_[i].add(centre[i] - mean);
  }
  window_.pop_front();
}

std::array<double, 8> Scorer::HighPassRms::rms() const {
  std::array<double, 8> r{};
  for (std::size_t i = 0; i < 8; ++i) r[i] = hp_[i].rms();
  return r;
}

Scorer::Scorer(const Vec8& noise_band, double metrics_start_s, double out_step_s)
    : noise_band_(noise_band), metrics_start_s_(metrics_start_s), out_step_s_(out_step_s),
      chatter_est_(std::max(1, static_cast<int>(std::lround(0.010 / out_step_s)))),
      chatter_true_(std::max(1, static_cast<int>(std::lround(0.010 / out_step_s)))) {}

void Scorer::add(double t, const Estimate& est, const ScoringTruth& truth) {
  if (!est.fresh) return;
  ++fresh_;
  const bool valid = est.valid;
  if (valid && !have_estimate_) {
    have_estimate_ = true;
    first_estimate_s_ = t;
  }
  const Vec8 x1_err = truth.q - est.q;
  bool outside = false;
  for (int i = 0; i < 8 && valid; ++i) {
    if (std::abs(x1_err[i]) > noise_band_[i]) {
      last_outside_s_ = t;
      ever_outside_ = true;
      outside = true;
    }
  }
  if (valid && !outside && !ever_inside_) {
    ever_inside_ = true;
    first_inside_s_ = t;
  }
  const bool after_start = t >= metrics_start_s_ - 1e-12;
  if (after_start) {
    ++fresh_after_start_;
    if (valid) ++valid_after_start_;
  }
  if (valid && after_start) {
    ++scored_samples_;
    for (int i = 0; i < 6; ++i) {
      const auto w = static_cast<std::size_t>(i);
      load_err_[i].add(est.loads.load_N[i] - truth.load_N[w]);
      direct_err_[i].add(truth.direct_load_N[w] - truth.load_N[w]);
      const double sigma_N = est.loads.load_sigma_N[i];
      if (sigma_N > 0.0) {  // 0: no band reported (NaN fails the test too)
        ++sigma_instants_[i];
        sigma_sum_N_[i] += sigma_N;
        if (std::abs(est.loads.load_N[i] - truth.load_N[w]) <= 2.0 * sigma_N) ++sigma_covered_[i];
      }
    }
    for (int j = 0; j < 3; ++j) axle_ltr_err_[j].add(est.loads.axle_ltr[j] - truth.axle_ltr[static_cast<std::size_t>(j)]);
    ltr_err_.add(est.loads.vehicle_ltr - truth.vehicle_ltr);
    ltr_true_max_abs_ = std::max(ltr_true_max_abs_, std::abs(truth.vehicle_ltr));
    for (int i = 0; i < 8; ++i) {
      q_err_[i].add(x1_err[i]);
      qd_err_[i].add(truth.qd[i] - est.qd[i]);
    }
  }
  if (after_start) {
    if (valid) {
      chatter_est_.add(est.qd);
      chatter_true_.add(truth.qd);
    } else {
      chatter_est_.gap();
      chatter_true_.gap();
    }
  }
}

void Scorer::finish(Summary& s) const {
  for (std::size_t i = 0; i < 6; ++i) {
    s.wheel_load_rms_error_N[i] = load_err_[i].rms();
    s.wheel_load_max_abs_error_N[i] = load_err_[i].max_abs;
    s.wheel_load_rms_error_pct[i] = 100.0 * load_err_[i].rms() / s.static_load_N[i];
    s.direct_load_rms_error_pct[i] = 100.0 * direct_err_[i].rms() / s.static_load_N[i];
  }
  for (std::size_t j = 0; j < 3; ++j) s.axle_ltr_rms_error[j] = axle_ltr_err_[j].rms();
  s.ltr_rms_error = ltr_err_.rms();
  s.ltr_max_abs_error = ltr_err_.max_abs;
  s.ltr_true_max_abs = ltr_true_max_abs_;
  for (std::size_t i = 0; i < 8; ++i) {
    s.state_rms_error[i] = q_err_[i].rms();
    s.rate_rms_error[i] = qd_err_[i].rms();
  }
  s.load_sigma_coverage_min.reset();
  for (std::size_t i = 0; i < 6; ++i) {
    s.load_sigma_coverage[i].reset();
    s.load_sigma_mean_pct[i].reset();
    if (sigma_instants_[i] == 0) continue;
    const auto n = static_cast<double>(sigma_instants_[i]);
    const double coverage = static_cast<double>(sigma_covered_[i]) / n;
    s.load_sigma_coverage[i] = coverage;
    s.load_sigma_mean_pct[i] = 100.0 * sigma_sum_N_[i] / n / s.static_load_N[i];
    if (!s.load_sigma_coverage_min || coverage < *s.load_sigma_coverage_min) s.load_sigma_coverage_min = coverage;
  }
  s.chattering_rms = chatter_est_.rms();
  s.chattering_rms_true = chatter_true_.rms();
  s.scored_samples = scored_samples_;
  s.first_estimate_s.reset();
  s.settling_time_s.reset();
  s.stays_in_band_after_s.reset();
  if (have_estimate_) {
    s.first_estimate_s = first_estimate_s_;
    if (ever_inside_) s.settling_time_s = first_inside_s_ - first_estimate_s_;
    // Inside until the end from the output step after the last excursion, counted from the
    // first estimate; never, if it was outside the band at the end.
    if (!ever_outside_) {
      s.stays_in_band_after_s = 0.0;
    } else if (last_outside_s_ < s.duration_s - out_step_s_ * 0.5) {
      s.stays_in_band_after_s = last_outside_s_ + out_step_s_ - first_estimate_s_;
    }
  }
  s.estimate_availability = fresh_after_start_ > 0
                                ? static_cast<double>(valid_after_start_) / static_cast<double>(fresh_after_start_)
                                : 0.0;
}

}  // namespace wheelload::harness
