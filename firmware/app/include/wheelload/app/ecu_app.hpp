#pragma once
/// The firmware application: a fixed-rate loop that drains the CAN bus, keeps the newest value
/// of every input with its age, runs the observer and sends the load, LTR, diagnostic, Vehicle
/// Weight and status frames at their periods. docs/firmware.md describes its behaviour on every
/// fault. Static allocation only, no exceptions, no clock: the port's main loop passes the time.
///
///   tick(now)    = receive(now) + step(now)        (timer-driven: the normal case on an ECU)
///   receive(now) drains at most max_frames_per_receive frames (bounded work under a flood);
///                with sync_to_sensor it stops after the frame that completes a sensor sample,
///                so a port may run one step per sample (sensor-synchronous loop, as PX4 does).
///   step(now)    one observer period: loads for this instant from the state predicted at the
///                last step (latency: at most one period), then the observer step with this
///                sample, then the frames that are due.
///
/// The loads are sent as "not available" whenever the estimate cannot be vouched for: an input
/// timed out, a measured coordinate frozen while moving (stuck sensor), the road under an axle
/// unknown, or a configuration config_problem() refuses. The status frame says which, at its
/// period and at once when a flag changes. Late steps advance the road by the periods really
/// elapsed (see periods_since_last_step()).
#include <cmath>
#include <cstdint>

#include "wheelload/app/road_delay_line.hpp"
#include "wheelload/hal/can_bus.hpp"
#include "wheelload/observer/convergence_monitor.hpp"
#include "wheelload/observer/load_estimator.hpp"
#include "wheelload/observer/sliding_mode_observer.hpp"
#include "wheelload/protocol/codec.hpp"

namespace wheelload::app {

enum class RoadMode : std::uint8_t {
  kPreview,   ///< WL_ROAD_PREVIEW: elevation ahead of the front axle, delayed to each axle by distance
  kPerWheel,  ///< WL_ROAD_WHEEL_A/B: the road under each wheel (a bench with a known road)
};

struct EcuConfig {
  std::uint32_t tick_us = 1000;              ///< observer period
  std::uint16_t max_frames_per_receive = 48;
  bool sync_to_sensor = false;
  RoadMode road_mode = RoadMode::kPreview;
  float preview_distance_m = 2.0f;           ///< profile sensor ahead of the front axle
  std::uint32_t deflection_timeout_us = 20000;
  std::uint32_t road_timeout_us = 20000;
  std::uint32_t lateral_timeout_us = 50000;
  std::uint32_t speed_timeout_us = 300000;
  /// A measured coordinate (a deflection, the heave or the roll) that has not changed by one bit
  /// for this long while the truck moves at stuck_min_speed_mps or more is taken for a frozen
  /// sensor: the loads are flagged and DeflectionPlausible = 0. A moving truck's real sensor
  /// changes within milliseconds (docs/robustness.md). 0 switches the check off, for a bench or
  /// a simulation with ideal, noiseless sensors on a flat road, which look frozen.
  std::uint32_t stuck_timeout_us = 100000;
  float stuck_min_speed_mps = 5.0f;
  /// Least time between two status frames: a change of an input or validity flag sends one at
  /// once (not at the next 100 ms period), but never more often than this.
  std::uint32_t status_min_gap_us = 10000;
  std::uint8_t own_source = protocol::kSaWheelload;
  /// Source addresses accepted for each input message (up to 4; default: the table's).
  std::uint8_t allowed_sources[protocol::kMessageCount][4] = {};
  std::uint8_t allowed_count[protocol::kMessageCount] = {};
  // Observer tuning (docs/model.md, "Gains"): bandwidth, damping, the sensors' noise bands.
  float bandwidth_hz = 15.0f;
  float damping = 1.0f;
  observer::SwitchFunction switching = observer::SwitchFunction::kSaturation;
  float deflection_band_m = 9e-4f;
  float heave_band_m = 1.5e-3f;
  float roll_band_rad = 9e-4f;
  /// ObserverConverged (docs/firmware.md): set once, after a (re)start, every innovation's
  /// running RMS (observer/convergence_monitor.hpp) has been inside its band this many steps in
  /// a row; cleared by a restart or when some innovation's RMS has stayed above
  /// converged_lost_band_factor bands for converged_lost_steps steps in a row.
  std::uint16_t converged_dwell_steps = 50;
  float converged_lost_band_factor = 3.0f;
  std::uint16_t converged_lost_steps = 200;
  /// Offsets added to the first measurement when the observer (re)starts: a test hook to start it
  /// from a wrong state, as the accuracy scenarios do. 0 on a vehicle.
  float start_offset_deflection_m = 0.0f;
  float start_offset_heave_m = 0.0f;
  float start_offset_roll_rad = 0.0f;
};

/// The configuration with every input accepting its table default source address.
inline EcuConfig default_ecu_config() {
  EcuConfig c;
  for (int m = 0; m < protocol::kMessageCount; ++m) {
    c.allowed_sources[m][0] = protocol::kMessages[m].default_source;
    c.allowed_count[m] = 1;
  }
  return c;
}

/// What is wrong with a configuration, naming the field; nullptr when it is usable. A port
/// checks it before it starts (the Linux tools refuse to run with the message); EcuApp given a
/// bad one runs on the defaults with its loads never valid (config_error() says why), so a bad
/// calibration can neither crash the firmware nor put numbers on the bus.
inline const char* config_problem(const EcuConfig& c) {
  const auto finite = [](float v) { return std::isfinite(v); };
  if (c.tick_us < 50 || c.tick_us > 100000) return "tick_us outside 50..100000 (a 10 kHz to 10 Hz observer)";
  if (c.max_frames_per_receive == 0) return "max_frames_per_receive is 0: no frame would ever be read";
  if (c.deflection_timeout_us < c.tick_us) return "deflection_timeout_us shorter than one tick";
  if (c.road_timeout_us < c.tick_us) return "road_timeout_us shorter than one tick";
  if (c.lateral_timeout_us < c.tick_us) return "lateral_timeout_us shorter than one tick";
  if (c.speed_timeout_us < c.tick_us) return "speed_timeout_us shorter than one tick";
  for (int m = 0; m < protocol::kMessageCount; ++m) {
    if (c.allowed_count[m] > 4) return "allowed_count above 4 for some message";
  }
  // The observer's error in its linear boundary layer, stepped as the observer steps (x2 first,
  // then x1 with the new x2), has the step matrix's determinant 1 - 2 z w dt and trace
  // 2 - (w dt)^2 - 2 z w dt: stable while 2 z w dt < 2 and (w dt)^2 < 4 - 4 z w dt. Asking
  // w dt <= 1 and 2 z w dt <= 1 keeps it well inside, and the determinant >= 0: no mode that
  // flips its sign every step (ringing at half the step rate).
  const float w_dt = 6.2831853f * c.bandwidth_hz * static_cast<float>(c.tick_us) * 1e-6f;
  if (!finite(c.bandwidth_hz) || c.bandwidth_hz <= 0.0f || w_dt > 1.0f) return "bandwidth_hz not in (0, rate / (2 pi)]";
  if (!finite(c.damping) || c.damping <= 0.0f || c.damping > 10.0f) return "damping not in (0, 10]";
  if (2.0f * c.damping * w_dt > 1.0f) return "damping x bandwidth too high for the rate (2 zeta omega dt > 1)";
  if (!finite(c.deflection_band_m) || c.deflection_band_m <= 0.0f) return "deflection_band_m not positive";
  if (!finite(c.heave_band_m) || c.heave_band_m <= 0.0f) return "heave_band_m not positive";
  if (!finite(c.roll_band_rad) || c.roll_band_rad <= 0.0f) return "roll_band_rad not positive";
  // The road seen at the preview point must still be in the delay line when the last axle
  // (7.6 m behind the front one on the reference truck) gets there: 20 m of ring in all.
  if (!finite(c.preview_distance_m) || c.preview_distance_m < 0.0f || c.preview_distance_m > 10.0f)
    return "preview_distance_m not in [0, 10]";
  if (!finite(c.stuck_min_speed_mps) || c.stuck_min_speed_mps < 0.0f) return "stuck_min_speed_mps negative or not finite";
  if (c.converged_dwell_steps == 0) return "converged_dwell_steps is 0: the flag would say converged before any step";
  if (c.converged_lost_steps == 0) return "converged_lost_steps is 0";
  if (!finite(c.converged_lost_band_factor) || c.converged_lost_band_factor < 1.0f || c.converged_lost_band_factor > 100.0f)
    return "converged_lost_band_factor not in [1, 100]";
  if (!finite(c.start_offset_deflection_m) || !finite(c.start_offset_heave_m) || !finite(c.start_offset_roll_rad))
    return "a start_offset is not finite";
  return nullptr;
}

/// Counters, all wrapping 32-bit. "Rejected" frames were meant for wheelload but unusable;
/// "ignored" frames are other traffic.
struct EcuCounters {
  std::uint32_t frames_received = 0;
  std::uint32_t frames_ignored = 0;
  std::uint32_t rejected_format = 0;   ///< remote or error frames with our PGNs, bus error frames
  std::uint32_t rejected_dlc = 0;
  std::uint32_t rejected_source = 0;   ///< not on the allow-list, or another node sending our outputs
  std::uint32_t rejected_value = 0;    ///< not available, error code or out of range
  std::uint32_t receive_budget_hits = 0;  ///< receive() stopped at its frame budget (flood)
  std::uint32_t missed_periods = 0;
  std::uint32_t stuck_detections = 0;  ///< times a measured coordinate was found frozen while moving
  std::uint32_t stale_frames = 0;  ///< road frames not newer than the last by their sample counter (ignored)
  std::uint32_t observer_steps = 0;
  std::uint32_t observer_restarts = 0;
  std::uint32_t observer_rejected_steps = 0;
  std::uint32_t frames_sent = 0;
  std::uint32_t send_failures = 0;
  std::uint32_t rejected_total() const { return rejected_format + rejected_dlc + rejected_source + rejected_value; }
};

template <typename S>
class EcuApp {
 public:
  using Model = observer::VehicleModel<S, 1>;
  using Vector = typename Model::Vector;
  using Observer = observer::SlidingModeObserver<Model>;

  EcuApp(const EcuConfig& config, const observer::VehicleParams& params, hal::CanBus& bus)
      : config_error_(config_problem(config)),
        config_(config_error_ ? safe_config(config) : config),
        model_(params),
        observer_(model_, gains(config_)),
        convergence_(observer_.gains().boundary_layer, config_.converged_dwell_steps,
                     S(config_.converged_lost_band_factor), config_.converged_lost_steps),
        bus_(bus),
        g_(S(params.gravity_mps2)) {
    for (int j = 0; j < observer::kAxleCount; ++j) axle_behind_m_[j] = static_cast<S>(-params.axle[j].x_m);
    for (int m = 0; m < protocol::kMessageCount; ++m) {
      const std::uint32_t ticks = (protocol::kMessages[m].period_ms * 1000u) / config_.tick_us;
      period_steps_[m] = ticks == 0 ? 1 : ticks;
    }
  }

  void tick(std::uint64_t now_us) {
    receive(now_us);
    step(now_us);
  }

  void receive(std::uint64_t now_us) {
    for (std::uint16_t n = 0; n < config_.max_frames_per_receive; ++n) {
      hal::CanFrame f;
      if (bus_.receive(f) != hal::CanStatus::kOk) return;
      handle(f, now_us);
      if (config_.sync_to_sensor && sample_ready()) return;
    }
    ++counters_.receive_budget_hits;
  }

  /// Both suspension frames arrived since the last step.
  bool sample_ready() const { return got_a_since_step_ && got_b_since_step_; }

  void step(std::uint64_t now_us) {
    std::uint32_t missed = 0;
    std::uint32_t periods = periods_since_last_step(now_us, missed);
    // In the sensor-synchronous loop the sensor's clock is the step's: with a sample counter in
    // this sample and the one before, the samples between them are the periods, whatever the
    // ECU's clock says (a clock stepped by NTP on a bench PC, a sample whose frame was lost).
    // Trusted only when the time roughly agrees: a reordered or repeated counter is not a
    // quarter of a second of travel.
    if (config_.sync_to_sensor && pending_counter_ >= 0 && sample_counter_ >= 0) {
      std::int32_t samples = pending_counter_ - sample_counter_;
      if (samples <= 0) samples += kSampleCounterModulo;
      if (static_cast<std::uint32_t>(samples) <= periods + 2u) {
        periods = static_cast<std::uint32_t>(samples);
        missed = periods - 1;
      }
    }
    counters_.missed_periods += missed;
    have_stepped_ = true;
    got_a_since_step_ = got_b_since_step_ = false;
    sample_counter_ = pending_counter_;  // the sample this step answers (-1: no counter)
    pending_counter_ = -1;
    const S dt = static_cast<S>(config_.tick_us) * S(1e-6);

    deflection_fresh_ = fresh(susp_a_rx_, config_.deflection_timeout_us, now_us) &&
                        fresh(susp_b_rx_, config_.deflection_timeout_us, now_us);
    speed_fresh_ = fresh(speed_rx_, config_.speed_timeout_us, now_us);
    lateral_fresh_ = fresh(lateral_rx_, config_.lateral_timeout_us, now_us);
    deflection_plausible_ = deflections_plausible(now_us);

    typename Model::Inputs in;
    road_fresh_ = road_inputs(now_us, dt, periods, in);
    // Without a fresh lateral acceleration the model runs without it (it only drives the
    // prediction; the loads come from the measured positions) and the status frame says so.
    in.lateral_accel_mps2 = lateral_fresh_ ? lateral_accel_mps2_ : S(0);

    if (!deflection_fresh_ || !road_fresh_ || !deflection_plausible_ || config_error_ != nullptr) {
      // The estimate cannot follow the vehicle: stop, flag, and restart from the measurement when
      // the inputs return (an observer coasting on its model alone drifts, and one fed a frozen
      // sensor is silently wrong).
      running_ = false;
      loads_valid_ = false;
    } else {
      if (!running_) start_observer();
      loads_ = observer::estimate_loads(model_, observer_.x1(), observer_.x2(), in);
      loads_valid_ = loads_.load_N.allFinite();
      const observer::StepStatus st = observer_.step(y_, in, dt);
      ++counters_.observer_steps;
      if (st == observer::StepStatus::kOk) convergence_.update(observer_.innovation());
      if (st == observer::StepStatus::kReset) {
        ++counters_.observer_restarts;
        convergence_.restart();
      }
      if (st == observer::StepStatus::kRejectedInput) ++counters_.observer_rejected_steps;
    }
    send_due_frames();
    ++step_count_;
  }

  /// The ObserverConverged flag: the estimate has converged from its start-up error since the
  /// last (re)start and its innovations have not since stayed far outside their bands
  /// (EcuConfig::converged_dwell_steps); false while the observer is stopped.
  bool converged() const { return running_ && convergence_.converged(); }
  bool loads_valid() const { return loads_valid_; }
  const observer::LoadEstimate<S>& loads() const { return loads_; }
  const Observer& observer_state() const { return observer_; }
  const EcuCounters& counters() const { return counters_; }
  const EcuConfig& config() const { return config_; }
  bool deflection_fresh() const { return deflection_fresh_; }
  bool road_fresh() const { return road_fresh_; }
  bool lateral_fresh() const { return lateral_fresh_; }
  bool speed_fresh() const { return speed_fresh_; }
  bool deflection_plausible() const { return deflection_plausible_; }
  /// config_problem() of the configuration given (nullptr: it is the one running).
  const char* config_error() const { return config_error_; }

 private:
  // The defaults, with the own address and road mode of `c` (both always usable).
  static EcuConfig safe_config(const EcuConfig& c) {
    EcuConfig d = default_ecu_config();
    d.own_source = c.own_source;
    d.road_mode = c.road_mode;
    return d;
  }

  static typename Observer::Gains gains(const EcuConfig& c) {
    Vector band;
    for (int i = 0; i < observer::kWheelCount; ++i) band[i] = S(c.deflection_band_m);
    band[6] = S(c.heave_band_m);
    band[7] = S(c.roll_band_rad);
    return observer::tune_gains<S, 8>(band, S(6.283185307179586) * S(c.bandwidth_hz), S(c.damping), c.switching);
  }

  // Observer periods that passed since the last step, counted against a schedule of steps one
  // tick_us apart rather than from tick to tick: jitter counts nothing, a late tick counts every
  // period it lost, and the periods summed over any stretch of steps equal the time elapsed to
  // within half a period. The road delay line advances the travelled distance by them: a late
  // step must move the road by the distance really travelled, or every axle would read the road
  // that many periods behind until fresh preview reached it (docs/robustness.md). 0 when a step
  // comes a second time in one period (after a jittered late one). The schedule follows the
  // loop's mean phase (1/64 of each step's deviation once settled): anchored to the first step alone,
  // a first step that happened to be late would make every early one look like two periods.
  // A clock that went back or jumped further than the cap starts a new schedule at this step.
  // Divides only when late: on a Cortex-M a 64-bit division is a library call.
  std::uint32_t periods_since_last_step(std::uint64_t now_us, std::uint32_t& missed) {
    const std::uint64_t tick = config_.tick_us;
    if (!have_stepped_ || now_us + tick / 2 < schedule_us_) {
      schedule_us_ = now_us;
      phase_weight_ = 1;
      return 1;
    }
    const std::uint64_t since = now_us + tick / 2 - schedule_us_;  // half a period ahead: rounds
    std::uint64_t periods = since < tick ? 0 : (since < 2 * tick ? 1 : since / tick);
    if (periods > 1) missed = periods - 1 > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<std::uint32_t>(periods - 1);
    if (periods > kMaxPeriodsPerStep) {
      schedule_us_ = now_us;
      phase_weight_ = 1;
      return kMaxPeriodsPerStep;
    }
    schedule_us_ += periods * tick;
    // The mean of the deviations over the first 64 steps, then an exponential mean over 64. A
    // 32-bit division: the deviation is within half a period.
    const auto deviation_us = static_cast<std::int32_t>(static_cast<std::int64_t>(now_us - schedule_us_));
    if (phase_weight_ < 64) ++phase_weight_;
    schedule_us_ += static_cast<std::uint64_t>(static_cast<std::int64_t>(deviation_us / phase_weight_));
    return static_cast<std::uint32_t>(periods);
  }

  // Notes which of the measured coordinates first..first+count-1 changed in the frame just
  // decoded into y_ (a decoded raw value is exactly reproducible, so == compares bits).
  void note_changes(int first, int count, std::uint64_t now_us) {
    for (int i = first; i < first + count; ++i) {
      if (changed_us_[i] == kNever || y_[i] != last_y_[i]) {
        last_y_[i] = y_[i];
        changed_us_[i] = now_us;
      }
    }
  }

  // False while some measured coordinate has been frozen for longer than stuck_timeout_us with
  // the truck moving. The clock of each coordinate runs only while moving: standing still, a
  // frozen value is normal, and the first metres after a stop must not count it.
  bool deflections_plausible(std::uint64_t now_us) {
    if (config_.stuck_timeout_us == 0) return true;
    const bool moving = speed_fresh_ && speed_mps_ >= S(config_.stuck_min_speed_mps);
    bool ok = true;
    for (int i = 0; i < kMeasuredCount; ++i) {
      if (changed_us_[i] == kNever) continue;
      if (!moving || now_us < changed_us_[i]) {
        changed_us_[i] = now_us;
      } else if (now_us - changed_us_[i] > config_.stuck_timeout_us) {
        ok = false;
      }
    }
    if (!ok && deflection_plausible_) ++counters_.stuck_detections;
    return ok;
  }

  static bool fresh(const std::uint64_t& rx_us, std::uint32_t timeout_us, std::uint64_t now_us) {
    return rx_us != kNever && now_us - rx_us <= timeout_us;
  }

  bool source_allowed(int msg, std::uint8_t sa) const {
    for (int k = 0; k < config_.allowed_count[msg] && k < 4; ++k) {
      if (config_.allowed_sources[msg][k] == sa) return true;
    }
    return false;
  }

  void handle(const hal::CanFrame& f, std::uint64_t now_us) {
    ++counters_.frames_received;
    if (f.error) {
      ++counters_.rejected_format;
      return;
    }
    if (!f.extended) {  // J1939 is 29-bit only: 11-bit frames belong to other protocols
      ++counters_.frames_ignored;
      return;
    }
    const protocol::MessageId id = protocol::find_message(protocol::pgn_of(f.id));
    if (id == protocol::kMessageCount) {
      ++counters_.frames_ignored;
      return;
    }
    const protocol::MessageDef& msg = protocol::kMessages[id];
    const std::uint8_t sa = protocol::source_of(f.id);
    if (msg.direction == protocol::Direction::kFromEcu) {
      if (sa != config_.own_source) ++counters_.rejected_source;  // someone else claims our outputs
      else ++counters_.frames_ignored;                            // our own frames, looped back
      return;
    }
    if (f.remote) {
      ++counters_.rejected_format;
      return;
    }
    if (!source_allowed(id, sa)) {
      ++counters_.rejected_source;
      return;
    }
    if (f.dlc != msg.dlc) {
      ++counters_.rejected_dlc;
      return;
    }
    switch (id) {
      case protocol::kMsgSuspensionA:
        if (decode_all(msg, f.data, &y_[0])) {
          note_changes(0, 4, now_us);
          susp_a_rx_ = now_us;
          got_a_since_step_ = true;
        }
        break;
      case protocol::kMsgSuspensionB:
        if (decode_all(msg, f.data, &y_[4])) {
          note_changes(4, 4, now_us);
          susp_b_rx_ = now_us;
          got_b_since_step_ = true;
        }
        break;
      case protocol::kMsgCcvs: {
        S kmh;
        if (decode_one(msg.signals[0], f.data, kmh)) {
          speed_mps_ = kmh / S(3.6);
          speed_rx_ = now_us;
        }
        break;
      }
      case protocol::kMsgVdc2: {
        S ay;
        if (decode_one(msg.signals[2], f.data, ay)) {
          lateral_accel_mps2_ = ay;
          lateral_rx_ = now_us;
        }
        break;
      }
      case protocol::kMsgRoadPreview: {
        if (config_.road_mode != RoadMode::kPreview) break;
        const std::int16_t counter = counter_of(msg.signals[2], f.data);
        S v[2];
        if (!stale(counter, preview_rx_, now_us) && decode_first(msg, 2, f.data, v)) {
          preview_[0] = v[0];
          preview_[1] = v[1];
          preview_rx_ = now_us;
          preview_pending_ = true;
          take_counter(counter);
        }
        break;
      }
      case protocol::kMsgRoadWheelA:
        if (config_.road_mode == RoadMode::kPerWheel && decode_all(msg, f.data, &wheel_road_[0])) road_a_rx_ = now_us;
        break;
      case protocol::kMsgRoadWheelB: {
        if (config_.road_mode != RoadMode::kPerWheel) break;
        const std::int16_t counter = counter_of(msg.signals[2], f.data);
        if (!stale(counter, road_b_rx_, now_us) && decode_first(msg, 2, f.data, &wheel_road_[4])) {
          road_b_rx_ = now_us;
          take_counter(counter);
        }
        break;
      }
      default:
        ++counters_.frames_ignored;
        break;
    }
  }

  // Decodes every signal into out[]; rejects the whole frame if any is unusable, so a partly
  // valid frame never mixes new and stale values.
  template <class Out>
  bool decode_all(const protocol::MessageDef& msg, const std::uint8_t* data, Out* out) {
    return decode_first(msg, msg.signal_count, data, out);
  }
  // The first `count` signals (the rest are optional, e.g. a sample counter).
  template <class Out>
  bool decode_first(const protocol::MessageDef& msg, std::uint8_t count, const std::uint8_t* data, Out* out) {
    S tmp[8];
    for (std::uint8_t k = 0; k < count; ++k) {
      const auto d = protocol::decode_signal<S>(msg.signals[k], data);
      if (d.status != protocol::SignalStatus::kValid) {
        ++counters_.rejected_value;
        return false;
      }
      tmp[k] = d.value;
    }
    for (std::uint8_t k = 0; k < count; ++k) out[k] = tmp[k];
    return true;
  }
  // The optional rolling sample counter of a road frame, decoded once per frame: -1 when absent
  // (not available, which is fine) or unusable (garbage is not used).
  std::int16_t counter_of(const protocol::SignalDef& sig, const std::uint8_t* data) const {
    const auto d = protocol::decode_signal<S>(sig, data);
    return d.status == protocol::SignalStatus::kValid ? static_cast<std::int16_t>(d.value) : std::int16_t(-1);
  }
  void take_counter(std::int16_t counter) {
    if (counter < 0) return;
    pending_counter_ = counter;
    road_counter_ = counter;
  }
  // A road frame whose sample counter is the last one's or older (a repeated or overtaken
  // frame) would write an old elevation at the present distance: the road under every axle
  // would carry it until it had passed under the last one. Judged only while the road input is
  // fresh: after a silence the counter may be anywhere. Without a counter nothing is stale.
  bool stale(std::int16_t counter, std::uint64_t last_rx_us, std::uint64_t now_us) {
    if (counter < 0 || road_counter_ < 0 || !fresh(last_rx_us, config_.road_timeout_us, now_us)) return false;
    std::int32_t ahead = static_cast<std::int32_t>(counter) - road_counter_;
    if (ahead < 0) ahead += kSampleCounterModulo;
    if (ahead != 0 && ahead < kSampleCounterModulo / 2) return false;
    ++counters_.stale_frames;
    return true;
  }
  bool decode_one(const protocol::SignalDef& sig, const std::uint8_t* data, S& out) {
    const auto d = protocol::decode_signal<S>(sig, data);
    if (d.status != protocol::SignalStatus::kValid) {
      ++counters_.rejected_value;
      return false;
    }
    out = d.value;
    return true;
  }

  // Fills the road inputs of this instant; false when the road under some axle is unknown.
  // `periods` is how many observer periods have passed since the last step (1 unless late).
  bool road_inputs(std::uint64_t now_us, S dt, std::uint32_t periods, typename Model::Inputs& in) {
    if (config_.road_mode == RoadMode::kPerWheel) {
      const bool ok = fresh(road_a_rx_, config_.road_timeout_us, now_us) && fresh(road_b_rx_, config_.road_timeout_us, now_us);
      for (int i = 0; i < observer::kWheelCount; ++i) {
        in.road_m[i] = wheel_road_[i];
        // A bench gives no preview: the rate is a backward difference (docs/firmware.md).
        in.road_rate_mps[i] = have_previous_road_ ? (wheel_road_[i] - previous_road_[i]) / dt : S(0);
        previous_road_[i] = wheel_road_[i];
      }
      have_previous_road_ = ok;
      return ok;
    }
    if (!speed_fresh_ || !fresh(preview_rx_, config_.road_timeout_us, now_us)) {
      road_.clear();
      return false;
    }
    // Compensated (Kahan) sum: a plain float sum drifts by 0.1 mm in 18 m at 80 km/h (the
    // increment is rounded to the running total's ulp every tick), which moves the road under
    // the axles against a double build (docs/targets.md, "Float against double").
    const S increment_m = speed_mps_ * dt * static_cast<S>(periods) - distance_carry_m_;
    const S distance_m = distance_m_ + increment_m;
    distance_carry_m_ = (distance_m - distance_m_) - increment_m;
    distance_m_ = distance_m;
    while (distance_m_ > RoadDelayLine<S>::rebase_threshold_m()) {  // more than once only after a late tick
      distance_m_ -= RoadDelayLine<S>::rebase_step_m();
      road_.rebase();
    }
    if (preview_pending_) {
      road_.write(distance_m_ + S(config_.preview_distance_m), preview_[0], preview_[1]);
      preview_pending_ = false;
    }
    // Central difference over one bin each side: the road ahead of each axle is already known.
    const S h = RoadDelayLine<S>::kSpacing_m;
    for (int j = 0; j < observer::kAxleCount; ++j) {
      const S s = distance_m_ - axle_behind_m_[j];
      for (int side = 0; side < 2; ++side) {
        S u, ua, ub;
        if (!road_.read(s, side, u) || !road_.read(s + h, side, ua) || !road_.read(s - h, side, ub)) return false;
        in.road_m[2 * j + side] = u;
        in.road_rate_mps[2 * j + side] = speed_mps_ * (ua - ub) / (S(2) * h);
      }
    }
    return true;
  }

  void start_observer() {
    Vector x1 = y_;
    for (int i = 0; i < observer::kWheelCount; ++i) x1[i] += S(config_.start_offset_deflection_m);
    x1[6] += S(config_.start_offset_heave_m);
    x1[7] += S(config_.start_offset_roll_rad);
    observer_.reset(x1, Vector::Zero());
    convergence_.restart();
    running_ = true;
    ++counters_.observer_restarts;
  }

  void send(protocol::MessageId id, const S* values, const bool* available) {
    hal::CanFrame f;
    const protocol::MessageDef& msg = protocol::kMessages[id];
    f.id = protocol::make_j1939_id(msg.priority, msg.pgn, config_.own_source);
    f.extended = true;
    f.dlc = msg.dlc;
    protocol::encode_message(msg, values, available, f.data);
    if (bus_.send(f) == hal::CanStatus::kOk) ++counters_.frames_sent;
    else ++counters_.send_failures;
  }

  // With a sample counter, the fast frames go out in phase with it (250 is a multiple of their
  // period in ticks), so a lockstep peer knows which sample each answer belongs to.
  bool due(protocol::MessageId id) const {
    const std::uint32_t period = period_steps_[id];
    if (sample_counter_ >= 0 && 250u % period == 0) return static_cast<std::uint32_t>(sample_counter_) % period == 0;
    return step_count_ % period == 0;
  }

  void send_due_frames() {
    const bool lv = loads_valid_;
    const bool av[4] = {lv, lv, lv, lv};
    if (due(protocol::kMsgLoadsA)) {
      const S v[4] = {loads_.load_N[0], loads_.load_N[1], loads_.load_N[2], loads_.load_N[3]};
      send(protocol::kMsgLoadsA, v, av);
    }
    if (due(protocol::kMsgLoadsB)) {
      const S v[4] = {loads_.load_N[4], loads_.load_N[5], loads_.vehicle_ltr, S(sample_counter_ < 0 ? 0 : sample_counter_)};
      const bool avb[4] = {lv, lv, lv, sample_counter_ >= 0};
      send(protocol::kMsgLoadsB, v, avb);
    }
    if (due(protocol::kMsgLtr)) {
      const S v[4] = {loads_.axle_ltr[0], loads_.axle_ltr[1], loads_.axle_ltr[2], loads_.vehicle_ltr};
      send(protocol::kMsgLtr, v, av);
    }
    const bool r = running_;
    const bool rv[4] = {r, r, r, r};
    const Vector& x1 = observer_.x1();
    const Vector& x2 = observer_.x2();
    if (due(protocol::kMsgRatesA)) send(protocol::kMsgRatesA, &x2[0], rv);
    if (due(protocol::kMsgRatesB)) send(protocol::kMsgRatesB, &x2[4], rv);
    if (due(protocol::kMsgStateA)) send(protocol::kMsgStateA, &x1[0], rv);
    if (due(protocol::kMsgStateB)) send(protocol::kMsgStateB, &x1[4], rv);
    if (due(protocol::kMsgVehicleWeight)) {
      for (int j = 0; j < observer::kAxleCount; ++j) {
        const S v[4] = {S((j + 1) * 16 + 0xF), (loads_.load_N[2 * j] + loads_.load_N[2 * j + 1]) / g_, S(0), S(0)};
        const bool a[4] = {true, lv, false, false};
        send(protocol::kMsgVehicleWeight, v, a);
      }
    }
    // The status frame at its period, and at once (rate-limited) when an input or validity flag
    // changes, so a consumer learns what is wrong within the input's timeout, not up to a status
    // period later. ObserverConverged too: it latches, so a change is news (a restart, a fault).
    const std::uint8_t flags = static_cast<std::uint8_t>((deflection_fresh_ ? 1 : 0) | (speed_fresh_ ? 2 : 0) |
                                                         (lateral_fresh_ ? 4 : 0) | (road_fresh_ ? 8 : 0) |
                                                         (loads_valid_ ? 16 : 0) | (deflection_plausible_ ? 32 : 0) |
                                                         (converged() ? 64 : 0));
    const bool changed = have_sent_status_ && flags != sent_status_flags_ &&
                         static_cast<std::uint64_t>(step_count_ - status_step_) * config_.tick_us >= config_.status_min_gap_us;
    if (due(protocol::kMsgStatus) || changed) {
      sent_status_flags_ = flags;
      have_sent_status_ = true;
      status_step_ = step_count_;
      const S v[12] = {S(converged() ? 1 : 0),
                       S(deflection_fresh_ ? 1 : 0),
                       S(speed_fresh_ ? 1 : 0),
                       S(lateral_fresh_ ? 1 : 0),
                       S(road_fresh_ ? 1 : 0),
                       S(loads_valid_ ? 1 : 0),
                       S(config_.road_mode == RoadMode::kPerWheel ? 1 : 0),
                       S(deflection_plausible_ ? 1 : 0),
                       // J1939 reserves the top of each raw range: counters wrap below it.
                       S(counters_.rejected_total() % 64256u),
                       S(counters_.missed_periods % 64256u),
                       S(status_sequence_ % 251u),
                       S(counters_.observer_restarts % 251u)};
      send(protocol::kMsgStatus, v, nullptr);
      ++status_sequence_;
    }
  }

  static constexpr std::uint64_t kNever = ~std::uint64_t(0);
  static constexpr std::uint32_t kMaxPeriodsPerStep = 1000;
  static constexpr std::int32_t kSampleCounterModulo = 250;
  static constexpr int kMeasuredCount = 8;  ///< six deflections, the tractor's heave and roll  ///< the table's SampleCounter range

  const char* config_error_;
  EcuConfig config_;
  Model model_;
  Observer observer_;
  observer::ConvergenceMonitor<S, 8> convergence_;
  hal::CanBus& bus_;
  S g_;
  S axle_behind_m_[observer::kAxleCount] = {};
  std::uint32_t period_steps_[protocol::kMessageCount] = {};
  EcuCounters counters_;

  Vector y_ = Vector::Zero();
  std::uint64_t susp_a_rx_ = kNever, susp_b_rx_ = kNever, speed_rx_ = kNever, lateral_rx_ = kNever;
  std::uint64_t preview_rx_ = kNever, road_a_rx_ = kNever, road_b_rx_ = kNever;
  bool got_a_since_step_ = false, got_b_since_step_ = false;
  S speed_mps_ = S(0), lateral_accel_mps2_ = S(0);
  S preview_[2] = {S(0), S(0)};
  bool preview_pending_ = false;
  std::int16_t pending_counter_ = -1, sample_counter_ = -1;
  std::int16_t road_counter_ = -1;  ///< the newest road frame's sample counter (-1: none yet)
  S wheel_road_[observer::kWheelCount] = {};
  S previous_road_[observer::kWheelCount] = {};
  bool have_previous_road_ = false;
  RoadDelayLine<S> road_;
  S distance_m_ = S(0);
  S distance_carry_m_ = S(0);  ///< what the float sum distance_m_ has not absorbed yet

  bool have_stepped_ = false;
  std::uint64_t schedule_us_ = 0;  ///< when this step was due on the schedule
  std::int32_t phase_weight_ = 1;  ///< steps averaged into the schedule's phase (up to 64)
  std::uint32_t step_count_ = 0;
  std::uint32_t status_sequence_ = 0;
  std::uint32_t status_step_ = 0;  ///< step_count_ at the last status frame
  std::uint8_t sent_status_flags_ = 0;
  bool have_sent_status_ = false;
  S last_y_[kMeasuredCount] = {};
  std::uint64_t changed_us_[kMeasuredCount] = {kNever, kNever, kNever, kNever, kNever, kNever, kNever, kNever};
  bool running_ = false, loads_valid_ = false;
  bool deflection_fresh_ = false, speed_fresh_ = false, lateral_fresh_ = false, road_fresh_ = false;
  bool deflection_plausible_ = true;
  observer::LoadEstimate<S> loads_;
};

}  // namespace wheelload::app
