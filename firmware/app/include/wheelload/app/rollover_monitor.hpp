#pragma once
/// Rollover warning with lead time (issue 17; docs/rollover.md "Method", "Thresholds and
/// defaults"): the predicted LTR, the time to rollover, a graded warning level, a recommended
/// speed, and the comparison baseline (a roll-stability-control style lateral-acceleration
/// trigger). Stepped by EcuApp at each step; static allocation, no heap, no exceptions, no
/// clock (the step's dt is an argument). Outputs are never NaN: each carries a flag. The
/// filters run every step, the horizon and the level every evaluate_period_s (the cost).
///
/// Method: the model propagated under the current manoeuvre's trend.
///  - Lateral acceleration from the steering: the steady gain a_y,ss = v^2 delta / (L + K v^2)
///    (delta = steering-wheel angle / steering ratio, L the tractor's wheelbase), plus a slowly
///    learnt bias (bank, sensor offset); the understeer gradient K adapted online from the
///    measured yaw rate against the steering in quasi-steady phases (K = (v delta / r - L) / v^2,
///    low-passed, bounded, from a configured prior); the measured a_y follows a_y,ss through a
///    first-order lag (lateral_lag_s). The steering's own rate (filtered) is extrapolated over
///    steering_trend_s, or longer for a sustained turn-in (sustained_trend_fraction of the time
///    the steering has kept turning away from the centre, at most sustained_trend_max_s), then
///    held. Without the steering (stale, or below min_speed_mps) the measured a_y's own rate is
///    extrapolated over at most lateral_trend_s instead.
///  - LTR from the lateral acceleration, per axle (the semitrailer usually lifts first): each
///    axle's LTR = b + k a_f, a_f the axle's a_y through a roll lag (roll_lag_s; the semitrailer
///    axle takes the semitrailer IMU's a_y when fresh, else the tractor's through a path lag of
///    d / v, d the bodies' CG distance). k and b are learnt online from the
///    estimated LTR against a_f by recursive least squares with forgetting, k bounded around
///    its prior 2 h_cg / (T g) (1 + roll compliance) from the vehicle parameters.
///  - The LTR now: a complementary filter, the a_y-driven part k a_f at full bandwidth plus the
///    rest of the estimated LTR (the road's load transfer, offsets) low-passed (road_filter_s).
///  - The horizon (horizon_s in horizon_step_s steps, a loop, no buffer): from each axle's
///    filtered LTR now, LTR_pred(t) = LTR_now + k (a_f(t) - a_f(0)), the semitrailer's a_y
///    following the tractor's predicted one through the path lag d / v. Published: the worst
///    axle's LTR at lookahead_s, the horizon's peak, the worst axle's estimated LTR now (as
///    estimated), and the time to rollover = the first instant the worst |LTR_pred| reaches
///    lift_ltr (linear between steps; none within the horizon: not available).
///  - Graded warning: 0 none, 1 advisory, 2 warning, 3 imminent, each from the time to rollover
///    or the worst filtered |LTR| (now or at the look-ahead), with a rise debounce, a fall of one level at
///    a time after the condition is clear by a margin for fall_clear_s, and a minimum hold.
///  - Recommended speed: on the present path (curvature = yaw rate / v) the dynamic part of the
///    LTR grows with v^2, so the speed that brings the horizon's peak |LTR| to the margin is
///    v sqrt((margin - s b) / (s (LTR_peak - b))) (s the peak's sign, b its axle's learnt offset);
///    bounded by rec_speed_max_mps; not available when not turning.
///  - Loads not valid (a_y fresh): the LTR now is the learnt b + k a_f per axle (what is still
///    known); the level, the time to rollover and the recommended speed come from it, the
///    predicted and current LTR are not available. VDC2's a_y stale or not finite: nothing is
///    available, the level is reset (no stale warning is ever held). Speed stale: a_y is held
///    at its measured value (no steering model), no recommended speed.
///  - Baseline: |a_y| above a_thr = baseline_margin g T / (2 h_cg) (T the semitrailer's track,
///    h_cg its CG height from the payload estimate when valid, else the design), with the
///    same rise debounce, fall delay and minimum hold.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "wheelload/observer/vehicle_params.hpp"

namespace wheelload::app {

/// The rollover monitor's settings (EcuConfig::rollover; defaults and why: docs/rollover.md
/// "Thresholds and defaults").
struct RolloverConfig {
  // The steering model.
  float steering_ratio = 20.0f;              ///< steering-wheel angle / road-wheel angle
  /// K's start value, rad per m/s^2 (= s^2/m), until the adaptation has learnt the truck's: a
  /// loaded tractor-semitrailer's (0.002-0.006). 0 (a neutral-steering vehicle) over-predicts
  /// a_y by (L + K v^2) / L, 1.7 times at 100 km/h, and warned on ordinary lane changes.
  float understeer_prior_s2pm = 0.004f;
  float understeer_min_s2pm = -0.005f;       ///< K's bounds
  float understeer_max_s2pm = 0.02f;
  float understeer_adapt_s = 2.0f;           ///< time constant of K's and the a_y bias's adaptation
  float lateral_lag_s = 0.25f;               ///< a_y's first-order lag behind a_y,ss
  float steering_rate_filter_s = 0.05f;      ///< the steering rate's low-pass
  float steering_trend_s = 0.3f;             ///< how far the steering's rate is extrapolated at least (1 s warned in every lane change: docs/rollover.md)
  /// A steering that has kept turning away from the centre for T seconds (|rate| above
  /// quasi_steady_steering_radps, one sign) is carried on for sustained_trend_fraction x T,
  /// at most sustained_trend_max_s, when that is longer than steering_trend_s: a steady ramp
  /// into a tightening curve goes on, a lane change's quarter swing does not.
  float sustained_trend_fraction = 0.5f;
  float sustained_trend_max_s = 1.5f;
  /// Without the steering model (steering or speed stale, below min_speed_mps): how far the
  /// measured a_y's own rate (filtered as the steering's) is extrapolated (0: a_y held).
  float lateral_trend_s = 0.5f;
  float quasi_steady_steering_radps = 0.05f; ///< |steering-wheel rate| below which a turn is quasi-steady
  float quasi_steady_lateral_mps3 = 0.3f;    ///< ... and |a_y rate| below this (a_y has settled)
  float min_speed_mps = 3.0f;                ///< below: no steering model, no recommended speed
  // The LTR model.
  float roll_lag_s = 0.2f;                   ///< LTR's first-order lag behind a_y
  /// The LTR the horizon starts from and the level judges: the a_y-driven part k a_f at full
  /// bandwidth plus the rest (the road's load transfer, offsets, what the model misses)
  /// low-passed with this time constant (a complementary filter): a rough road's 1-10 Hz load
  /// transfer is not a roll towards lift-off, nor is the semitrailer's LTR leading its own a_y
  /// in a lane change's first swing (through the fifth wheel, from the tractor's roll): 0.5 s
  /// carried that lead into the horizon. 0: the estimated LTR as it is.
  float road_filter_s = 2.0f;
  /// The |LTR| of a lumped axle at which the time to rollover counts a wheel lift: one real axle
  /// of a group (or the tractor's drive axle) lifts before its group's lumped LTR reaches 1.
  float lift_ltr = 0.9f;
  float gain_forget_s = 20.0f;               ///< RLS forgetting time constant (while excited)
  float gain_excitation_mps2 = 0.5f;         ///< |a_f| below which the RLS does not learn
  float gain_min_fraction = 0.3f;            ///< k bounded to [min, max] x its prior
  float gain_max_fraction = 3.0f;
  // The horizon.
  float horizon_s = 3.0f;
  float horizon_step_s = 0.05f;
  float evaluate_period_s = 0.01f;           ///< the horizon and the level run this often (the filters every step)
  float lookahead_s = 0.5f;                  ///< the published predicted LTR's look-ahead
  // Warning thresholds: a level is raised when its time to rollover is at or below ttr or the
  // worst |LTR| (now or at the look-ahead) at or above ltr.
  float advisory_ttr_s = 3.0f, warning_ttr_s = 1.5f, imminent_ttr_s = 0.75f;
  float advisory_ltr = 0.6f, warning_ltr = 0.8f, imminent_ltr = 0.9f;
  float rise_debounce_s = 0.05f;             ///< a level's condition must hold this long to raise it
  float fall_clear_s = 0.5f;                 ///< ... be clear (with the margins) this long to fall one level
  float min_hold_s = 1.0f;                   ///< least time at a level before it falls
  float ttr_clear_margin_s = 0.5f;           ///< clear: time to rollover above its threshold + this
  float ltr_clear_margin = 0.05f;            ///< clear: |LTR| below its threshold - this
  // Recommended speed.
  float rec_speed_margin = 0.5f;             ///< the predicted peak |LTR| to keep below
  float rec_speed_min_yaw_radps = 0.02f;     ///< below: not turning, not available
  float rec_speed_max_mps = 36.0f;           ///< cap (130 km/h)
  // Baseline.
  float baseline_margin = 0.6f;              ///< fraction of the rigid-body threshold g T / (2 h)
  float baseline_clear_fraction = 0.9f;      ///< clear below this fraction of the threshold
};

/// A RolloverConfig field by name: what a port or a tool that reads the settings from a file
/// (a scenario's "rollover" object, docs/scenarios.md) sets them through. Every field is a float.
struct RolloverSetting {
  const char* name;
  float RolloverConfig::*field;
};
/// Every field of RolloverConfig, in its order (the static_assert below catches one left out).
inline constexpr RolloverSetting kRolloverSettings[] = {
    {"steering_ratio", &RolloverConfig::steering_ratio},
    {"understeer_prior_s2pm", &RolloverConfig::understeer_prior_s2pm},
    {"understeer_min_s2pm", &RolloverConfig::understeer_min_s2pm},
    {"understeer_max_s2pm", &RolloverConfig::understeer_max_s2pm},
    {"understeer_adapt_s", &RolloverConfig::understeer_adapt_s},
    {"lateral_lag_s", &RolloverConfig::lateral_lag_s},
    {"steering_rate_filter_s", &RolloverConfig::steering_rate_filter_s},
    {"steering_trend_s", &RolloverConfig::steering_trend_s},
    {"sustained_trend_fraction", &RolloverConfig::sustained_trend_fraction},
    {"sustained_trend_max_s", &RolloverConfig::sustained_trend_max_s},
    {"lateral_trend_s", &RolloverConfig::lateral_trend_s},
    {"quasi_steady_steering_radps", &RolloverConfig::quasi_steady_steering_radps},
    {"quasi_steady_lateral_mps3", &RolloverConfig::quasi_steady_lateral_mps3},
    {"min_speed_mps", &RolloverConfig::min_speed_mps},
    {"roll_lag_s", &RolloverConfig::roll_lag_s},
    {"road_filter_s", &RolloverConfig::road_filter_s},
    {"lift_ltr", &RolloverConfig::lift_ltr},
    {"gain_forget_s", &RolloverConfig::gain_forget_s},
    {"gain_excitation_mps2", &RolloverConfig::gain_excitation_mps2},
    {"gain_min_fraction", &RolloverConfig::gain_min_fraction},
    {"gain_max_fraction", &RolloverConfig::gain_max_fraction},
    {"horizon_s", &RolloverConfig::horizon_s},
    {"horizon_step_s", &RolloverConfig::horizon_step_s},
    {"evaluate_period_s", &RolloverConfig::evaluate_period_s},
    {"lookahead_s", &RolloverConfig::lookahead_s},
    {"advisory_ttr_s", &RolloverConfig::advisory_ttr_s},
    {"warning_ttr_s", &RolloverConfig::warning_ttr_s},
    {"imminent_ttr_s", &RolloverConfig::imminent_ttr_s},
    {"advisory_ltr", &RolloverConfig::advisory_ltr},
    {"warning_ltr", &RolloverConfig::warning_ltr},
    {"imminent_ltr", &RolloverConfig::imminent_ltr},
    {"rise_debounce_s", &RolloverConfig::rise_debounce_s},
    {"fall_clear_s", &RolloverConfig::fall_clear_s},
    {"min_hold_s", &RolloverConfig::min_hold_s},
    {"ttr_clear_margin_s", &RolloverConfig::ttr_clear_margin_s},
    {"ltr_clear_margin", &RolloverConfig::ltr_clear_margin},
    {"rec_speed_margin", &RolloverConfig::rec_speed_margin},
    {"rec_speed_min_yaw_radps", &RolloverConfig::rec_speed_min_yaw_radps},
    {"rec_speed_max_mps", &RolloverConfig::rec_speed_max_mps},
    {"baseline_margin", &RolloverConfig::baseline_margin},
    {"baseline_clear_fraction", &RolloverConfig::baseline_clear_fraction},
};
static_assert(sizeof(kRolloverSettings) / sizeof(kRolloverSettings[0]) * sizeof(float) == sizeof(RolloverConfig),
              "kRolloverSettings must name every RolloverConfig field");

/// The setting whose name is the `length` characters at `name` (not NUL-terminated: a name read
/// from a file may hold a NUL of its own), or nullptr when RolloverConfig has no such field.
inline const RolloverSetting* find_rollover_setting(const char* name, std::size_t length) {
  if (name == nullptr) return nullptr;
  for (const RolloverSetting& s : kRolloverSettings) {
    std::size_t i = 0;
    while (i < length && s.name[i] != '\0' && s.name[i] == name[i]) ++i;
    if (i == length && s.name[i] == '\0') return &s;
  }
  return nullptr;
}

/// One-line reason a RolloverConfig is unusable, or nullptr.
inline const char* rollover_config_problem(const RolloverConfig& c) {
  const auto pos = [](float v) { return std::isfinite(v) && v > 0.0f; };
  const auto nonneg = [](float v) { return std::isfinite(v) && v >= 0.0f; };
  if (!pos(c.steering_ratio) || c.steering_ratio > 100.0f) return "rollover.steering_ratio not in (0, 100]";
  if (!std::isfinite(c.understeer_min_s2pm) || !std::isfinite(c.understeer_max_s2pm) ||
      !(c.understeer_min_s2pm <= c.understeer_prior_s2pm && c.understeer_prior_s2pm <= c.understeer_max_s2pm))
    return "rollover.understeer_prior_s2pm not within [understeer_min_s2pm, understeer_max_s2pm]";
  if (!pos(c.understeer_adapt_s) || !pos(c.lateral_lag_s) || !pos(c.steering_rate_filter_s) || !pos(c.roll_lag_s) ||
      !pos(c.gain_forget_s))
    return "rollover: a time constant (understeer_adapt_s, lateral_lag_s, steering_rate_filter_s, roll_lag_s, "
           "gain_forget_s) not positive";
  if (!nonneg(c.steering_trend_s) || !nonneg(c.lateral_trend_s) || !nonneg(c.sustained_trend_fraction) ||
      !nonneg(c.sustained_trend_max_s) || c.sustained_trend_max_s > c.horizon_s || !nonneg(c.road_filter_s) || !nonneg(c.quasi_steady_steering_radps) || !nonneg(c.min_speed_mps) ||
      !nonneg(c.quasi_steady_lateral_mps3) ||
      !nonneg(c.gain_excitation_mps2))
    return "rollover: steering_trend_s, sustained_trend_*, road_filter_s, quasi_steady_*, min_speed_mps or "
           "gain_excitation_mps2 negative (or sustained_trend_max_s beyond horizon_s)";
  if (!pos(c.lift_ltr) || c.lift_ltr > 1.0f || c.lift_ltr < c.advisory_ltr)
    return "rollover.lift_ltr not in [advisory_ltr, 1]";
  if (!pos(c.gain_min_fraction) || !(c.gain_max_fraction >= c.gain_min_fraction) || !std::isfinite(c.gain_max_fraction))
    return "rollover.gain_min_fraction not positive or above gain_max_fraction";
  if (!pos(c.horizon_step_s) || !pos(c.horizon_s) || c.horizon_s / c.horizon_step_s > 400.0f)
    return "rollover: horizon_s, horizon_step_s not positive or more than 400 steps";
  if (!nonneg(c.evaluate_period_s) || c.evaluate_period_s > 0.1f) return "rollover.evaluate_period_s not in [0, 0.1] s";
  if (!nonneg(c.lookahead_s) || c.lookahead_s > c.horizon_s) return "rollover.lookahead_s not in [0, horizon_s]";
  if (!(nonneg(c.imminent_ttr_s) && c.imminent_ttr_s <= c.warning_ttr_s && c.warning_ttr_s <= c.advisory_ttr_s &&
        std::isfinite(c.advisory_ttr_s)))
    return "rollover: the ttr thresholds not 0 <= imminent <= warning <= advisory";
  if (!(pos(c.advisory_ltr) && c.advisory_ltr <= c.warning_ltr && c.warning_ltr <= c.imminent_ltr &&
        c.imminent_ltr <= 1.0f))
    return "rollover: the ltr thresholds not 0 < advisory <= warning <= imminent <= 1";
  if (!nonneg(c.rise_debounce_s) || !nonneg(c.fall_clear_s) || !nonneg(c.min_hold_s) ||
      !nonneg(c.ttr_clear_margin_s) || !nonneg(c.ltr_clear_margin))
    return "rollover: a debounce, hold or clear margin negative or not finite";
  if (!pos(c.rec_speed_margin) || c.rec_speed_margin > 1.0f || !nonneg(c.rec_speed_min_yaw_radps) ||
      !pos(c.rec_speed_max_mps))
    return "rollover: rec_speed_margin not in (0, 1], or rec_speed_min_yaw_radps, rec_speed_max_mps bad";
  if (!pos(c.baseline_margin) || c.baseline_margin > 2.0f || !pos(c.baseline_clear_fraction) ||
      c.baseline_clear_fraction > 1.0f)
    return "rollover: baseline_margin not in (0, 2] or baseline_clear_fraction not in (0, 1]";
  return nullptr;
}

/// What the monitor takes from the vehicle parameters.
struct RolloverVehicle {
  float wheelbase_m = 4.0f;                         ///< steer axle to the drive group's centre
  float ltr_gain_prior[observer::kAxleCount] = {};  ///< each axle's LTR per m/s^2 (prior)
  float track_m = 2.0f;                             ///< the semitrailer's track (the baseline's T)
  float design_cg_height_m = 2.0f;                  ///< the semitrailer's design CG height (baseline)
  /// How far behind the tractor the semitrailer's a_y follows it (a lag of d / v): the two
  /// bodies' CG distance. 0: the semitrailer's a_y is the tractor's (no IMU) and its predicted
  /// a_y the tractor's.
  float trailer_lag_distance_m = 0.0f;
  float gravity_mps2 = 9.80665f;
};

/// The priors from the parameters: each axle's quasi-static LTR gain 2 h / (T g) of the body it
/// carries (tractor: axles 1-2, semitrailer: axle 3), times (1 + the roll compliance's share:
/// the body's roll angle m g (h - h_ra) a_y / g / (K_phi - m g (h - h_ra)) shifts the CG by
/// (h - h_ra) phi), K_phi the body's axles' roll stiffness (springs in series with tyres).
inline RolloverVehicle rollover_vehicle(const observer::VehicleParams& p) {
  // In float: double arithmetic is software on a single-precision FPU (flash).
  RolloverVehicle v;
  const float g = p.gravity_mps2 > 0.0 ? static_cast<float>(p.gravity_mps2) : 9.80665f;
  const float h_ra = static_cast<float>(p.roll_axis_height_m);
  v.gravity_mps2 = g;
  v.wheelbase_m = static_cast<float>(p.axle[0].x_m - p.axle[1].x_m);
  if (v.wheelbase_m < 0.0f) v.wheelbase_m = -v.wheelbase_m;
  float k_phi[observer::kAxleCount], s[observer::kAxleCount];
  for (int j = 0; j < observer::kAxleCount; ++j) {
    const float ks = static_cast<float>(p.axle[j].spring_rate_N_per_m), kt = static_cast<float>(p.axle[j].tyre_rate_N_per_m);
    s[j] = static_cast<float>(p.axle[j].half_track_m);
    k_phi[j] = ks > 0.0f && kt > 0.0f ? 2.0f * ks * kt / (ks + kt) * s[j] * s[j] : 0.0f;
  }
  const auto gain = [&](const observer::BodyParams& b, float roll_stiffness, float half_track) {
    const float h = static_cast<float>(b.cg_height_m), arm = h - h_ra;
    const float w_arm = static_cast<float>(b.mass_kg) * g * arm;
    const float compliance = roll_stiffness > w_arm && arm > 0.0f && h > 0.0f ? w_arm * arm / (h * (roll_stiffness - w_arm)) : 0.0f;
    return half_track > 0.0f ? h / (half_track * g) * (1.0f + compliance) : 0.0f;  // 2 h / (T g) (1 + c)
  };
  v.ltr_gain_prior[0] = gain(p.tractor, k_phi[0] + k_phi[1], s[0]);
  v.ltr_gain_prior[1] = gain(p.tractor, k_phi[0] + k_phi[1], s[1]);
  v.ltr_gain_prior[2] = gain(p.semitrailer, k_phi[2], s[2]);
  v.track_m = 2.0f * s[2];
  v.design_cg_height_m = static_cast<float>(p.semitrailer.cg_height_m);
  v.trailer_lag_distance_m = static_cast<float>(p.tractor.cg_x_m - p.semitrailer.cg_x_m);
  if (v.trailer_lag_distance_m < 0.0f) v.trailer_lag_distance_m = -v.trailer_lag_distance_m;
  return v;
}

/// The monitor's inputs at one step. A value that is not finite, or beyond what a truck reaches
/// (|a_y| 20 m/s^2, speed 80 m/s, yaw rate 4 rad/s, steering-wheel angle 32 rad, |LTR| 1.5;
/// the semitrailer's specific force 30 m/s^2), counts as not fresh (the LTRs: loads not valid).
template <typename S>
struct RolloverInputs {
  S axle_ltr[observer::kAxleCount] = {};  ///< the estimated LTR of each axle (+ = load to the right)
  bool loads_valid = false;
  S lateral_accel_mps2 = S(0);            ///< VDC2 (+ = left)
  bool lateral_fresh = false;
  S yaw_rate_radps = S(0);                ///< VDC2 (+ = to the left)
  S steering_wheel_angle_rad = S(0);      ///< VDC2 (+ = to the left)
  bool steering_fresh = false;            ///< yaw rate and steering angle both fresh
  S trailer_lateral_mps2 = S(0);          ///< the semitrailer IMU's specific force along y
  bool trailer_lateral_fresh = false;
  S speed_mps = S(0);                     ///< CCVS
  bool speed_fresh = false;
  S cg_height_m = S(0);                   ///< the baseline's CG height; not positive or finite: the design's
};

/// What the monitor says after a step. Every value is finite; each has its flag.
template <typename S>
struct RolloverState {
  S ltr_predicted = S(0);      ///< the worst axle's LTR at lookahead_s (signed)
  S ltr_peak = S(0);           ///< the horizon's worst LTR (signed)
  S ltr_worst_now = S(0);      ///< the worst axle's estimated LTR now (signed)
  bool ltr_available = false;  ///< ltr_predicted, ltr_peak, ltr_worst_now: from valid loads
  S time_to_rollover_s = S(0);         ///< until the worst |LTR| reaches lift_ltr on the predicted course
  bool has_time_to_rollover = false;  ///< false: none within the horizon, or not available
  std::int8_t level = -1;             ///< 0 none, 1 advisory, 2 warning, 3 imminent; -1 not available
  S recommended_speed_mps = S(0);
  bool recommended_speed_available = false;
  bool baseline_triggered = false;
  bool baseline_available = false;
  S baseline_threshold_mps2 = S(0);
};

/// 1 - exp(-x) for x >= 0 by its (1,1) Pade approximant 2x / (2 + x) (within 0.3 % for x <= 0.2,
/// the filters' usual steps; at most 1): no expf in the firmware image (flash).
template <typename S>
inline S lag_step(S x) {
  if (!(x > S(0))) return S(0);
  const S a = S(2) * x / (S(2) + x);
  return a < S(1) ? a : S(1);
}

/// A level with a rise debounce, a one-level fall after a clear period, and a minimum hold.
class GradedLatch {
 public:
  static constexpr int kMaxLevel = 3;

  /// `raw`: the highest level whose condition holds now; `sticky`: the highest whose condition
  /// holds with the clear margins (>= raw). Returns the level: it rises to the highest level whose
  /// own condition (raw at or above it) has held without a break for rise_debounce_s, each level
  /// timed on its own (a warning that follows an advisory by 20 ms is raised 20 ms after the
  /// advisory, not a whole debounce after it).
  template <typename S>
  int update(int raw, int sticky, S dt, const RolloverConfig& c) {
    const float d = static_cast<float>(dt);
    held_s_ += d;
    int rise_to = level_;
    for (int l = 1; l <= kMaxLevel; ++l) {
      float& since = since_s_[l - 1];
      since = raw >= l ? since + d : 0.0f;
      if (since > 60.0f) since = 60.0f;  // bounded: only "longer than the debounce" matters
      if (l > level_ && since + 1e-6f >= c.rise_debounce_s) rise_to = l;
    }
    if (rise_to > level_) {
      level_ = rise_to;
      held_s_ = 0.0f;
      clear_s_ = 0.0f;
    }
    if (sticky < level_) {
      clear_s_ += d;
      if (clear_s_ + 1e-6f >= c.fall_clear_s && held_s_ + 1e-6f >= c.min_hold_s) {
        --level_;
        held_s_ = 0.0f;
        clear_s_ = 0.0f;
      }
    } else {
      clear_s_ = 0.0f;
    }
    return level_;
  }
  void reset() { *this = GradedLatch{}; }
  int level() const { return level_; }

 private:
  int level_ = 0;
  float since_s_[kMaxLevel] = {};  // how long raw has been at or above each level 1..kMaxLevel
  float clear_s_ = 0.0f, held_s_ = 0.0f;
};

template <typename S>
class RolloverMonitor {
 public:
  static constexpr int kAxles = observer::kAxleCount;

  /// Keeps a reference to `c` (the caller's, which outlives the monitor: RAM on the MCU) and a
  /// copy of `v`.
  RolloverMonitor(const RolloverConfig& c, const RolloverVehicle& v) : c_(c), v_(v) {
    understeer_ = S(c_.understeer_prior_s2pm);
    for (int i = 0; i < kAxles; ++i) {
      const S k0 = std::isfinite(v_.ltr_gain_prior[i]) && v_.ltr_gain_prior[i] > 0.0f ? S(v_.ltr_gain_prior[i]) : S(0.1);
      prior_[i] = k0;
      reset_gain(i);
    }
    steps_ = static_cast<int>(c_.horizon_s / c_.horizon_step_s + 0.5f);
    if (steps_ < 1) steps_ = 1;
    if (steps_ > 400) steps_ = 400;
    const S h = S(c_.horizon_step_s);
    lat_alpha_ = lag_step(h / S(c_.lateral_lag_s));
    roll_alpha_ = lag_step(h / S(c_.roll_lag_s));
    const float d = v_.trailer_lag_distance_m;
    inv_trailer_lag_m_ = std::isfinite(d) && d > 0.0f ? S(1.0f / d) : S(0);
  }

  /// One step of dt_s seconds with `in`; returns state(). `defer_evaluation`: the caller's step
  /// is a busy one (EcuApp: it sends the load burst), so an evaluation of the horizon and the
  /// level that falls due now waits for the next step, unless it already waited one
  /// evaluate_period_s or the loads' validity changed; the filters run either way.
  const RolloverState<S>& step(const RolloverInputs<S>& in, S dt_s, bool defer_evaluation = false) {
    if (!(std::isfinite(dt_s) && dt_s > S(0))) dt_s = S(0);
    if (dt_s > S(1)) dt_s = S(1);  // a longer step is a gap: the lags start again from about now
    RolloverState<S> out;
    // A value outside what a truck can reach (and the J1939 signals carry) counts as stale: a
    // garbage a_y would otherwise stay in the lags for many seconds.
    const auto within = [](S x, S limit) { return std::isfinite(x) && std::abs(x) <= limit; };
    const bool lateral = in.lateral_fresh && within(in.lateral_accel_mps2, S(20));
    if (!lateral) {
      // Nothing fresh to judge by: not available, and no warning held on.
      latch_.reset();
      baseline_.reset();
      started_ = false;
      ay_started_ = false;
      ay_rate_ = S(0);
      eval_s_ = S(0);
      resid_started_ = false;
      sustained_s_ = S(0);
      sustained_sign_ = 0;
      state_ = out;
      return state_;
    }
    const S ay = in.lateral_accel_mps2;
    step_constants(dt_s);
    const bool speed = in.speed_fresh && within(in.speed_mps, S(80)) && in.speed_mps >= S(0);
    const S v = speed ? in.speed_mps : S(0);
    const bool steering = in.steering_fresh && within(in.yaw_rate_radps, S(4)) &&
                          within(in.steering_wheel_angle_rad, S(32)) && speed && v >= S(c_.min_speed_mps);
    const bool trailer = in.trailer_lateral_fresh && within(in.trailer_lateral_mps2, S(30));
    bool loads = in.loads_valid;
    for (int i = 0; i < kAxles; ++i) loads = loads && within(in.axle_ltr[i], S(1.5));
    // The semitrailer's a_y: its IMU's when fresh, else the tractor's a path delay later (a
    // lag of d / v, d the two bodies' CG distance). At 40 km/h it lags the tractor's by 0.4 s.
    // The lag's rate v / d (1 / its time constant) by the cached 1 / d: no division on the tick.
    const S trailer_rate = v >= S(c_.min_speed_mps) ? v * inv_trailer_lag_m_ : S(0);
    if (trailer) as_ = in.trailer_lateral_mps2;
    else if (trailer_rate > S(0) && started_) as_ += lag_step(dt_s * trailer_rate) * (ay - as_);
    else as_ = ay;
    S ay_axle[kAxles];
    for (int i = 0; i < kAxles; ++i) ay_axle[i] = i == kAxles - 1 ? as_ : ay;

    // The roll lags (measured a_y -> a_f) and the steering rate.
    if (!started_) {
      for (int i = 0; i < kAxles; ++i) a_f_[i] = ay_axle[i];
      started_ = true;
    } else {
      for (int i = 0; i < kAxles; ++i) a_f_[i] += k_roll_ * (ay_axle[i] - a_f_[i]);
    }
    const S delta = steering ? in.steering_wheel_angle_rad / S(c_.steering_ratio) : S(0);
    if (steering && steering_started_ && dt_s > S(0)) {
      const S raw = (in.steering_wheel_angle_rad - last_swa_) / dt_s;
      swa_rate_ += k_filter_ * (clamp(raw, S(-20), S(20)) - swa_rate_);
    } else if (!steering) {
      swa_rate_ = S(0);
    }
    steering_started_ = steering;
    last_swa_ = steering ? in.steering_wheel_angle_rad : S(0);
    // How long the steering has kept turning away from the centre at one sign (the trend's reach).
    {
      const bool turning = steering && std::abs(swa_rate_) >= S(c_.quasi_steady_steering_radps) &&
                           swa_rate_ * in.steering_wheel_angle_rad >= S(0);
      const int sign = swa_rate_ >= S(0) ? 1 : -1;
      if (!turning) sustained_s_ = S(0);
      else if (sign == sustained_sign_) sustained_s_ += dt_s;
      else sustained_s_ = dt_s;
      sustained_sign_ = turning ? sign : 0;
      if (sustained_s_ > S(60)) sustained_s_ = S(60);
    }

    // Adaptation in quasi-steady phases: K from the yaw rate, the a_y bias from a_y.
    const S L = S(v_.wheelbase_m);
    {
      if (ay_started_ && dt_s > S(0)) ay_rate_ += k_filter_ * (clamp((ay - last_ay_) / dt_s, S(-50), S(50)) - ay_rate_);
      ay_started_ = true;
      last_ay_ = ay;
    }
    if (steering && std::abs(swa_rate_) < S(c_.quasi_steady_steering_radps) &&
        std::abs(ay_rate_) < S(c_.quasi_steady_lateral_mps3)) {
      const S a = k_adapt_;
      const S r = in.yaw_rate_radps;
      if (std::abs(r) >= S(c_.rec_speed_min_yaw_radps) && r * delta > S(0)) {
        const S k_inst = (v * delta / r - L) / (v * v);
        understeer_ += a * (clamp(k_inst, S(c_.understeer_min_s2pm), S(c_.understeer_max_s2pm)) - understeer_);
        understeer_ = clamp(understeer_, S(c_.understeer_min_s2pm), S(c_.understeer_max_s2pm));
      }
      ay_bias_ += a * (clamp(ay - steady_ay(v, delta), S(-3), S(3)) - ay_bias_);
    }

    // The LTR gains: RLS on (a_f, 1) -> LTR while excited.
    if (loads) {
      for (int i = 0; i < kAxles; ++i)
        if (std::abs(a_f_[i]) >= S(c_.gain_excitation_mps2)) learn(i, a_f_[i], in.axle_ltr[i], dt_s);
      // The complementary filter: what the a_y-driven part k a_f does not explain, low-passed.
      // It starts (and starts again after the loads were not valid) from the learnt offset,
      // what the LTR now was without loads: loads that come back from a wheel hop on a rough
      // road come back with a lumped axle at |LTR| 1 for an instant, which is not a rollover.
      for (int i = 0; i < kAxles; ++i) {
        const S r = in.axle_ltr[i] - k_[i] * a_f_[i];
        if (!resid_started_) resid_[i] = b_[i];
        resid_[i] += k_road_ * (r - resid_[i]);
      }
      resid_started_ = true;
    } else {
      resid_started_ = false;
    }
    // The horizon, the level, the recommended speed and the baseline every evaluate_period_s
    // (the filters above run every step): the horizon is most of the monitor's cost. At once
    // when the loads' validity changes or after a gap in a_y.
    eval_s_ += dt_s;
    const S period = S(c_.evaluate_period_s);
    const bool forced = loads != state_.ltr_available || !state_.baseline_available;
    const bool due = eval_s_ + S(1e-6) >= period;
    // A deferred evaluation runs at the next step: its phase then stays off the busy steps.
    if (!forced && (!due || (defer_evaluation && eval_s_ + S(1e-6) < S(2) * period))) return state_;
    const S dt_eval = eval_s_;
    eval_s_ = S(0);
    // The LTR now that the horizon starts from and the level judges (loads valid: the
    // complementary filter's; else what the learnt model says of the measured a_y).
    S ltr_now[kAxles];
    for (int i = 0; i < kAxles; ++i) ltr_now[i] = k_[i] * a_f_[i] + (loads ? resid_[i] : b_[i]);

    // The horizon.
    const S h = S(c_.horizon_step_s);
    const S swa_trend = steering ? swa_rate_ : S(0);
    S ay_p = ay;
    const S ay_trend = ay_rate_;
    S af_p[kAxles];
    for (int i = 0; i < kAxles; ++i) af_p[i] = a_f_[i];
    // The semitrailer's a_y follows the tractor's predicted one its path delay later: at low
    // speed a lane change's first swing has turned back before the semitrailer's peak.
    S as_p = as_;
    const S trailer_alpha = trailer_rate > S(0) ? lag_step(h * trailer_rate) : S(1);
    int worst_now_axle = 0;
    const S worst_now = worst(ltr_now, worst_now_axle);
    S pred = worst_now, peak = worst_now, prev_abs = std::abs(worst_now);
    int peak_axle = worst_now_axle;
    const S lift = S(c_.lift_ltr);
    bool crossed = std::abs(worst_now) >= lift;
    S ttr = S(0);
    // The steering trend's reach: at least steering_trend_s, longer for a sustained turn-in.
    S trend_s = S(c_.steering_trend_s);
    {
      S sustained = S(c_.sustained_trend_fraction) * sustained_s_;
      if (sustained > S(c_.sustained_trend_max_s)) sustained = S(c_.sustained_trend_max_s);
      if (sustained > trend_s) trend_s = sustained;
    }
    const int look = static_cast<int>(c_.lookahead_s / c_.horizon_step_s + 0.5f);
    for (int n = 1; n <= steps_; ++n) {
      if (steering) {
        const S t = S(n) * h;
        const S t_trend = t < trend_s ? t : trend_s;
        const S d = (in.steering_wheel_angle_rad + swa_trend * t_trend) / S(c_.steering_ratio);
        ay_p += lat_alpha_ * (steady_ay(v, d) + ay_bias_ - ay_p);
      }
      // Without the steering model, the measured a_y's own trend (it knows nothing ahead of a_y,
      // and extrapolated far it overshoots every lane change: bounded short).
      S ay_use = ay_p;
      if (!steering) {
        const S t = S(n) * h;
        ay_use = ay + ay_trend * (t < S(c_.lateral_trend_s) ? t : S(c_.lateral_trend_s));
      }
      S l[kAxles];
      as_p += trailer_alpha * (ay_use - as_p);
      for (int i = 0; i < kAxles; ++i) {
        af_p[i] += roll_alpha_ * ((i == kAxles - 1 ? as_p : ay_use) - af_p[i]);
        l[i] = ltr_now[i] + k_[i] * (af_p[i] - a_f_[i]);
      }
      int axle = 0;
      const S w = worst(l, axle);
      if (n == look) pred = w;
      if (std::abs(w) > std::abs(peak)) {
        peak = w;
        peak_axle = axle;
      }
      if (!crossed && std::abs(w) >= lift) {
        crossed = true;
        const S frac = (lift - prev_abs) / (std::abs(w) - prev_abs);  // > 0: prev_abs < lift <= |w|
        ttr = (S(n - 1) + clamp(frac, S(0), S(1))) * h;
      }
      prev_abs = std::abs(w);
    }
    if (!std::isfinite(pred) || !std::isfinite(peak) || !std::isfinite(ttr)) {
      // Not finite from finite inputs only by overflow: start the learning again.
      for (int i = 0; i < kAxles; ++i) reset_gain(i);
      latch_.reset();
      state_ = out;
      return state_;
    }

    // The level.
    const S lvl_ltr = std::abs(pred) > std::abs(worst_now) ? std::abs(pred) : std::abs(worst_now);
    const auto level_of = [&](S ttr_margin, S ltr_margin) {
      const auto by_ttr = [&](float thr) { return crossed && ttr <= S(thr) + ttr_margin; };
      const auto by_ltr = [&](float thr) { return lvl_ltr >= S(thr) - ltr_margin; };
      if (by_ttr(c_.imminent_ttr_s) || by_ltr(c_.imminent_ltr)) return 3;
      if (by_ttr(c_.warning_ttr_s) || by_ltr(c_.warning_ltr)) return 2;
      if (by_ttr(c_.advisory_ttr_s) || by_ltr(c_.advisory_ltr)) return 1;
      return 0;
    };
    const int raw = level_of(S(0), S(0));
    const int sticky = level_of(S(c_.ttr_clear_margin_s), S(c_.ltr_clear_margin));
    out.level = static_cast<std::int8_t>(latch_.update(raw, sticky, dt_eval, c_));

    out.ltr_available = loads;
    if (loads) {
      int axle = 0;
      out.ltr_predicted = pred;
      out.ltr_peak = peak;
      out.ltr_worst_now = worst(in.axle_ltr, axle);  // the estimate as it is, not filtered
    }
    out.has_time_to_rollover = crossed;
    out.time_to_rollover_s = crossed ? ttr : S(0);

    // The recommended speed on the present path.
    if (steering && std::abs(in.yaw_rate_radps) >= S(c_.rec_speed_min_yaw_radps)) {
      const S s = peak >= S(0) ? S(1) : S(-1);
      const S b = b_[peak_axle];
      const S dyn = s * (peak - b);
      const S room = S(c_.rec_speed_margin) - s * b;
      S rec = S(c_.rec_speed_max_mps);
      if (room <= S(0)) rec = S(0);
      else if (dyn > S(0)) rec = v * std::sqrt(room / dyn);
      out.recommended_speed_mps = clamp(rec, S(0), S(c_.rec_speed_max_mps));
      out.recommended_speed_available = std::isfinite(out.recommended_speed_mps);
      if (!out.recommended_speed_available) out.recommended_speed_mps = S(0);
    }

    // The baseline.
    const S hcg = std::isfinite(in.cg_height_m) && in.cg_height_m > S(0.3) && in.cg_height_m < S(6) ? in.cg_height_m
                                                                                                  : S(v_.design_cg_height_m);
    const S thr = S(c_.baseline_margin) * S(v_.gravity_mps2) * S(v_.track_m) / (S(2) * hcg);
    const bool over = std::abs(ay) >= thr;
    const bool not_clear = std::abs(ay) >= S(c_.baseline_clear_fraction) * thr;
    out.baseline_triggered = baseline_.update(over ? 1 : 0, not_clear ? 1 : 0, dt_eval, c_) > 0;
    out.baseline_available = true;
    out.baseline_threshold_mps2 = thr;
    state_ = out;
    return state_;
  }

  const RolloverState<S>& state() const { return state_; }
  /// The learnt understeer gradient (s^2/m), each axle's LTR gain (per m/s^2) and offset.
  S understeer_s2pm() const { return understeer_; }
  S ltr_gain(int axle) const { return k_[axle]; }
  S ltr_offset(int axle) const { return b_[axle]; }

 private:
  static S clamp(S x, S lo, S hi) { return x < lo ? lo : (x > hi ? hi : x); }

  // The filters' step constants, recomputed only when dt changes.
  void step_constants(S dt) {
    if (dt == constants_dt_) return;
    constants_dt_ = dt;
    k_roll_ = lag_step(dt / S(c_.roll_lag_s));
    k_filter_ = lag_step(dt / S(c_.steering_rate_filter_s));
    k_adapt_ = lag_step(dt / S(c_.understeer_adapt_s));
    k_forget_ = S(1) - lag_step(dt / S(c_.gain_forget_s));
    k_road_ = c_.road_filter_s > 0.0f ? lag_step(dt / S(c_.road_filter_s)) : S(1);
  }

  S steady_ay(S v, S delta) const {
    const S den = S(v_.wheelbase_m) + understeer_ * v * v;
    return den > S(0.1) ? v * v * delta / den : S(0);
  }

  static S worst(const S* l, int& axle) {
    S w = l[0];
    axle = 0;
    for (int i = 1; i < kAxles; ++i)
      if (std::abs(l[i]) > std::abs(w)) {
        w = l[i];
        axle = i;
      }
    return w;
  }

  void reset_gain(int i) {
    k_[i] = prior_[i];
    b_[i] = S(0);
    // The prior's uncertainty: half the gain, and an LTR offset of 0.1.
    p_[i][0] = S(0.25) * prior_[i] * prior_[i];
    p_[i][1] = S(0);
    p_[i][2] = S(0.01);
  }

  // Scalar-output RLS on theta = (k, b), phi = (a, 1), forgetting lambda = exp(-dt / T).
  void learn(int i, S a, S y, S dt) {
    static_cast<void>(dt);
    const S lambda = k_forget_;
    S& p00 = p_[i][0];
    S& p01 = p_[i][1];
    S& p11 = p_[i][2];
    const S pa0 = p00 * a + p01, pa1 = p01 * a + p11;  // P phi
    const S den = lambda + a * pa0 + pa1;
    if (!(den > S(0))) return;
    const S g0 = pa0 / den, g1 = pa1 / den;
    const S e = y - (k_[i] * a + b_[i]);
    k_[i] = clamp(k_[i] + g0 * e, S(c_.gain_min_fraction) * prior_[i], S(c_.gain_max_fraction) * prior_[i]);
    b_[i] = clamp(b_[i] + g1 * e, S(-0.5), S(0.5));
    const S n00 = (p00 - g0 * pa0) / lambda, n01 = (p01 - g0 * pa1) / lambda, n11 = (p11 - g1 * pa1) / lambda;
    // Bounded: no wind-up of the covariance (at most the prior's).
    const S max00 = S(0.25) * prior_[i] * prior_[i], max11 = S(0.01);
    p00 = clamp(n00, S(0), max00);
    p11 = clamp(n11, S(0), max11);
    const S lim = std::sqrt(p00 * p11);
    p01 = clamp(n01, -lim, lim);
    if (!std::isfinite(k_[i]) || !std::isfinite(b_[i]) || !std::isfinite(p00)) reset_gain(i);
  }

  const RolloverConfig& c_;
  RolloverVehicle v_;
  S prior_[kAxles] = {};
  S k_[kAxles] = {}, b_[kAxles] = {};
  S p_[kAxles][3] = {};
  S a_f_[kAxles] = {};
  S understeer_ = S(0), ay_bias_ = S(0);
  S as_ = S(0);  // the semitrailer's a_y: measured, or modelled from the tractor's
  S inv_trailer_lag_m_ = S(0);  // 1 / trailer_lag_distance_m (0: no path lag)
  S swa_rate_ = S(0), last_swa_ = S(0), ay_rate_ = S(0), last_ay_ = S(0);
  S lat_alpha_ = S(0), roll_alpha_ = S(0);
  S constants_dt_ = S(-1), k_roll_ = S(0), k_filter_ = S(0), k_adapt_ = S(0), k_forget_ = S(1), k_road_ = S(1);
  S resid_[kAxles] = {};  // the complementary filter's low-passed residual LTR per axle
  S sustained_s_ = S(0);  // how long the steering has kept turning away from the centre
  int sustained_sign_ = 0;
  S eval_s_ = S(0);
  int steps_ = 1;
  bool started_ = false, steering_started_ = false, ay_started_ = false, resid_started_ = false;
  GradedLatch latch_, baseline_;
  RolloverState<S> state_;
};

}  // namespace wheelload::app
