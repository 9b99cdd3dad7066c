#pragma once
/// The error statistics of a run: the scores of summary.json (docs/outputs.md), computed from
/// the estimates and the truth at each output instant. The one implementation that harness::run
/// (wheelload-sim) and wheelload-replay --truth both use, so that a replay of a recorded log
/// reproduces the simulation's summary.json to the last bit (test replay_reproduces-sim).
#include <array>
#include <cstddef>
#include <deque>

#include "wheelload/harness/bus_frames.hpp"
#include "wheelload/harness/types.hpp"

namespace wheelload::harness {

/// The truth at one instant, what an estimate is scored against.
struct ScoringTruth {
  Vec8 q = Vec8::Zero();                  ///< the measured coordinates' true values [q1..q6, z, theta]
  Vec8 qd = Vec8::Zero();                 ///< their true rates
  std::array<double, 6> load_N{};         ///< true wheel loads (N), the seed's wheel order
  std::array<double, 6> direct_load_N{};  ///< the baseline: eq. (5) on the raw measured q (N)
  std::array<double, 3> axle_ltr{};       ///< true LTR of each axle
  double vehicle_ltr = 0.0;               ///< true LTR of the vehicle
};

/// The firmware's last answer `r` as an estimate: valid when both its load and its state frames
/// carried values (loads_valid && state_valid), and every value the firmware sent as "not
/// available" (NaN) taken as 0.0; `fresh` as given (whether `r` answers this very instant).
Estimate estimate_from_report(const EcuReport& r, bool fresh);

/// Accumulates the scores of one run, one output instant at a time, and writes them into a
/// Summary at the end. Deterministic: the same sequence of add() calls gives bit-identical
/// scores (every statistic is summed in the order of the calls).
///
/// Per instant t (add()), with "after the start" meaning t >= metrics_start_s - 1e-12:
/// - an estimate that is not fresh is ignored entirely (it is not a new answer);
/// - a fresh estimate after the start counts towards estimate_availability (valid / fresh);
/// - a fresh, valid estimate sets first_estimate_s (the first one, from t = 0 on) and is checked
///   against the convergence band: any |truth.q_i - est.q_i| > noise_band_i is an excursion;
///   the first one with none sets the settling time;
/// - a fresh, valid estimate after the start is scored: it enters scored_samples, the wheel-load,
///   direct (eq. 5), axle- and vehicle-LTR, state and rate errors (estimate minus truth, for the
///   states truth minus estimate) and ltr_true_max_abs; and, for each wheel whose reported load
///   band est.loads.load_sigma_N is > 0 there, the band's coverage (|error| <= 2 sigma) and its
///   mean width;
/// - fresh estimates after the start feed the chattering measure (Summary::chattering_rms) of
///   est.qd and truth.qd; a fresh but flagged (not valid) one restarts its window.
class Scorer {
 public:
  /// `noise_band`: the convergence band per coordinate (convergence_band()); `metrics_start_s`:
  /// the time scores start; `out_step_s`: the period between two fresh estimates (the observer
  /// period times the estimator's report_every_steps()). It sets the chattering window,
  /// 2 k + 1 fresh estimates with k = max(1, round(10 ms / out_step_s)), and the convergence
  /// time's resolution.
  Scorer(const Vec8& noise_band, double metrics_start_s, double out_step_s);

  /// One instant: the estimate valid at time `t_s` (est.fresh, est.valid, est.q, est.qd and
  /// est.loads: load_N, axle_ltr, vehicle_ltr) and the truth there. Instants must come in time
  /// order. The values are used as given: a caller whose source can say "not available" (NaN)
  /// replaces it first (estimate_from_report() puts 0.0).
  void add(double t_s, const Estimate& est, const ScoringTruth& truth);

  /// Fresh estimates add() has seen (scored or not).
  long long fresh_estimates() const { return fresh_; }

  /// Writes the scores into `s`: wheel_load_rms_error_N / _pct, wheel_load_max_abs_error_N,
  /// direct_load_rms_error_pct, axle_ltr_rms_error, ltr_rms_error, ltr_max_abs_error,
  /// ltr_true_max_abs, state_rms_error, rate_rms_error, chattering_rms, chattering_rms_true,
  /// load_sigma_coverage, load_sigma_coverage_min, load_sigma_mean_pct, first_estimate_s,
  /// settling_time_s, stays_in_band_after_s, estimate_availability and scored_samples. Reads s.static_load_N (the % errors) and s.duration_s (an excursion within
  /// half an output step of the end means "not inside until the end"): set both first. Leaves
  /// every other field as it is. With no scored instant the error statistics are 0
  /// (summary_to_json writes them as null).
  /// load_sigma_coverage / _mean_pct: empty for a wheel without a scored instant with a band;
  /// load_sigma_coverage_min: the smallest of those present, empty if none is.
  /// first_estimate_s: empty without any valid estimate.
  /// settling_time_s: from the first estimate to the first valid estimate without an excursion
  /// (0 if the first has none); empty if every valid estimate has one.
  /// stays_in_band_after_s: empty without any valid estimate or when the last excursion is at
  /// the end; 0 without an excursion; else from the first estimate to the output step after the
  /// last excursion. estimate_availability: 0 without a fresh estimate after the start.
  void finish(Summary& s) const;

 private:
  /// RMS and largest magnitude of a stream of errors.
  struct RunningRms {
    double sum_sq = 0.0;
    long long n = 0;
    double max_abs = 0.0;
    void add(double e);
    double rms() const;  ///< 0 without a value
  };

  /// RMS of the high-pass part of a sampled 8-vector: each sample minus the centred moving
  /// average of the 2 half + 1 samples around it. gap() restarts the window.
  class HighPassRms {
   public:
    explicit HighPassRms(int half) : half_(static_cast<std::size_t>(half)) {}
    void add(const Vec8& x);
    void gap() { window_.clear(); }
    std::array<double, 8> rms() const;

   private:
    std::size_t half_;
    std::deque<std::array<double, 8>> window_;
    RunningRms hp_[8];
  };

  Vec8 noise_band_;
  double metrics_start_s_, out_step_s_;
  RunningRms load_err_[6], direct_err_[6], axle_ltr_err_[3], ltr_err_, q_err_[8], qd_err_[8];
  HighPassRms chatter_est_, chatter_true_;
  /// Per wheel: scored instants with a reported band, those with the error inside 2 sigma, and
  /// the sum of the bands (N).
  long long sigma_instants_[6] = {}, sigma_covered_[6] = {};
  double sigma_sum_N_[6] = {};
  double first_estimate_s_ = 0.0, first_inside_s_ = 0.0, last_outside_s_ = 0.0, ltr_true_max_abs_ = 0.0;
  bool ever_outside_ = false, have_estimate_ = false, ever_inside_ = false;
  long long fresh_ = 0, fresh_after_start_ = 0, valid_after_start_ = 0, scored_samples_ = 0;
};

}  // namespace wheelload::harness
