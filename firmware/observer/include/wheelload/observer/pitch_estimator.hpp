#pragma once
/// Wheel-load estimators on the model with pitch (generated/pitch_model.hpp) from the sensors a
/// truck has (docs/sensors.md): twelve ride heights, the tractor IMU's roll and pitch rates and
/// vertical specific force, optionally the semitrailer IMU's; the road under each wheel and the
/// path's lateral and longitudinal specific force as inputs. docs/model.md section 14.
///
/// State x = [q; q'] (24) of the model with pitch. The model is linear with constant
/// coefficients, so its discrete form x+ = Phi x + Gamma u over one tick and the measurement
/// y = C x + D u are formed once, at construction, and the steady-state gain K of the Kalman
/// filter for the sensors' schedule (each measurement group at its own period, the Riccati
/// recursion iterated over the groups' hyperperiod until every group's gain repeats from cycle to
/// cycle; docs/model.md "Multi-rate, time-stamped corrections") is found there: an extended Kalman filter of this model would linearise to the same matrices at
/// every state, so the steady-state filter is that EKF at a fraction of its cost. The
/// covariance it converges to also gives the one-sigma band of each load and the innovation
/// covariance S the integrity monitor (integrity_monitor.hpp) whitens the innovations with.
///
/// Two corrections are selectable (PitchCorrection):
///  - kKalman: x += K (y - C x - D u), the steady-state EKF;
///  - kSlidingMode: the seed's observer carried to a partly measured state, Walcott and Zak's
///    form x^' = f(x^, u) + L sw(y - C x^): the same injection directions L = K, but each
///    innovation passes the seed's switching function with its boundary layer set at
///    `boundary_sigmas` innovation sigmas (sat, or the seed's pure sign): linear, so identical to
///    the Kalman filter, inside the layer; a bounded injection outside it.
///
/// Time-stamped measurements: a sample describes the truck d ticks ago (its instant, which the
/// caller knows from the frame's receive time and the sensor's latency); the estimator keeps the
/// measurement it predicted at each of the last kMaxLatencyTicks ticks, compares the sample with
/// the prediction for its instant and corrects the present with Phi^d K (the delayed-state form):
/// the correction K nu at the instant is propagated d steps, the stored predictions from the
/// instant on taking its effect at their own times (so that samples at a higher rate than their
/// latency, several in flight at once, are each compared with the right prediction). A sample
/// older than the history or from the future is not used (correct_at says which).
///
/// Payload (issue 15): three more states carry what the semitrailer's payload adds to the design
/// payload as constant generalised forces on the semitrailer body (its weight on the heave, its
/// lateral offset's moment on the roll, its longitudinal offset's moment on the pitch), random
/// walks the ride heights' static part makes observable (docs/model.md section 15). The loads
/// then carry the payload's static loads through the state, and static_loads_N() gives them.
///
/// Contract: fixed-size storage only; no heap, no exceptions, no clock (time is the tick count
/// the caller steps); never returns a non-finite estimate (a step that would make one restarts
/// the state and says so).
#include <algorithm>
#include <iterator>
#include <type_traits>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "wheelload/observer/generated/pitch_model.hpp"
#include "wheelload/observer/load_estimator.hpp"
#include "wheelload/observer/sliding_mode_observer.hpp"
#include "wheelload/observer/truck_sensor_geometry.hpp"

// Cortex-M with a single-precision FPU (GCC): PitchEstimator<float>'s walk through the history
// runs its product with Phi in an assembly kernel (propagate()).
#if defined(__GNUC__) && !defined(__clang__) && defined(__arm__) && defined(__thumb2__) && defined(__ARM_FP) && \
    ((__ARM_FP & 4) != 0)
#define WHEELLOAD_VFP_PHI_KERNEL 1
#endif

// The design's two steps each keep their own large temporaries: not inlined into one frame.
#if defined(__GNUC__)
#define WHEELLOAD_NOINLINE __attribute__((noinline))
#else
#define WHEELLOAD_NOINLINE
#endif

namespace wheelload::observer {

/// The measurement vector of the truck's sensor set, as the estimator sees it.
namespace pitch_meas {
inline constexpr int kExtension0 = 0;    ///< 0..5: each lumped wheel station's suspension extension (m)
inline constexpr int kTractorRollRate = 6;   ///< rad/s, + left side up
inline constexpr int kTractorPitchRate = 7;  ///< rad/s, + nose down
inline constexpr int kTractorVertical = 8;   ///< vertical specific force minus g (m/s^2)
inline constexpr int kTrailerRollRate = 9;
inline constexpr int kTrailerPitchRate = 10;
inline constexpr int kTrailerVertical = 11;
inline constexpr int kCount = 12;
/// The groups that arrive (and are corrected with) separately, one per sensor message: the ride
/// heights (WL_RIDE_HEIGHT_A/B/C, one sample), the tractor's rates (ARI), its vertical specific
/// force (ACCS), the semitrailer IMU. kTractorImu* spans ARI and ACCS together.
inline constexpr int kRideHeightFirst = 0, kRideHeightCount = 6;
inline constexpr int kTractorRateFirst = 6, kTractorRateCount = 2;
inline constexpr int kTractorAccelFirst = 8, kTractorAccelCount = 1;
inline constexpr int kTractorImuFirst = 6, kTractorImuCount = 3;
inline constexpr int kTrailerImuFirst = 9, kTrailerImuCount = 3;
}  // namespace pitch_meas

/// Index of the model's coordinates (generated/pitch_model.hpp).
namespace pitch_coord {
inline constexpr int kTractorHeave = 0, kTractorRoll = 1, kTractorPitch = 2;
inline constexpr int kTrailerHeave = 3, kTrailerRoll = 4, kTrailerPitch = 5;
inline constexpr int kWheel0 = 6;
}  // namespace pitch_coord

/// The payload states, after [q; q'] (PitchEstimator::kPayload0 + k): generalised forces on the
/// semitrailer's coordinates beyond the design payload's.
namespace payload_state {
inline constexpr int kHeaveForce = 0;   ///< N on the semitrailer's heave (+ up: a heavier payload is negative)
inline constexpr int kRollMoment = 1;   ///< N m on its roll (+ lifts the left side: a load to the left is negative)
inline constexpr int kPitchMoment = 2;  ///< N m on its pitch (+ nose down: a load ahead of its CG is positive)
inline constexpr int kCount = 3;
}  // namespace payload_state

enum class PitchCorrection : std::uint8_t { kKalman, kSlidingMode };

/// Tuning and the sensors' noise. Process noise: white accelerations on the coordinates (what
/// the linear model leaves out: progressive springs, bump/rebound damping, the road's error).
struct PitchEstimatorTuning {
  double tick_s = 1e-3;               ///< prediction step
  /// Each group's sample period in ticks (the gain is designed for this schedule; samples that
  /// come at other instants are still used at their time, at some cost in optimality). The
  /// defaults: the j1939-500k bus profile at 1 kHz (ride heights and ARI 100 Hz, ACCS and the
  /// semitrailer IMU 50 Hz). Their least common multiple (the hyperperiod) must not exceed
  /// kMaxHyperperiodTicks.
  std::uint16_t ride_height_period_ticks = 10;
  std::uint16_t tractor_rate_period_ticks = 10;
  std::uint16_t tractor_accel_period_ticks = 20;
  std::uint16_t trailer_imu_period_ticks = 20;
  /// The nominal age of a sample when it is corrected with (correct() without a delay uses it).
  std::uint16_t ride_height_latency_ticks = 10;
  std::uint16_t imu_latency_ticks = 5;  ///< ARI, ACCS and the semitrailer IMU
  bool semitrailer_imu = true;        ///< the optional semitrailer IMU is fitted and used
  // Measurement noise (one sigma).
  double ride_height_sigma_m = 3e-4;  ///< each of the 12 sensors
  double gyro_sigma_radps = 1.75e-3;
  double accel_sigma_mps2 = 0.02;
  // Process noise: acceleration spectral densities, (m/s^2)^2 / Hz and (rad/s^2)^2 / Hz.
  double body_heave_psd = 0.5;
  double body_angle_psd = 0.05;
  double wheel_psd = 400.0;
  /// Predict with the progressive springs of VehicleParams (at their spacing) on top of
  /// the linear model (the gain stays the linear model's: a constant-gain extended filter).
  bool nonlinear_suspension = true;
  /// Predict the dampers' bump/rebound asymmetry too (from the estimated extension rate): under
  /// vibration it packs the suspension down, a mean compression a payload estimate would
  /// otherwise take for weight.
  bool asymmetric_dampers = true;
  PitchCorrection correction = PitchCorrection::kKalman;
  SwitchFunction switching = SwitchFunction::kSaturation;
  double boundary_sigmas = 3.0;       ///< sliding mode: boundary layer in innovation sigmas
  /// Upper bound on the schedule's time the Riccati recursion may run through, in units of
  /// 10 ms (the reference truck converges in some 5 s of it with the payload states, whose slow
  /// random walks take the longest, whatever the sensors' rates); a design that has not
  /// converged by then is refused.
  std::uint16_t riccati_iterations = 3000;
  /// Estimate the payload (issue 15): random walks of these densities on the payload states,
  /// N^2/s and (N m)^2/s; false keeps the design payload (the states stay 0).
  bool estimate_payload = true;
  double payload_force_psd = 1e6;
  double payload_moment_psd = 1e7;
};

/// The road under each lumped group's real axles beyond its mean: sum over the group's axles
/// and both sides of (axle offset from the group centre, m) x (road height, m), and its rate.
template <typename S>
struct AxleGroupRoad {
  S moment_m2[kAxleCount] = {S(0), S(0), S(0)};
  S moment_rate_m2ps[kAxleCount] = {S(0), S(0), S(0)};
};

/// The road under each real axle's two sides (real axles front to back, left before right), and
/// its rate: what makes a group's axles move apart.
template <typename S>
struct RealAxleRoad {
  S road_m[kRideHeightCount] = {};
  S rate_mps[kRideHeightCount] = {};
};

template <typename S>
class PitchEstimator {
 public:
  static constexpr int kDof = generated::kPitchDof;
  static constexpr int kPayload0 = 2 * kDof;
  static constexpr int kStates = 2 * kDof + payload_state::kCount;
  static constexpr int kInputs = generated::kPitchInputs;
  static constexpr int kMeas = pitch_meas::kCount;
  static constexpr int kMaxLatencyTicks = 16;
  static constexpr int kHistory = kMaxLatencyTicks + 1;
  using State = Eigen::Matrix<S, kStates, 1>;
  using Input = Eigen::Matrix<S, kInputs, 1>;
  using Meas = Eigen::Matrix<S, kMeas, 1>;
  using StateMatrix = Eigen::Matrix<S, kStates, kStates>;
  using PayloadVector = Eigen::Matrix<S, payload_state::kCount, 1>;

  /// Design happens here (a few hundred thousand multiply-adds per Riccati iteration set; a
  /// fraction of a second on a Cortex-M4F at start-up). design_ok() says whether the Riccati
  /// recursion converged to a finite gain; if not, the estimator never reports valid loads.
  PitchEstimator(const VehicleParams& vp, const generated::PitchExtraParams& extra, const TruckSensorGeometry& geo,
                 const PitchEstimatorTuning& tuning)
      : tuning_(tuning), geo_(geo) {
    design(vp, extra);
    riccati();
    reset();
  }

  /// Starts from the static equilibrium (q = q' = 0), forgetting the measurement history.
  void reset() {
    x_.setZero();
    for (int k = 0; k < kRideHeightCount; ++k) dev_m_[k] = dev_rate_mps_[k] = S(0);
    for (int k = 0; k < kHistory; ++k) history_[k].setZero();
    head_ = 0;
    filled_ = 0;
    pending_age_ = -1;
  }

  /// One prediction tick with the inputs u (road, road rate, lateral and longitudinal specific
  /// force). Returns false (state untouched) on a non-finite input.
  bool predict(const Input& u, const AxleGroupRoad<S>& group_road = AxleGroupRoad<S>{},
               const RealAxleRoad<S>* real_road = nullptr) {
    settle();
    if (!u.allFinite()) return false;
    if (real_road != nullptr && tuning_.nonlinear_suspension) step_axle_deviations(u, *real_road);
    Eigen::Matrix<S, 2 * kAxleCount, 1> g;
    for (int j = 0; j < kAxleCount; ++j) {
      g[j] = group_road.moment_m2[j];
      g[kAxleCount + j] = group_road.moment_rate_m2ps[j];
    }
    if (!g.allFinite()) return false;
    // The payload beyond the design's also feels the path's accelerations: its share of the
    // semitrailer body's inertial loads (as if it sat at the body's CG).
    const S extra_mass_share = -x_[kPayload0 + payload_state::kHeaveForce] / trailer_weight_N_;
    const PayloadVector inertial =
        extra_mass_share * (trailer_inertial_q_.col(0) * u[12] + trailer_inertial_q_.col(1) * u[13]);
    // next = Phi x + Gamma u + Gamma_g g (+ Gamma_s n) + Gamma_w w, one running sum per state.
    State phi_x = x_;
    propagate(phi_x);
    S acc[kStates];
    for (int i = 0; i < kStates; ++i) acc[i] = phi_x[i];
    add_columns(acc, gamma_, u);
    add_columns(acc, gamma_group_, g);
    if (tuning_.nonlinear_suspension) add_columns(acc, gamma_susp_, suspension_nonlinearity_N());
    add_columns(acc, gamma_payload_, inertial);
    State next;
    for (int i = 0; i < kStates; ++i) next[i] = acc[i];
    if (!next.allFinite()) {
      reset();
      ++resets_;
      return false;
    }
    x_ = next;
    u_ = u;
    head_ = (head_ + 1) % kHistory;
    history_[head_] = measurement_of(x_) + d_.lazyProduct(u_);  // what the sensors should read now
    if (filled_ < kHistory) ++filled_;
    return true;
  }

  /// The measurement groups, each arriving in its own frames at its own rate and corrected on
  /// its own (sequentially: independent noise blocks). kTractorImu is not a group of its own:
  /// correct() takes it for kTractorRates then kTractorAccel (ARI and ACCS at the same instant).
  enum Group : std::uint8_t { kRideHeights = 0, kTractorRates = 1, kTractorAccel = 2, kTrailerImu = 3, kTractorImu = 4 };
  static constexpr int kGroupCount = 4;
  /// The longest schedule the gain design iterates over (ticks; 1 s at 1 kHz): its cost at
  /// start-up grows with hyperperiod / gcd of the periods (one covariance propagation each).
  static constexpr int kMaxHyperperiodTicks = 1000;
  static constexpr int group_first(int g) {
    return g == kRideHeights    ? pitch_meas::kRideHeightFirst
           : g == kTractorRates ? pitch_meas::kTractorRateFirst
           : g == kTractorAccel ? pitch_meas::kTractorAccelFirst
           : g == kTrailerImu   ? pitch_meas::kTrailerImuFirst
                                : pitch_meas::kTractorImuFirst;
  }
  static constexpr int group_count(int g) {
    return g == kRideHeights    ? pitch_meas::kRideHeightCount
           : g == kTractorRates ? pitch_meas::kTractorRateCount
           : g == kTractorAccel ? pitch_meas::kTractorAccelCount
           : g == kTrailerImu   ? pitch_meas::kTrailerImuCount
                                : pitch_meas::kTractorImuCount;
  }
  /// A group's sample period and nominal latency in ticks (the tuning's).
  int group_period_ticks(int g) const {
    return g == kRideHeights ? tuning_.ride_height_period_ticks
                             : (g == kTractorRates ? tuning_.tractor_rate_period_ticks
                                                   : (g == kTractorAccel ? tuning_.tractor_accel_period_ticks
                                                                         : tuning_.trailer_imu_period_ticks));
  }
  int group_latency_ticks(int g) const {
    return g == kRideHeights ? tuning_.ride_height_latency_ticks : tuning_.imu_latency_ticks;
  }
  /// The schedule's hyperperiod (ticks) the gains were designed over; 0 when the periods were
  /// refused (a period of 0, or a hyperperiod above kMaxHyperperiodTicks).
  int hyperperiod_ticks() const { return hyperperiod_ticks_; }

  /// What correct_at() did with a sample.
  enum class SampleUse : std::uint8_t {
    kCorrected,  ///< used
    kNotUsed,    ///< not finite, the group not fitted, no design, or the history not yet that long
    kTooOld,     ///< older than the history (kMaxLatencyTicks): dropped
    kFuture,     ///< an instant after the present (delay < 0): dropped
  };

  /// Corrects with one group's sample in y (the group's entries; the others are not read), which
  /// describes the truck `delay_ticks` ticks before the present (the last predict()): compared
  /// with the prediction for that instant, the correction Phi^d K nu is added to the present
  /// (cost: d products of Phi with a state vector). defer_correction_at() then settle().
  /// Writes the group's whitened innovation (unit variance per entry while the model holds) into
  /// whitened. Nothing changes unless it returns kCorrected.
  SampleUse correct_at(Group group, const Meas& y, int delay_ticks, Meas& whitened) {
    const SampleUse use = defer_correction_at(group, y, delay_ticks, whitened);
    settle();
    return use;
  }

  /// correct_at() for a caller with several samples in one tick: the same corrections in the
  /// same order (each sample compared with the prediction the corrections before it left for its
  /// instant), but the walk that carries them to the present is shared: the samples of a tick
  /// cost the oldest one's delay in products of Phi, not the sum of their delays. The present
  /// state takes them at settle() (predict() settles first); until then state(), loads() and
  /// predicted_measurement() are those before the deferred corrections, payload_forces() and
  /// static_loads_N() those after (the payload states are random walks: a correction's part in
  /// them is the same at the present as at its instant).
  SampleUse defer_correction_at(Group group, const Meas& y, int delay_ticks, Meas& whitened) {
    if (group == kTractorImu) {
      const SampleUse a = defer_correction_at(kTractorRates, y, delay_ticks, whitened);
      const SampleUse b = defer_correction_at(kTractorAccel, y, delay_ticks, whitened);
      return a == SampleUse::kCorrected || b == SampleUse::kCorrected ? SampleUse::kCorrected : a;
    }
    if (delay_ticks < 0) return SampleUse::kFuture;
    if (delay_ticks > kMaxLatencyTicks) return SampleUse::kTooOld;
    const int first = group_first(group), count = group_count(group);
    if (!design_ok_ || delay_ticks >= filled_ || (group == kTrailerImu && !tuning_.semitrailer_imu)) return SampleUse::kNotUsed;
    for (int i = first; i < first + count; ++i)
      if (!std::isfinite(y[i])) return SampleUse::kNotUsed;
    // The stored predictions from the pending correction's instant on hold its effect; a sample
    // younger than that instant needs the walk carried down to its own first.
    if (pending_age_ > delay_ticks) walk_pending_to(delay_ticks);
    const int idx = entry(delay_ticks);
    Meas nu = Meas::Zero();
    for (int i = first; i < first + count; ++i) nu[i] = y[i] - history_[idx][i];
    // The correction at the sample's instant, K nu, propagated to the present step by step:
    // Phi^d K nu. On the way, each stored prediction from the instant on takes the correction's
    // effect at its own time (C Phi^k K nu), so that a later sample of any group is compared
    // with the prediction this correction made for its instant; older ones take the effect at
    // the instant (first order: their own correction comes later).
    State dx = State::Zero();
    for (int i = first; i < first + count; ++i) {
      const S injected = tuning_.correction == PitchCorrection::kSlidingMode ? switched(nu[i], boundary_[i]) : nu[i];
      dx += gain_.col(i) * injected;
    }
    if (payload_held_) dx.template tail<payload_state::kCount>().setZero();
    {
      const Meas dy0 = measurement_of(dx);
      const int end = filled_ < kHistory ? filled_ : kHistory;
      int slot = entry(delay_ticks);
      for (int k = delay_ticks; k < end; ++k) {
        S* h = history_[slot].data();
        for (int i = 0; i < kMeas; ++i) h[i] += dy0[i];
        slot = slot == 0 ? kHistory - 1 : slot - 1;
      }
    }
    // Joined to the pending correction at its instant; a sample older than it walks its own
    // correction down to there first.
    if (pending_age_ < 0) {
      pending_ = dx;
      pending_age_ = delay_ticks;
    } else {
      for (int k = delay_ticks - 1; k >= pending_age_; --k) {
        propagate(dx);
        history_[entry(k)] += measurement_of(dx);
      }
      pending_ += dx;
    }
    whiten(nu, first, count, whitened);
    if (!pending_.allFinite()) {
      reset();
      ++resets_;
      return SampleUse::kNotUsed;
    }
    return SampleUse::kCorrected;
  }

  /// Carries the corrections defer_correction_at() left to the present state (nothing when there
  /// are none). Restarts the state (resets()) if that made it non-finite.
  void settle() {
    if (pending_age_ < 0) return;
    walk_pending_to(0);
    x_ += pending_;
    pending_age_ = -1;
    if (!x_.allFinite()) {
      reset();
      ++resets_;
    }
  }

  /// correct_at() at the group's nominal latency (tuning): true when the sample was used.
  bool correct(Group group, const Meas& y, Meas& whitened) {
    const int latency = group_latency_ticks(group == kTractorImu ? kTractorRates : group);
    return correct_at(group, y, latency, whitened) == SampleUse::kCorrected;
  }

  /// Loads and LTRs of the present state under the inputs of the last tick, with each wheel's
  /// one-sigma band from the filter's covariance (load_sigma_N; the caller adds what the
  /// covariance cannot know, such as parameter uncertainty).
  LoadEstimate<S> loads() const {
    LoadEstimate<S> out;
    S left = S(0), right = S(0);
    const WheelVector<S> st = static_loads_N();
    for (int i = 0; i < kWheelCount; ++i) {
      // The load transfer the path's accelerations make directly (through the roll centres, not
      // the springs) grows with the axle's load: scaled by the estimated over the design statics.
      const int j = axle_of(i);
      const S axle_scale = (st[2 * j] + st[2 * j + 1]) / (load_static_N_[2 * j] + load_static_N_[2 * j + 1]);
      S f = load_static_N_[i] + load_x_.row(i).dot(x_) + load_u_.row(i).template head<12>().dot(u_.template head<12>()) +
            axle_scale * load_u_.row(i).template tail<2>().dot(u_.template tail<2>());
      if (!(f > S(0))) f = S(0);  // a lifted wheel carries nothing; the linear model would go negative
      out.load_N[i] = f;
      out.load_sigma_N[i] = load_sigma_N_[i];
      (side_sign(i) > 0 ? left : right) += f;
    }
    for (int j = 0; j < kAxleCount; ++j) out.axle_ltr[j] = load_transfer_ratio(out.load_N[2 * j], out.load_N[2 * j + 1]);
    out.vehicle_ltr = load_transfer_ratio(left, right);
    return out;
  }

  /// The lumped measurement of the twelve ride heights (real axles front to back, left before
  /// right): each group's mean extension per side, its left-right difference carried from the
  /// springs' spacing out to the track (the model's stations sit at the track). Writes y[0..6).
  void lump_ride_heights(const S (&ride_height_m)[kRideHeightCount], Meas& y) const {
    S sum[kWheelCount] = {S(0), S(0), S(0), S(0), S(0), S(0)};
    for (int a = 0; a < kRealAxleCount; ++a) {
      const int j = group_of_real_axle(geo_, a);
      sum[2 * j] += ride_height_m[2 * a];
      sum[2 * j + 1] += ride_height_m[2 * a + 1];
    }
    for (int j = 0; j < kAxleCount; ++j) {
      const S n = S(geo_.axles_in_group[j]);
      const S mean = (sum[2 * j] + sum[2 * j + 1]) / (S(2) * n);
      const S half_diff = (sum[2 * j] - sum[2 * j + 1]) / (S(2) * n);
      y[2 * j] = mean + track_over_spring_[j] * half_diff;
      y[2 * j + 1] = mean - track_over_spring_[j] * half_diff;
    }
  }

  /// The estimated suspension extension of lumped wheel station i (m, + = rebound) and its rate.
  S extension_m(int i) const { return extension_of(i, x_); }
  S extension_rate_mps(int i) const { return c_.row(i).template head<kDof>().dot(x_.template segment<kDof>(kDof)); }

  /// The payload states (payload_state): generalised forces beyond the design payload's.
  PayloadVector payload_forces() const {
    if (pending_age_ < 0) return x_.template tail<payload_state::kCount>();
    return x_.template tail<payload_state::kCount>() + pending_.template tail<payload_state::kCount>();
  }
  /// The static tyre load of each lumped station with the estimated payload (the design's
  /// statics plus the payload states' static response): what an axle weighs.
  WheelVector<S> static_loads_N() const { return load_static_N_ + static_load_w_ * payload_forces(); }
  /// Each lumped station's static extension (m, from the design ride height) with payload forces w.
  WheelVector<S> static_extension_m(const PayloadVector& w) const { return static_ext_w_ * w; }
  /// The payload forces that explain lumped ride heights y[0..6) (m, from the design ride height)
  /// best as static deflections (least squares over the six): a first guess at a (re)start.
  PayloadVector payload_from_static(const Meas& y) const {
    WheelVector<S> e;
    for (int i = 0; i < kWheelCount; ++i) e[i] = y[i];
    const PayloadVector b = static_ext_w_.transpose() * e;
    Eigen::Matrix<S, 3, 3> n = static_ext_w_.transpose() * static_ext_w_;
    return solve3(n, b);
  }
  /// Restarts at the static equilibrium under payload forces w (the payload states w, q at its
  /// static response, q' = 0), forgetting the measurement history.
  void reset_to_static(const PayloadVector& w) {
    reset();
    if (!w.allFinite()) return;
    x_.template head<kDof>() = static_q_w_ * w;
    x_.template tail<payload_state::kCount>() = w;
  }
  /// Holds the payload states (corrections leave them) while `held`: a payload weighed at
  /// standstill stays while the truck drives, where the suspension's packing down under the
  /// road's vibration would pull it (docs/calibration.md "Payload").
  void hold_payload(bool held) { payload_held_ = held; }
  bool payload_held() const { return payload_held_; }
  /// The semitrailer's design weight (N) whose change kHeaveForce carries.
  S trailer_weight_N() const { return trailer_weight_N_; }
  const State& state() const { return x_; }
  /// What the sensors should read now (C x + D u after the last predict(), corrections included).
  const Meas& predicted_measurement() const { return history_[head_]; }
  bool design_ok() const { return design_ok_; }
  /// Cycles of the schedule (hyperperiod_ticks()) the Riccati recursion ran to converge.
  int riccati_iterations_used() const { return riccati_used_; }
  std::uint32_t resets() const { return resets_; }
  const PitchEstimatorTuning& tuning() const { return tuning_; }
  /// The steady-state innovation sigma of each measurement (before an update).
  S innovation_sigma(int i) const { return innovation_sigma_[i]; }
  /// The static tyre load of each lumped wheel station (the model's statics).
  S static_load_N(int i) const { return load_static_N_[i]; }

 private:
  // v <- Phi v. The payload states' rows of Phi are the identity's (random walks: nothing drives
  // them), so only the other rows are multiplied (phi_rows_ says how many: all if the design
  // found otherwise).
  void propagate(State& v) const {
#if defined(WHEELLOAD_VFP_PHI_KERNEL)
    if constexpr (std::is_same<S, float>::value && kPayload0 == 24 && kStates == 27) {
      if (phi_rows_ == kPayload0) {
        vfp_phi24_times_in_place(phi_.data(), v.data());
        return;
      }
    }
#endif
    if (phi_rows_ == kPayload0) {
      times_in_place<kPayload0>(phi_, v);
    } else {
      times_in_place<kStates>(phi_, v);
    }
  }
#if defined(WHEELLOAD_VFP_PHI_KERNEL)
  // v[0..24) <- the first 24 rows of the 27 x 27 column-major m times v (the payload rows are
  // the identity's: v[24..27) stays). The 24 running sums in s0-s23, each column's entries
  // loaded seven at a time (vldmia): 32 instructions a column where the C++ loop takes about 50.
  // Same operations in the same order as times_in_place (a product, then fused multiply-adds
  // column by column), so the same result.
  static void vfp_phi24_times_in_place(const float* m, float* v) {
    const float* c = m;
    const float* x = v;
    float* out = v;
    int columns = 26;
    asm volatile(
        "vldmia %[x]!, {s24}\n\t"
        "vldmia %[c]!, {s25-s31}\n\t"
        "vmul.f32 s0, s25, s24\n\t"
        "vmul.f32 s1, s26, s24\n\t"
        "vmul.f32 s2, s27, s24\n\t"
        "vmul.f32 s3, s28, s24\n\t"
        "vmul.f32 s4, s29, s24\n\t"
        "vmul.f32 s5, s30, s24\n\t"
        "vmul.f32 s6, s31, s24\n\t"
        "vldmia %[c]!, {s25-s31}\n\t"
        "vmul.f32 s7, s25, s24\n\t"
        "vmul.f32 s8, s26, s24\n\t"
        "vmul.f32 s9, s27, s24\n\t"
        "vmul.f32 s10, s28, s24\n\t"
        "vmul.f32 s11, s29, s24\n\t"
        "vmul.f32 s12, s30, s24\n\t"
        "vmul.f32 s13, s31, s24\n\t"
        "vldmia %[c]!, {s25-s31}\n\t"
        "vmul.f32 s14, s25, s24\n\t"
        "vmul.f32 s15, s26, s24\n\t"
        "vmul.f32 s16, s27, s24\n\t"
        "vmul.f32 s17, s28, s24\n\t"
        "vmul.f32 s18, s29, s24\n\t"
        "vmul.f32 s19, s30, s24\n\t"
        "vmul.f32 s20, s31, s24\n\t"
        "vldmia %[c]!, {s25-s27}\n\t"
        "vmul.f32 s21, s25, s24\n\t"
        "vmul.f32 s22, s26, s24\n\t"
        "vmul.f32 s23, s27, s24\n\t"
        "add %[c], %[c], #12\n\t"
        "1:\n\t"
        "vldmia %[x]!, {s24}\n\t"
        "vldmia %[c]!, {s25-s31}\n\t"
        "vfma.f32 s0, s25, s24\n\t"
        "vfma.f32 s1, s26, s24\n\t"
        "vfma.f32 s2, s27, s24\n\t"
        "vfma.f32 s3, s28, s24\n\t"
        "vfma.f32 s4, s29, s24\n\t"
        "vfma.f32 s5, s30, s24\n\t"
        "vfma.f32 s6, s31, s24\n\t"
        "vldmia %[c]!, {s25-s31}\n\t"
        "vfma.f32 s7, s25, s24\n\t"
        "vfma.f32 s8, s26, s24\n\t"
        "vfma.f32 s9, s27, s24\n\t"
        "vfma.f32 s10, s28, s24\n\t"
        "vfma.f32 s11, s29, s24\n\t"
        "vfma.f32 s12, s30, s24\n\t"
        "vfma.f32 s13, s31, s24\n\t"
        "vldmia %[c]!, {s25-s31}\n\t"
        "vfma.f32 s14, s25, s24\n\t"
        "vfma.f32 s15, s26, s24\n\t"
        "vfma.f32 s16, s27, s24\n\t"
        "vfma.f32 s17, s28, s24\n\t"
        "vfma.f32 s18, s29, s24\n\t"
        "vfma.f32 s19, s30, s24\n\t"
        "vfma.f32 s20, s31, s24\n\t"
        "vldmia %[c]!, {s25-s27}\n\t"
        "vfma.f32 s21, s25, s24\n\t"
        "vfma.f32 s22, s26, s24\n\t"
        "vfma.f32 s23, s27, s24\n\t"
        "add %[c], %[c], #12\n\t"
        "subs %[n], %[n], #1\n\t"
        "bne 1b\n\t"
        "vstmia %[out], {s0-s23}\n\t"
        // out in-out too: as an input it could share x's register (both start as v).
        : [c] "+r"(c), [x] "+r"(x), [n] "+r"(columns), [out] "+r"(out)
        :
        : "cc", "memory", "s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "s9", "s10", "s11", "s12", "s13",
          "s14", "s15", "s16", "s17", "s18", "s19", "s20", "s21", "s22", "s23", "s24", "s25", "s26", "s27", "s28",
          "s29", "s30", "s31");
  }
#endif
  // acc[0..R) += the first R rows of the column-major m (leading dimension kStates, Cols
  // columns) times v: each column read once, in order, the R running sums unrolled so that they
  // stay in the FPU's registers on a Cortex-M4F (two instructions a term; Eigen's product loads
  // and stores a sum per term there). The one kernel of add_columns() and times_in_place().
  template <int R, int Cols>
#if defined(__GNUC__)
  __attribute__((always_inline))
#endif
  static inline void accumulate_columns(S (&acc)[R], const S* m, const S* v) {
    for (int j = 0; j < Cols; ++j) {
      const S vj = v[j];
      const S* col = m + j * kStates;
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC unroll 32
#endif
      for (int i = 0; i < R; ++i) acc[i] += col[i] * vj;
    }
  }
  // acc += m v, column by column (as top_rows_times(): the sums stay in registers).
  template <int Cols>
#if defined(__GNUC__)
  __attribute__((always_inline))
#endif
  static inline void add_columns(S (&acc)[kStates], const Eigen::Matrix<S, kStates, Cols>& m,
                                 const Eigen::Matrix<S, Cols, 1>& v) {
    accumulate_columns<kStates, Cols>(acc, m.data(), v.data());
  }
  // v[0..R) <- the first R rows of m times v, as R running sums over m's columns (v is written
  // once all of it is read).
  template <int R>
  static void times_in_place(const StateMatrix& m, State& v) {
    S acc[R];
    for (int i = 0; i < R; ++i) acc[i] = S(0);
    accumulate_columns<R, kStates>(acc, m.data(), v.data());
    for (int i = 0; i < R; ++i) v[i] = acc[i];
  }
  // C v. C's structure (design(); c_structured_ says it holds): the ride heights see the
  // coordinates only, each rate one velocity; the specific forces all of the state. The sums run
  // over the nonzero entries, in registers (as top_rows_times()).
  Meas measurement_of(const State& v) const {
    Meas out;
    if (!c_structured_) {
      for (int r = 0; r < kMeas; ++r) out[r] = c_.row(r).dot(v);
      return out;
    }
    constexpr int kRh = pitch_meas::kRideHeightCount;
    S rh[kRh];
    for (int i = 0; i < kRh; ++i) rh[i] = S(0);
    S tv = S(0), sv = S(0);
    const S* c = c_.data();
    for (int j = 0; j < kDof; ++j) {
      const S vj = v[j];
      const S* col = c + j * kMeas;
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC unroll 8
#endif
      for (int i = 0; i < kRh; ++i) rh[i] += col[pitch_meas::kRideHeightFirst + i] * vj;
      tv += col[pitch_meas::kTractorVertical] * vj;
      sv += col[pitch_meas::kTrailerVertical] * vj;
    }
    for (int j = kDof; j < kStates; ++j) {
      const S* col = c + j * kMeas;
      tv += col[pitch_meas::kTractorVertical] * v[j];
      sv += col[pitch_meas::kTrailerVertical] * v[j];
    }
    for (int i = 0; i < kRh; ++i) out[pitch_meas::kRideHeightFirst + i] = rh[i];
    out[pitch_meas::kTractorVertical] = tv;
    out[pitch_meas::kTrailerVertical] = sv;
    for (int k = 0; k < 4; ++k) {
      const int r = kSingleRows[k];
      out[r] = c_(r, c_first_[r]) * v[c_first_[r]];
    }
    return out;
  }
  static constexpr int kSingleRows[4] = {pitch_meas::kTractorRollRate, pitch_meas::kTractorPitchRate,
                                         pitch_meas::kTrailerRollRate, pitch_meas::kTrailerPitchRate};
  // The slot of the prediction stored `age` ticks ago (0 <= age < kHistory).
  int entry(int age) const {
    const int slot = head_ - age;
    return slot < 0 ? slot + kHistory : slot;
  }
  // Row i (a ride height) of C v: over the coordinates only when C has its structure.
  S extension_of(int i, const State& v) const {
    if (!c_structured_) return c_.row(i).dot(v);
    return c_.row(i).template head<kDof>().dot(v.template head<kDof>());
  }
  // The pending correction carried down from its instant to `age` ticks ago, each stored
  // prediction on the way taking its effect.
  void walk_pending_to(int age) {
    for (int k = pending_age_ - 1; k >= age; --k) {
      propagate(pending_);
      history_[entry(k)] += measurement_of(pending_);
    }
    pending_age_ = age;
  }

  // What the progressive springs and the asymmetric dampers add to the linear model's
  // suspension force at each station (N, compression positive), from the state's extension.
  // The springs sit at their spacing s, inside the stations' track t: a spring compresses by
  // the pair's mean plus s / t of its half difference, and its force acts on the roll by the
  // lever s, which the stations' lever t carries as s / t of the pair's half difference.
  WheelVector<S> suspension_nonlinearity_N() const {
    WheelVector<S> c_station, c_spring, spring_df;
    for (int i = 0; i < kWheelCount; ++i) c_station[i] = -extension_of(i, x_);  // compression at the track
    for (int j = 0; j < kAxleCount; ++j) {
      const S mean = S(0.5) * (c_station[2 * j] + c_station[2 * j + 1]);
      const S half = S(0.5) * (c_station[2 * j] - c_station[2 * j + 1]) / track_over_spring_[j];
      c_spring[2 * j] = mean + half;
      c_spring[2 * j + 1] = mean - half;
    }
    // Each real axle's spring: the station's compression plus the axle's own deviation from the
    // group's mean motion (step_axle_deviations); the group's force is the sum over its axles.
    for (int i = 0; i < kWheelCount; ++i) spring_df[i] = S(0);
    for (int a = 0; a < kRealAxleCount; ++a) {
      const int j = group_of_real_axle(geo_, a);
      const S n = S(geo_.axles_in_group[j]);
      for (int side = 0; side < 2; ++side) {
        const int i = 2 * j + side;
        const S k = ks_[i] / n;
        const S c = c_spring[i] + dev_m_[2 * a + side];
        S spring = k * c;
        if (cp_[i] > S(0)) {
          const S c_lim = S(-0.5) * cp_[i];
          if (c >= c_lim) {
            spring = k * (c + c * c / (S(2) * cp_[i]));
          } else {
            spring = k * (c_lim + c_lim * c_lim / (S(2) * cp_[i])) + S(0.5) * k * (c - c_lim);
          }
        }
        spring_df[i] += spring - k * c;
      }
    }
    WheelVector<S> df;
    for (int j = 0; j < kAxleCount; ++j) {
      const S mean = S(0.5) * (spring_df[2 * j] + spring_df[2 * j + 1]);
      const S half = S(0.5) * (spring_df[2 * j] - spring_df[2 * j + 1]) / track_over_spring_[j];
      df[2 * j] = mean + half;
      df[2 * j + 1] = mean - half;
    }
    // The dampers (at the stations) beyond the linear model's mean of bump and rebound: their
    // asymmetry packs the suspension down under vibration (issue 15: without it the payload
    // states took that mean compression for weight).
    // Per real axle again: a tandem's axles hop apart, and each damper packs down on its own rate.
    if (tuning_.asymmetric_dampers) {
      WheelVector<S> station_rate;
      for (int i = 0; i < kWheelCount; ++i) station_rate[i] = extension_rate_mps(i);
      for (int a = 0; a < kRealAxleCount; ++a) {
        const int j = group_of_real_axle(geo_, a);
        const S n = S(geo_.axles_in_group[j]);
        for (int side = 0; side < 2; ++side) {
          const int i = 2 * j + side;
          const S v = -station_rate[i] + dev_rate_mps_[2 * a + side];
          const S c = v > S(0) ? damper_bump_[i] : damper_rebound_[i];
          df[i] += (c - S(0.5) * (damper_bump_[i] + damper_rebound_[i])) * v / n;
        }
      }
    }
    return df;
  }

  // Each real axle's vertical motion apart from its group's station (what the lumped model
  // cannot carry): one unsprung mass per axle side on its share of the tyre, spring and mean
  // damper, driven by the road under that axle beyond the group's mean road, the body held
  // (its motion is the group's). Semi-implicit Euler: |omega dt| is about 0.08 at 1 kHz.
  void step_axle_deviations(const Input& u, const RealAxleRoad<S>& road) {
    const S dt = S(tuning_.tick_s);
    for (int a = 0; a < kRealAxleCount; ++a) {
      const int j = group_of_real_axle(geo_, a);
      if (geo_.axles_in_group[j] < 2) continue;
      for (int side = 0; side < 2; ++side) {
        const int i = 2 * j + side, k = 2 * a + side;
        const S dr = road.road_m[k] - u[i], drate = road.rate_mps[k] - u[kWheelCount + i];
        if (!std::isfinite(dr) || !std::isfinite(drate)) continue;
        // Per unit of the group's unsprung mass (every axle of the group carries 1/n of all).
        const S acc = (tyre_k_[i] * (dr - dev_m_[k]) + tyre_c_[i] * (drate - dev_rate_mps_[k]) - ks_[i] * dev_m_[k] -
                       damper_mean_[i] * dev_rate_mps_[k]) /
                      unsprung_kg_[i];
        dev_rate_mps_[k] += acc * dt;
        dev_m_[k] += dev_rate_mps_[k] * dt;
        // Bounded: a deviation of a few centimetres is a wheel off the road, not a state.
        if (!(std::abs(dev_m_[k]) < S(0.2)) || !(std::abs(dev_rate_mps_[k]) < S(5))) dev_m_[k] = dev_rate_mps_[k] = S(0);
      }
    }
  }

  S switched(S e, S phi) const {
    if (tuning_.switching == SwitchFunction::kSign || !(phi > S(0))) {
      return (e > S(0)) ? phi : ((e < S(0)) ? -phi : S(0));
    }
    return e > phi ? phi : (e < -phi ? -phi : e);
  }

  void whiten(const Meas& nu, int first, int count, Meas& out) const {
    // Forward substitution with the group's Cholesky factor (stored in chol_, lower).
    for (int i = first; i < first + count; ++i) {
      S s = nu[i];
      for (int k = first; k < i; ++k) s -= chol_(i, k) * out[k];
      out[i] = s / chol_(i, i);
    }
  }

  WHEELLOAD_NOINLINE void design(const VehicleParams& vp, const generated::PitchExtraParams& extra) {
    using DM = Eigen::Matrix<S, kDof, kDof>;
    const generated::PitchModelParams<S> p = generated::make_pitch_params<S>(vp, extra);
    const DM m = generated::pitch_mass_matrix(p);
    DM kq, kd;
    const generated::PitchVector<S> zero = generated::PitchVector<S>::Zero();
    generated::PitchInput<S> u0 = generated::PitchInput<S>::Zero();
    generated::pitch_force_jacobians(p, zero, zero, u0, kq, kd);
    // M is diagonal (generated/pitch_model.hpp); invert it entry by entry.
    DM minv = DM::Zero();
    for (int i = 0; i < kDof; ++i) minv(i, i) = S(1) / m(i, i);
    Eigen::Matrix<S, kDof, kInputs> bq;
    for (int k = 0; k < kInputs; ++k) {
      generated::PitchInput<S> u = generated::PitchInput<S>::Zero();
      u[k] = S(1);
      bq.col(k) = generated::pitch_forces(p, zero, zero, u);
    }
    StateMatrix a = StateMatrix::Zero();
    a.template block<kDof, kDof>(0, kDof).setIdentity();
    a.template block<kDof, kDof>(kDof, 0) = minv.lazyProduct(kq);
    a.template block<kDof, kDof>(kDof, kDof) = minv.lazyProduct(kd);
    // The payload states: constant generalised forces on the semitrailer's three coordinates.
    const int trailer_coord[3] = {pitch_coord::kTrailerHeave, pitch_coord::kTrailerRoll, pitch_coord::kTrailerPitch};
    Eigen::Matrix<S, kStates, payload_state::kCount> bw = Eigen::Matrix<S, kStates, payload_state::kCount>::Zero();
    for (int k = 0; k < payload_state::kCount; ++k) {
      bw(kDof + trailer_coord[k], k) = minv(trailer_coord[k], trailer_coord[k]);
      a(kDof + trailer_coord[k], kPayload0 + k) = minv(trailer_coord[k], trailer_coord[k]);
    }
    trailer_weight_N_ = S(vp.semitrailer.mass_kg * vp.gravity_mps2);
    Eigen::Matrix<S, kStates, kInputs> b = Eigen::Matrix<S, kStates, kInputs>::Zero();
    b.template block<kDof, kInputs>(kDof, 0) = minv.lazyProduct(bq);
    for (int k = 0; k < payload_state::kCount; ++k) {
      trailer_inertial_q_(k, 0) = bq(trailer_coord[k], 12);
      trailer_inertial_q_(k, 1) = bq(trailer_coord[k], 13);
    }
    // A group of n axles spread along its body resists the body's pitch about the group's
    // centre, which the lumped station (one point) cannot: each real axle's spring and tyre in
    // series, the axle quasi-static well below its wheel hop, k_eq = k k_t / (k + k_t) per side,
    // gives -2 k_eq / n sum(o^2) theta (o: the axle's offset from the group centre), the damper
    // likewise; the road's slope under the group, sum(o r), pitches the body the same way
    // (predict's AxleGroupRoad). Groups of one axle add nothing.
    Eigen::Matrix<S, kStates, 2 * kAxleCount> bg = Eigen::Matrix<S, kStates, 2 * kAxleCount>::Zero();
    for (int j = 0, first = 0; j < kAxleCount; first += geo_.axles_in_group[j], ++j) {
      const AxleParams& ap = vp.axle[j];
      const S n = S(geo_.axles_in_group[j]);
      const S series = S(ap.tyre_rate_N_per_m / (ap.spring_rate_N_per_m + ap.tyre_rate_N_per_m));
      const S k_eq = S(ap.spring_rate_N_per_m) * series / n;
      const S c_eq = S(0.5 * (ap.damper_compression_Ns_per_m + ap.damper_rebound_Ns_per_m)) * series / n;
      S o2 = S(0);
      for (int k = 0; k < geo_.axles_in_group[j]; ++k) o2 += S(geo_.axle_offset_m[first + k] * geo_.axle_offset_m[first + k]);
      const int pitch = j == 2 ? pitch_coord::kTrailerPitch : pitch_coord::kTractorPitch;
      const S inv_i = minv(pitch, pitch);
      a(kDof + pitch, pitch) -= S(2) * k_eq * o2 * inv_i;
      a(kDof + pitch, kDof + pitch) -= S(2) * c_eq * o2 * inv_i;
      bg(kDof + pitch, j) = -k_eq * inv_i;
      bg(kDof + pitch, kAxleCount + j) = -c_eq * inv_i;
    }

    // Measurements (before the discretisation, which reuses storage).
    c_.setZero();
    d_.setZero();
    const S xg[kAxleCount] = {p.axle0_x_m, p.axle1_x_m, p.axle2_x_m};
    const S tr[kAxleCount] = {p.axle0_half_track_m, p.axle1_half_track_m, p.axle2_half_track_m};
    for (int j = 0; j < kAxleCount; ++j) {
      const int body = j == 2 ? 1 : 0;
      const S xcg = body == 0 ? p.tractor_cg_x_m : p.semitrailer_cg_x_m;
      track_over_spring_[j] = tr[j] / S(geo_.spring_half_spacing_m[j]);
      for (int side = 0; side < 2; ++side) {
        const int i = 2 * j + side;
        const S y = side == 0 ? tr[j] : -tr[j];
        // Extension = body point at the station (heave, roll y, pitch -(x - x_cg)) - wheel.
        c_(i, 3 * body + 0) = S(1);
        c_(i, 3 * body + 1) = y;
        c_(i, 3 * body + 2) = -(xg[j] - xcg);
        c_(i, pitch_coord::kWheel0 + i) = S(-1);
      }
    }
    c_(pitch_meas::kTractorRollRate, kDof + pitch_coord::kTractorRoll) = S(1);
    c_(pitch_meas::kTractorPitchRate, kDof + pitch_coord::kTractorPitch) = S(1);
    c_(pitch_meas::kTrailerRollRate, kDof + pitch_coord::kTrailerRoll) = S(1);
    c_(pitch_meas::kTrailerPitchRate, kDof + pitch_coord::kTrailerPitch) = S(1);
    // Vertical acceleration at an IMU: heave'' - (x_imu - x_cg) pitch'' (a point on the
    // centreline: roll moves it vertically only to second order), from the model's rows of A, B.
    const auto vertical_row = [&](int meas, int body, S x_imu) {
      const S xcg = body == 0 ? p.tractor_cg_x_m : p.semitrailer_cg_x_m;
      const S lever = -(x_imu - xcg);
      c_.row(meas) = a.row(kDof + 3 * body) + lever * a.row(kDof + 3 * body + 2);
      d_.row(meas) = b.row(kDof + 3 * body) + lever * b.row(kDof + 3 * body + 2);
    };
    vertical_row(pitch_meas::kTractorVertical, 0, S(geo_.tractor_imu_x_m));
    vertical_row(pitch_meas::kTrailerVertical, 1, S(geo_.semitrailer_imu_x_m));

    // The suspension nonlinearity enters as a force pair along each station's extension: on the
    // coordinates through the extension's gradient (body +, wheel -), held over the tick.
    Eigen::Matrix<S, kStates, kWheelCount> bs = Eigen::Matrix<S, kStates, kWheelCount>::Zero();
    for (int i = 0; i < kWheelCount; ++i) {
      const AxleParams& ap = vp.axle[axle_of(i)];
      ks_[i] = S(ap.spring_rate_N_per_m);
      cp_[i] = S(ap.spring_progression_m);
      damper_bump_[i] = S(ap.damper_compression_Ns_per_m);
      damper_rebound_[i] = S(ap.damper_rebound_Ns_per_m);
      damper_mean_[i] = S(0.5 * (ap.damper_compression_Ns_per_m + ap.damper_rebound_Ns_per_m));
      tyre_k_[i] = S(ap.tyre_rate_N_per_m);
      tyre_c_[i] = S(ap.tyre_damping_Ns_per_m);
      unsprung_kg_[i] = S(ap.unsprung_mass_kg);
      bs.col(i).template segment<kDof>(kDof) = minv * c_.row(i).template segment<kDof>(0).transpose();
    }

    // Zero-order hold over one tick, Taylor series to the fourth power (|A dt| is about 0.2 for
    // the wheel-hop modes at 1 kHz: a truncation error of some 1e-6), in Horner's form with two
    // matrices of storage (the design must fit a Cortex-M's stack; lazyProduct keeps Eigen from
    // its heap-using blocked product): Psi = I + A dt / 2 (I + A dt / 3 (I + A dt / 4)),
    // Phi = I + A dt Psi, Gamma = dt Psi B.
    const S dt = S(tuning_.tick_s);
    StateMatrix t = a * (dt / S(4));
    t += StateMatrix::Identity();
    phi_.noalias() = a.lazyProduct(t);
    phi_ *= dt / S(3);
    phi_ += StateMatrix::Identity();
    t.noalias() = a.lazyProduct(phi_);
    t *= dt / S(2);
    t += StateMatrix::Identity();
    gamma_.noalias() = t.lazyProduct(b);
    gamma_ *= dt;
    gamma_group_.noalias() = t.lazyProduct(bg);
    gamma_group_ *= dt;
    gamma_susp_.noalias() = t.lazyProduct(bs);
    gamma_susp_ *= dt;
    gamma_payload_.noalias() = t.lazyProduct(bw);
    gamma_payload_ *= dt;
    phi_.noalias() = a.lazyProduct(t);
    phi_ *= dt;
    phi_ += StateMatrix::Identity();
    // The structure the corrections' walk skips (propagate(), measurement_of()).
    phi_rows_ = phi_.template bottomRows<kStates - kPayload0>() ==
                        StateMatrix::Identity().template bottomRows<kStates - kPayload0>()
                    ? kPayload0
                    : kStates;
    c_structured_ = true;
    for (int r = 0; r < kMeas; ++r) {
      int lo = 0, hi = kStates;
      while (lo < kStates && c_(r, lo) == S(0)) ++lo;
      while (hi > lo && c_(r, hi - 1) == S(0)) --hi;
      c_first_[r] = static_cast<std::uint8_t>(lo < kStates ? lo : 0);
      const bool ride = r >= pitch_meas::kRideHeightFirst && r < pitch_meas::kRideHeightFirst + pitch_meas::kRideHeightCount;
      const bool single = std::find(std::begin(kSingleRows), std::end(kSingleRows), r) != std::end(kSingleRows);
      if ((ride && hi > kDof) || (single && hi - lo > 1)) c_structured_ = false;
    }

    // Loads: F = F_static + J_x x + J_u u (linear model).
    const generated::PitchLoads<S> f0 = generated::pitch_tyre_loads(p, zero, zero, u0);
    load_static_N_ = f0;
    load_x_.setZero();
    load_x_.template leftCols<2 * kDof>() = generated::pitch_tyre_load_jacobian(p, zero, zero, u0);
    for (int k = 0; k < kInputs; ++k) {
      generated::PitchInput<S> u = generated::PitchInput<S>::Zero();
      u[k] = S(1);
      load_u_.col(k) = generated::pitch_tyre_loads(p, zero, zero, u) - f0;
    }
    static_response(a);

  }

  static int gcd(int a, int b) {
    while (b != 0) {
      const int r = a % b;
      a = b;
      b = r;
    }
    return a;
  }

  // The steady-state gains for the groups' schedule: every group samples at its own period
  // (ticks), all of them at tick 0 of the hyperperiod H (their least common multiple); between
  // two instants at which some group samples (multiples of the periods' gcd G) the covariance
  // propagates with Phi^G and its process noise, at each such instant the groups due update it
  // one after the other (independent R blocks: the sequential form of the joint update). The
  // recursion runs cycle after cycle until every group's gain at the cycle's end (where they all
  // sample) repeats; that gain is the group's. Storage: four 27 x 27 matrices and one group's
  // small ones (below the design's own frame), so that it fits a Cortex-M's stack.
  WHEELLOAD_NOINLINE void riccati() {
    gain_.setZero();
    design_ok_ = false;
    riccati_used_ = 0;
    hyperperiod_ticks_ = 0;
    const bool used[kGroupCount] = {true, true, true, tuning_.semitrailer_imu};
    int g_ticks = 0;
    long h_ticks = 1;
    for (int grp = 0; grp < kGroupCount; ++grp) {
      if (!used[grp]) continue;
      const int per = group_period_ticks(grp);
      if (per <= 0) return;
      g_ticks = gcd(g_ticks, per);
      h_ticks = h_ticks / gcd(static_cast<int>(h_ticks), per) * per;
      if (h_ticks > kMaxHyperperiodTicks) return;
    }
    hyperperiod_ticks_ = static_cast<int>(h_ticks);

    Meas r_diag;
    const S rh = S(tuning_.ride_height_sigma_m);
    for (int j = 0; j < kAxleCount; ++j) {
      // Each lumped extension combines 2 n sensors: the mean of the group's axles and the
      // half-difference carried out to the track, independent, so the variance is
      // (1 + (t/s)^2) / (2 n) sigma^2 (the cross term between the group's two stations dropped).
      const S n = S(geo_.axles_in_group[j]);
      const S v = rh * rh * (S(1) + track_over_spring_[j] * track_over_spring_[j]) / (S(2) * n);
      r_diag[2 * j] = v;
      r_diag[2 * j + 1] = v;
    }
    const S g = S(tuning_.gyro_sigma_radps), acc = S(tuning_.accel_sigma_mps2);
    r_diag[6] = r_diag[7] = r_diag[9] = r_diag[10] = g * g;
    r_diag[8] = r_diag[11] = acc * acc;

    // White acceleration of density psd on each coordinate over one tick: velocity variance
    // psd dt, position psd dt^3 / 3, their covariance psd dt^2 / 2.
    const S dt = S(tuning_.tick_s);
    S psd[kDof];
    for (int i = 0; i < kDof; ++i) {
      if (i >= pitch_coord::kWheel0) psd[i] = S(tuning_.wheel_psd);
      else if (i == pitch_coord::kTractorHeave || i == pitch_coord::kTrailerHeave) psd[i] = S(tuning_.body_heave_psd);
      else psd[i] = S(tuning_.body_angle_psd);
    }
    const S w_psd[payload_state::kCount] = {
        S(tuning_.estimate_payload ? tuning_.payload_force_psd : 0.0),
        S(tuning_.estimate_payload ? tuning_.payload_moment_psd : 0.0),
        S(tuning_.estimate_payload ? tuning_.payload_moment_psd : 0.0)};
    const auto add_qd = [&](StateMatrix& p) {
      for (int k = 0; k < payload_state::kCount; ++k) p(kPayload0 + k, kPayload0 + k) += w_psd[k] * dt;
      for (int i = 0; i < kDof; ++i) {
        p(kDof + i, kDof + i) += psd[i] * dt;
        p(i, i) += psd[i] * dt * dt * dt / S(3);
        p(i, kDof + i) += psd[i] * dt * dt / S(2);
        p(kDof + i, i) += psd[i] * dt * dt / S(2);
      }
    };

    // Over G ticks: Phi^G and the process noise it accumulates, sum Phi^k Qd Phi^kT.
    StateMatrix p = StateMatrix::Zero(), t, phin = StateMatrix::Identity(), qn = StateMatrix::Zero();
    for (int k = 0; k < g_ticks; ++k) {
      t.noalias() = phi_.lazyProduct(qn);
      qn.noalias() = t.lazyProduct(phi_.transpose());
      add_qd(qn);
      t.noalias() = phi_.lazyProduct(phin);
      phin = t;
    }
    const int steps = hyperperiod_ticks_ / g_ticks;
    S s_end[kMeas];  // each measurement's innovation variance at the cycle's end
    bool converged = false;
    // The bound in cycles: riccati_iterations x 10 ms of the schedule, at least 21 cycles.
    const double cycle_s = static_cast<double>(hyperperiod_ticks_) * tuning_.tick_s;
    const double max_cycles = static_cast<double>(tuning_.riccati_iterations) * 0.01 / (cycle_s > 0.0 ? cycle_s : 1.0);
    const int cycles = max_cycles > 1e6 ? 1000000 : (max_cycles < 22.0 ? 22 : static_cast<int>(max_cycles));
    // Convergence is judged over blocks of at least 10 ms of the schedule (a 1 ms cycle changes
    // the gain by little even far from the steady state): the gain at a block's end against the
    // one at its start.
    const int block = cycle_s >= 0.01 ? 1 : static_cast<int>(0.01 / cycle_s + 0.999);
    Eigen::Matrix<S, kStates, kMeas> block_start = Eigen::Matrix<S, kStates, kMeas>::Zero();
    for (int it = 0; it < cycles; ++it) {
      S change = S(0), scale = S(0);
      WheelVector<S> band_var = WheelVector<S>::Zero();
      for (int step = 1; step <= steps; ++step) {
        t.noalias() = phin.lazyProduct(p);
        p.noalias() = t.lazyProduct(phin.transpose());
        p += qn;
        const int tick = step * g_ticks;
        bool first_due = true;
        for (int grp = 0; grp < kGroupCount; ++grp) {
          if (!used[grp] || tick % group_period_ticks(grp) != 0) continue;
          if (first_due) {
            // p is the covariance before an update: the load bands come from the widest one in
            // the cycle.
            for (int i = 0; i < kWheelCount; ++i) {
              const S v = load_x_.row(i).dot(p.lazyProduct(load_x_.row(i).transpose()).col(0));
              band_var[i] = std::max(band_var[i], v);
            }
            first_due = false;
          }
          if (!update_group(grp, r_diag, step == steps, p, t, change, scale, s_end)) return;
        }
      }
      for (int i = 0; i < kWheelCount; ++i) load_sigma_N_[i] = band_var[i] > S(0) ? std::sqrt(band_var[i]) : S(0);
      riccati_used_ = it + 1;
      if (!gain_.allFinite()) return;
      if (block > 1) {
        if ((it + 1) % block != 0) continue;
        change = S(0);
        for (int c = 0; c < kMeas; ++c) {
          for (int r = 0; r < kStates; ++r) change = std::max(change, std::abs(gain_(r, c) - block_start(r, c)));
        }
        block_start = gain_;
      }
      if (it + 1 > 20 * block && change <= S(1e-6) * scale) {
        converged = true;
        break;
      }
    }
    // A gain that has not settled within the bound is not the steady state: refused (the
    // application then reports no valid loads and says why), never used half-designed.
    if (!converged) return;
    for (int i = 0; i < kMeas; ++i) {
      innovation_sigma_[i] = std::sqrt(s_end[i]);
      boundary_[i] = S(tuning_.boundary_sigmas) * innovation_sigma_[i];
    }
    design_ok_ = gain_.allFinite() && load_sigma_N_.allFinite() && riccati_used_ > 0;
  }

  // One group's update of the covariance p (t: scratch): K = P H^T S^-1, P <- P - K (P H^T)^T.
  // At the cycle's end (`keep`) the gain goes into gain_ (change and scale say how much it
  // moved from the last cycle's), S's factor into chol_ and its diagonal into s_end.
  static constexpr int kMaxGroupCount = pitch_meas::kRideHeightCount;
  bool update_group(int grp, const Meas& r_diag, bool keep, StateMatrix& p, StateMatrix& t, S& change, S& scale,
                    S (&s_end)[kMeas]) {
    using Small = Eigen::Matrix<S, kMaxGroupCount, kMaxGroupCount>;
    const int first = group_first(grp), n = group_count(grp);
    Eigen::Matrix<S, kStates, kMaxGroupCount> pht = Eigen::Matrix<S, kStates, kMaxGroupCount>::Zero();
    for (int i = 0; i < n; ++i) pht.col(i).noalias() = p.lazyProduct(c_.row(first + i).transpose());
    Small s_cov = Small::Identity(), l = Small::Zero();
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) s_cov(i, j) = c_.row(first + i).dot(pht.col(j));
      s_cov(i, i) += r_diag[first + i];
    }
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j <= i; ++j) {
        S sum = s_cov(i, j);
        for (int k = 0; k < j; ++k) sum -= l(i, k) * l(j, k);
        if (i == j) {
          if (!(sum > S(0))) return false;
          l(i, i) = std::sqrt(sum);
        } else {
          l(i, j) = sum / l(j, j);
        }
      }
    }
    // K^T = S^-1 (P H^T)^T, row by row: two triangular solves per state.
    Eigen::Matrix<S, kStates, kMaxGroupCount> k = Eigen::Matrix<S, kStates, kMaxGroupCount>::Zero();
    for (int row = 0; row < kStates; ++row) {
      S v[kMaxGroupCount];
      for (int i = 0; i < n; ++i) {
        S sum = pht(row, i);
        for (int q = 0; q < i; ++q) sum -= l(i, q) * v[q];
        v[i] = sum / l(i, i);
      }
      for (int i = n - 1; i >= 0; --i) {
        S sum = v[i];
        for (int q = i + 1; q < n; ++q) sum -= l(q, i) * v[q];
        v[i] = sum / l(i, i);
      }
      for (int i = 0; i < n; ++i) k(row, i) = v[i];
    }
    if (keep) {
      for (int i = 0; i < n; ++i) {
        for (int row = 0; row < kStates; ++row) {
          const S d = k(row, i) - gain_(row, first + i);
          change = std::max(change, d < S(0) ? -d : d);
          scale = std::max(scale, k(row, i) < S(0) ? -k(row, i) : k(row, i));
          gain_(row, first + i) = k(row, i);
        }
        s_end[first + i] = s_cov(i, i);
        for (int j = 0; j <= i; ++j) chol_(first + i, first + j) = l(i, j);
      }
    }
    t.noalias() = k.lazyProduct(pht.transpose());
    p -= t;
    t = S(0.5) * (p + p.transpose());
    p = t;
    return true;
  }

  // The static response to the payload states: 0 = A_qq q + A_qw w (the acceleration rows at
  // q' = 0), by Gaussian elimination with partial pivoting on the 12 x 12 stiffness block.
  WHEELLOAD_NOINLINE void static_response(const StateMatrix& a) {
    Eigen::Matrix<S, kDof, kDof> k = a.template block<kDof, kDof>(kDof, 0);
    Eigen::Matrix<S, kDof, payload_state::kCount> r = -a.template block<kDof, payload_state::kCount>(kDof, kPayload0);
    for (int col = 0; col < kDof; ++col) {
      int piv = col;
      for (int i = col + 1; i < kDof; ++i)
        if (std::abs(k(i, col)) > std::abs(k(piv, col))) piv = i;
      if (!(std::abs(k(piv, col)) > S(0))) {
        static_q_w_.setZero();
        static_ext_w_.setZero();
        static_load_w_.setZero();
        return;
      }
      if (piv != col) {
        k.row(piv).swap(k.row(col));
        r.row(piv).swap(r.row(col));
      }
      for (int i = col + 1; i < kDof; ++i) {
        const S f = k(i, col) / k(col, col);
        k.row(i) -= f * k.row(col);
        r.row(i) -= f * r.row(col);
      }
    }
    for (int i = kDof - 1; i >= 0; --i) {
      for (int j = i + 1; j < kDof; ++j) r.row(i) -= k(i, j) * r.row(j);
      r.row(i) /= k(i, i);
    }
    static_q_w_ = r;
    for (int i = 0; i < kWheelCount; ++i) {
      for (int w = 0; w < payload_state::kCount; ++w) {
        static_ext_w_(i, w) = c_.row(i).template head<kDof>().dot(r.col(w));
        static_load_w_(i, w) = load_x_.row(i).template head<kDof>().dot(r.col(w));
      }
    }
  }

  static PayloadVector solve3(Eigen::Matrix<S, 3, 3> n, PayloadVector b) {
    // The 3 x 3 normal equations, scaled by their diagonal (forces and moments differ in size).
    PayloadVector scale;
    for (int i = 0; i < 3; ++i) scale[i] = n(i, i) > S(0) ? S(1) / std::sqrt(n(i, i)) : S(1);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) n(i, j) *= scale[i] * scale[j];
      b[i] *= scale[i];
    }
    // Cofactors (Eigen's inverse lives in its LU module, which the firmware does not take in).
    Eigen::Matrix<S, 3, 3> c;
    c(0, 0) = n(1, 1) * n(2, 2) - n(1, 2) * n(2, 1);
    c(0, 1) = n(0, 2) * n(2, 1) - n(0, 1) * n(2, 2);
    c(0, 2) = n(0, 1) * n(1, 2) - n(0, 2) * n(1, 1);
    c(1, 0) = n(1, 2) * n(2, 0) - n(1, 0) * n(2, 2);
    c(1, 1) = n(0, 0) * n(2, 2) - n(0, 2) * n(2, 0);
    c(1, 2) = n(0, 2) * n(1, 0) - n(0, 0) * n(1, 2);
    c(2, 0) = n(1, 0) * n(2, 1) - n(1, 1) * n(2, 0);
    c(2, 1) = n(0, 1) * n(2, 0) - n(0, 0) * n(2, 1);
    c(2, 2) = n(0, 0) * n(1, 1) - n(0, 1) * n(1, 0);
    const S det = n(0, 0) * c(0, 0) + n(0, 1) * c(1, 0) + n(0, 2) * c(2, 0);
    if (!(std::abs(det) > S(1e-9))) return PayloadVector::Zero();
    PayloadVector x = (c * b) / det;
    for (int i = 0; i < 3; ++i) x[i] *= scale[i];
    return x;
  }

  PitchEstimatorTuning tuning_;
  TruckSensorGeometry geo_;
  StateMatrix phi_;
  Eigen::Matrix<S, kStates, kInputs> gamma_;
  Eigen::Matrix<S, kStates, 2 * kAxleCount> gamma_group_;
  Eigen::Matrix<S, kStates, kWheelCount> gamma_susp_;
  Eigen::Matrix<S, kStates, payload_state::kCount> gamma_payload_;
  Eigen::Matrix<S, payload_state::kCount, 2> trailer_inertial_q_ = Eigen::Matrix<S, payload_state::kCount, 2>::Zero();
  Eigen::Matrix<S, kDof, payload_state::kCount> static_q_w_;
  Eigen::Matrix<S, kWheelCount, payload_state::kCount> static_ext_w_, static_load_w_;
  S trailer_weight_N_ = S(1);
  S ks_[kWheelCount] = {}, cp_[kWheelCount] = {};
  S damper_bump_[kWheelCount] = {}, damper_rebound_[kWheelCount] = {}, damper_mean_[kWheelCount] = {};
  S tyre_k_[kWheelCount] = {}, tyre_c_[kWheelCount] = {}, unsprung_kg_[kWheelCount] = {S(1), S(1), S(1), S(1), S(1), S(1)};
  S dev_m_[kRideHeightCount] = {}, dev_rate_mps_[kRideHeightCount] = {};
  Eigen::Matrix<S, kMeas, kStates> c_;
  Eigen::Matrix<S, kMeas, kInputs> d_;
  Eigen::Matrix<S, kStates, kMeas> gain_;  ///< K: the correction at the sample's instant
  Eigen::Matrix<S, kMeas, kMeas> chol_ = Eigen::Matrix<S, kMeas, kMeas>::Identity();
  Eigen::Matrix<S, kWheelCount, kStates> load_x_;
  Eigen::Matrix<S, kWheelCount, kInputs> load_u_;
  WheelVector<S> load_static_N_, load_sigma_N_;
  Meas innovation_sigma_, boundary_;
  S track_over_spring_[kAxleCount] = {S(1), S(1), S(1)};
  State x_;
  Input u_ = Input::Zero();
  Meas history_[kHistory];
  int head_ = 0, filled_ = 0;
  // A correction defer_correction_at() made, carried down to pending_age_ ticks ago (the stored
  // predictions from there on hold it; the younger ones and the state not yet); -1: none.
  State pending_ = State::Zero();
  int pending_age_ = -1;
  int phi_rows_ = kStates;  ///< Phi's rows that are not the identity's, from the top
  std::uint8_t c_first_[kMeas] = {};  ///< each row of C: its first nonzero column
  bool c_structured_ = false;         ///< C has the structure measurement_of() skips
  bool design_ok_ = false;
  bool payload_held_ = false;
  int riccati_used_ = 0;
  int hyperperiod_ticks_ = 0;
  std::uint32_t resets_ = 0;
};

}  // namespace wheelload::observer
