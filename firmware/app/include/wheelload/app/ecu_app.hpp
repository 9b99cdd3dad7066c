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
/// elapsed (LoopSchedule).
///
/// EcuApp composes parts with one job each:
///   ecu_config.hpp      EcuConfig and config_problem()
///   input_decoder.hpp   J1939 frames -> the newest typed value of each input, with its time
///   input_health.hpp    the health flags as one word of named bits; the stuck-sensor check
///   loop_schedule.hpp   how many observer periods each step stands for
///   road_input.hpp      the road under every wheel (per wheel, or preview through the delay line)
///   output_encoder.hpp  the frames due at each step, the status frame
///   ecu_counters.hpp    what is counted
#include <cstdint>

#include "wheelload/app/ecu_config.hpp"
#include "wheelload/app/ecu_counters.hpp"
#include "wheelload/app/input_decoder.hpp"
#include "wheelload/app/input_health.hpp"
#include "wheelload/app/loop_schedule.hpp"
#include "wheelload/app/output_encoder.hpp"
#include "wheelload/app/road_input.hpp"
#include "wheelload/hal/can_bus.hpp"
#include "wheelload/observer/convergence_monitor.hpp"
#include "wheelload/observer/load_estimator.hpp"
#include "wheelload/observer/sliding_mode_observer.hpp"

namespace wheelload::app {

template <typename S>
class EcuApp {
 public:
  using Model = observer::VehicleModel<S, 1>;
  using Vector = typename Model::Vector;
  using Observer = observer::SlidingModeObserver<Model>;

  /// Runs on `config` if config_problem() accepts it, else on fallback_config(config) with the
  /// loads never valid (config_error() says why). Keeps a reference to `bus`.
  EcuApp(const EcuConfig& config, const observer::VehicleParams& params, hal::CanBus& bus)
      : config_error_(config_problem(config)),
        config_(config_error_ ? fallback_config(config) : config),
        model_(params),
        observer_(model_, gains(config_)),
        convergence_(observer_.gains().boundary_layer, config_.converged_dwell_steps,
                     S(config_.converged_lost_band_factor), config_.converged_lost_steps),
        bus_(bus),
        decoder_(config_),
        road_(params),
        encoder_(config_, bus, S(params.gravity_mps2)) {}

  EcuApp(const EcuApp&) = delete;  // the parts keep references to config_
  EcuApp& operator=(const EcuApp&) = delete;

  /// receive(now_us), then step(now_us).
  void tick(std::uint64_t now_us) {
    receive(now_us);
    step(now_us);
  }

  /// Drains at most max_frames_per_receive frames from the bus (receive_budget_hits counts the
  /// times it stopped at the budget); with sync_to_sensor, stops once sample_ready().
  void receive(std::uint64_t now_us) {
    for (std::uint16_t n = 0; n < config_.max_frames_per_receive; ++n) {
      hal::CanFrame f;
      if (bus_.receive(f) != hal::CanStatus::kOk) return;
      decoder_.handle(f, now_us, counters_);
      if (config_.sync_to_sensor && sample_ready()) return;
    }
    ++counters_.receive_budget_hits;
  }

  /// Both suspension frames arrived since the last step.
  bool sample_ready() const { return decoder_.sample_ready(); }

  /// One observer period at now_us (see the top of this file).
  void step(std::uint64_t now_us) {
    std::uint32_t missed = 0;
    std::uint32_t periods = schedule_.periods_since_last_step(now_us, config_.tick_us, missed);
    if (config_.sync_to_sensor) periods_from_sample_counter(decoder_.pending_counter(), sample_counter_, periods, missed);
    counters_.missed_periods += missed;
    sample_counter_ = decoder_.pending_counter();  // the sample this step answers (-1: no counter)
    decoder_.begin_step();
    const S dt = static_cast<S>(config_.tick_us) * S(1e-6);

    health_.set(InputHealth::kDeflectionFresh, decoder_.deflection_fresh(now_us));
    health_.set(InputHealth::kSpeedFresh, decoder_.speed_fresh(now_us));
    health_.set(InputHealth::kLateralFresh, decoder_.lateral_fresh(now_us));
    health_.set(InputHealth::kDeflectionPlausible, deflections_plausible(now_us));

    typename Model::Inputs in;
    health_.set(InputHealth::kRoadFresh,
                road_.inputs(config_, decoder_, health_.speed_fresh(), now_us, dt, periods, in));
    // Without a fresh lateral acceleration the model runs without it (it only drives the
    // prediction; the loads come from the measured positions) and the status frame says so.
    in.lateral_accel_mps2 = health_.lateral_fresh() ? decoder_.lateral_accel_mps2() : S(0);

    if (!health_.deflection_fresh() || !health_.road_fresh() || !health_.deflection_plausible() ||
        config_error_ != nullptr) {
      // The estimate cannot follow the vehicle: stop, flag, and restart from the measurement when
      // the inputs return (an observer coasting on its model alone drifts, and one fed a frozen
      // sensor is silently wrong).
      running_ = false;
      health_.set(InputHealth::kLoadsValid, false);
    } else {
      if (!running_) start_observer();
      loads_ = observer::estimate_loads(model_, observer_.x1(), observer_.x2(), in);
      health_.set(InputHealth::kLoadsValid, loads_.load_N.allFinite());
      const observer::StepStatus st = observer_.step(decoder_.measured(), in, dt);
      ++counters_.observer_steps;
      if (st == observer::StepStatus::kOk) convergence_.update(observer_.innovation());
      if (st == observer::StepStatus::kReset) {
        ++counters_.observer_restarts;
        convergence_.restart();
      }
      if (st == observer::StepStatus::kRejectedInput) ++counters_.observer_rejected_steps;
    }
    health_.set(InputHealth::kConverged, converged());
    encoder_.send_due({loads_, observer_.x1(), observer_.x2(), running_, health_, sample_counter_, counters_}, counters_);
  }

  /// The ObserverConverged flag: the estimate has converged from its start-up error since the
  /// last (re)start and its innovations have not since stayed far outside their bands
  /// (EcuConfig::converged_dwell_steps); false while the observer is stopped.
  bool converged() const { return running_ && convergence_.converged(); }
  /// The health word of the last step: the bits the status frame sends.
  InputHealth health() const { return health_; }
  bool loads_valid() const { return health_.loads_valid(); }
  const observer::LoadEstimate<S>& loads() const { return loads_; }
  const Observer& observer_state() const { return observer_; }
  const EcuCounters& counters() const { return counters_; }
  const EcuConfig& config() const { return config_; }
  bool deflection_fresh() const { return health_.deflection_fresh(); }
  bool road_fresh() const { return health_.road_fresh(); }
  bool lateral_fresh() const { return health_.lateral_fresh(); }
  bool speed_fresh() const { return health_.speed_fresh(); }
  bool deflection_plausible() const { return health_.deflection_plausible(); }
  /// config_problem() of the configuration given (nullptr: it is the one running).
  const char* config_error() const { return config_error_; }

 private:
  static typename Observer::Gains gains(const EcuConfig& c) {
    Vector band;
    for (int i = 0; i < observer::kWheelCount; ++i) band[i] = S(c.deflection_band_m);
    band[Model::heave_index(0)] = S(c.heave_band_m);
    band[Model::roll_index(0)] = S(c.roll_band_rad);
    return observer::tune_gains<S, Model::kDof>(band, S(6.283185307179586) * S(c.bandwidth_hz), S(c.damping),
                                                c.switching);
  }

  // False while some measured coordinate has been frozen for longer than stuck_timeout_us with
  // the truck moving (StuckDetector); counts each time it becomes so.
  bool deflections_plausible(std::uint64_t now_us) {
    if (config_.stuck_timeout_us == 0) return true;
    const bool moving = health_.speed_fresh() && decoder_.speed_mps() >= S(config_.stuck_min_speed_mps);
    const bool ok = decoder_.stuck().plausible(now_us, moving, config_.stuck_timeout_us);
    if (!ok && health_.deflection_plausible()) ++counters_.stuck_detections;
    return ok;
  }

  void start_observer() {
    Vector x1 = decoder_.measured();
    for (int i = 0; i < observer::kWheelCount; ++i) x1[i] += S(config_.start_offset_deflection_m);
    x1[Model::heave_index(0)] += S(config_.start_offset_heave_m);
    x1[Model::roll_index(0)] += S(config_.start_offset_roll_rad);
    observer_.reset(x1, Vector::Zero());
    convergence_.restart();
    running_ = true;
    ++counters_.observer_restarts;
  }

  const char* config_error_;
  EcuConfig config_;
  Model model_;
  Observer observer_;
  observer::ConvergenceMonitor<S, Model::kDof> convergence_;
  hal::CanBus& bus_;
  InputDecoder<S> decoder_;
  RoadInput<S> road_;
  OutputEncoder<S> encoder_;
  LoopSchedule schedule_;
  EcuCounters counters_;
  InputHealth health_;
  std::int16_t sample_counter_ = -1;  ///< the sample the last step answered (-1: no counter)
  bool running_ = false;
  observer::LoadEstimate<S> loads_;
};

}  // namespace wheelload::app
