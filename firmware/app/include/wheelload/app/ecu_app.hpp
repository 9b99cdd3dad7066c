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
///   rollover_monitor.hpp the predicted LTR, time to rollover, warning level, baseline (WL_ROLLOVER)
///   ecu_counters.hpp    what is counted
///   diagnostic_trouble_codes.hpp, diagnostic_messages.hpp  every fault as a J1939 DTC; DM1/DM2/DM11, TP.BAM
#include <cstdint>

#include "wheelload/app/ecu_config.hpp"
#include "wheelload/app/ecu_counters.hpp"
#include "wheelload/app/diagnostic_messages.hpp"
#include "wheelload/app/diagnostic_trouble_codes.hpp"
#include "wheelload/app/input_decoder.hpp"
#include "wheelload/app/input_health.hpp"
#include "wheelload/app/loop_schedule.hpp"
#include "wheelload/app/output_encoder.hpp"
#include "wheelload/app/payload_monitor.hpp"
#include "wheelload/app/road_input.hpp"
#include "wheelload/app/rollover_monitor.hpp"
#include "wheelload/hal/can_bus.hpp"
#include "wheelload/observer/convergence_monitor.hpp"
#include "wheelload/observer/integrity_monitor.hpp"
#include "wheelload/observer/pitch_estimator.hpp"
#include "wheelload/observer/load_estimator.hpp"
#include "wheelload/observer/sliding_mode_observer.hpp"

namespace wheelload::app {

template <typename S>
class EcuApp {
 public:
  using Model = observer::VehicleModel<S, 1>;
  using Vector = typename Model::Vector;
  using Observer = observer::SlidingModeObserver<Model>;
  using Pitch = observer::PitchEstimator<S>;

  /// Runs on `config` if config_problem() accepts it, else on fallback_config(config) with the
  /// loads never valid (config_error() says why). Keeps a reference to `bus`.
  /// `designed`: a pitch estimator already designed for these parameters and geometry (a host
  /// that builds many applications, e.g. a fuzzer, designs once); used when its tuning is the
  /// one `config` asks for, else the application designs its own.
  EcuApp(const EcuConfig& config, const observer::VehicleParams& params, hal::CanBus& bus,
         const observer::TruckSensorGeometry& geometry = {}, const observer::generated::PitchExtraParams& extra = {},
         const observer::PitchEstimator<S>* designed = nullptr)
      : EcuApp(config, describe(params, geometry, extra), bus, CalibrationStatus::kOk, designed) {}

  /// Runs on a vehicle description (a vehicle file on a host, the calibration record on an MCU;
  /// issue 15): the estimator designed for its design payload with the calibration's spring
  /// rates, the ride heights taken against the calibrated unladen datum. `calibration`: what the
  /// port found when it read the record; anything but kOk means `vehicle` is a stand-in and the
  /// loads are never valid (config_error() and WL_STATUS_B say why).
  EcuApp(const EcuConfig& config, const observer::VehicleDescription& vehicle, hal::CanBus& bus,
         CalibrationStatus calibration = CalibrationStatus::kOk, const observer::PitchEstimator<S>* designed = nullptr)
      : EcuApp(config, vehicle, observer::calibrated_vehicle(vehicle), bus, vehicle.geometry, vehicle.extra, designed) {
    calibration_ = calibration;
    if (const char* why = calibration_refusal(calibration)) refuse_loads(why);
    if (const char* why = observer::description_problem(vehicle)) refuse_loads(why);
  }

 private:
  EcuApp(const EcuConfig& config, const observer::VehicleDescription& vehicle, const observer::VehicleParams& params,
         hal::CanBus& bus, const observer::TruckSensorGeometry& geometry, const observer::generated::PitchExtraParams& extra,
         const observer::PitchEstimator<S>* designed)
      : config_error_(config_problem(config) != nullptr ? config_problem(config) : observer::geometry_problem(geometry)),
        config_(config_error_ ? fallback_config(config) : config),
        observer_(Model(params), gains(config_)),
        convergence_(observer_.gains().boundary_layer, config_.converged_dwell_steps,
                     S(config_.converged_lost_band_factor), config_.converged_lost_steps),
        pitch_(designed != nullptr && same_design(designed->tuning(), pitch_tuning(config_))
                   ? *designed
                   : Pitch(params, extra, geometry, pitch_tuning(config_))),
        integrity_(integrity_window(config_), S(config_.integrity_limit), integrity_lost(config_)),
        bus_(bus),
        decoder_(config_),
        road_(params, config_.estimator == EstimatorKind::kSeed8Dof ? nullptr : &geometry),
        encoder_(config_, bus),
        payload_(vehicle, config_),
        seed_weights_(compiled_static_weights(params, geometry)),
        geometry_(geometry),
        rollover_(config_.rollover, rollover_vehicle(params)) {
    {
      // The baseline's CG height from the payload estimate: the empty semitrailer's and the
      // payload's (at its design height: the payload monitor estimates the mass, not the height).
      // (in S: double arithmetic is software on the M4F's single-precision FPU)
      const S whole_kg = S(vehicle.vehicle.semitrailer.mass_kg), payload_kg = S(vehicle.design_payload.mass_kg);
      payload_cg_height_m_ = S(vehicle.design_payload.cg_height_m);
      tare_kg_ = whole_kg - payload_kg;
      tare_cg_height_m_ = tare_kg_ > S(0) ? (whole_kg * S(vehicle.vehicle.semitrailer.cg_height_m) - payload_kg * payload_cg_height_m_) / tare_kg_
                                         : S(vehicle.vehicle.semitrailer.cg_height_m);
    }
    const observer::DatumCompression datum = observer::design_compression_from_datum(vehicle);
    for (int i = 0; i < observer::kWheelCount; ++i) datum_compression_m_[i] = S(datum.station_m[i]);
    for (int k = 0; k < observer::kRideHeightCount; ++k) ride_height_offset_m_[k] = S(vehicle.calibration.offset_m[k]);
    const observer::StaticLoads st = observer::static_loads(params);
    for (int i = 0; i < observer::kWheelCount; ++i) static_N_[i] = S(st.wheel_N[i]);
    if (config_error_ == nullptr && config_.estimator != EstimatorKind::kSeed8Dof && !pitch_.design_ok())
      config_error_ = "the pitch estimator's Riccati design did not converge for these parameters";
  }


 public:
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
      const hal::CanStatus st = bus_.receive(f);
      if (st == hal::CanStatus::kError) bus_error_ = true;  // bus off or I/O error: a DTC (BusOff)
      if (st != hal::CanStatus::kOk) return;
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
    if (config_.sync_to_sensor) {
      // The road frame paces the steps and carries the counter: its period in ticks (the seed's
      // 1 kHz suspension feed: one). A 32-bit division, once a step.
      const std::uint32_t ticks_per_sample =
          config_.estimator == EstimatorKind::kSeed8Dof ? 1u : sample_counter_ticks(config_);
      periods_from_sample_counter(decoder_.pending_counter(), sample_counter_, ticks_per_sample, periods, missed);
    }
    counters_.missed_periods += missed;
    // The diagnostics' clock: the periods this step stands for, not the port's clock, so that a
    // clock stepped back (NTP on a bench PC, a replayed log) neither silences DM1 nor freezes the
    // DTC debounces until the clock catches up.
    diagnostics_clock_us_ += std::uint64_t(periods) * config_.tick_us;
    sample_counter_ = decoder_.pending_counter();  // the sample this step answers (-1: no counter)
    decoder_.begin_step();
    const S dt = static_cast<S>(config_.tick_us) * S(1e-6);

    if (config_.estimator == EstimatorKind::kSeed8Dof) {
      step_seed(now_us, dt, periods);
    } else {
      step_pitch(now_us, dt, periods);
    }
    health_.set(InputHealth::kConverged, converged());
    const bool pitch = config_.estimator != EstimatorKind::kSeed8Dof;
    const PayloadState payload_state = pitch && running_ ? payload_.state() : PayloadState::kNotAvailable;
    const PendingRequests requests = decoder_.take_requests();
    // The rollover horizon not on a step that sends the load burst: the two together were the
    // M4F's worst tick (docs/targets.md); the horizon's evaluation waits one step.
    step_rollover(now_us, dt * S(periods == 0 ? 1u : periods), pitch, encoder_.loads_due(sample_counter_));
    encoder_.send_due({loads_, x1_out(), x2_out(), running_, health_, sample_counter_, counters_, model_consistent(),
                       pitch ? payload_.weights(health_.loads_valid()) : seed_weights(), static_cast<std::uint8_t>(calibration_),
                       static_cast<std::uint8_t>(payload_state), requests, rollover_.state()},
                      counters_);
    update_diagnostics(now_us, requests);
  }

  /// The DTCs (diagnostic_trouble_codes.hpp) as of the last step.
  const DtcMonitor& dtcs() const { return dtcs_; }

  /// The ObserverConverged flag: the estimate has converged from its start-up error since the
  /// last (re)start and its innovations have not since stayed far outside their bands
  /// (EcuConfig::converged_dwell_steps); false while the observer is stopped.
  bool converged() const {
    if (config_.estimator == EstimatorKind::kSeed8Dof) return running_ && convergence_.converged();
    return running_ && integrity_.consistent();
  }
  /// The estimator is running (its inputs are all there); its loads may still be flagged.
  bool running() const { return running_; }
  /// The integrity monitor's verdict: the model explains the sensors (observer/integrity_monitor.hpp).
  bool model_consistent() const { return running_ && integrity_.consistent(); }
  const observer::IntegrityMonitor<S>& integrity() const { return integrity_; }
  const Pitch& pitch_estimator() const { return pitch_; }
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
  /// Never valid loads from now on, config_error() saying `why` (a port whose calibration
  /// record was missing or bad runs on the reference description this way; issue 15).
  void refuse_loads(const char* why) {
    if (config_error_ == nullptr) config_error_ = why;
  }
  /// The payload estimate (pitch estimators; app/payload_monitor.hpp).
  const PayloadMonitor<S>& payload() const { return payload_; }
  /// The rollover monitor's state after the last step (WL_ROLLOVER; app/rollover_monitor.hpp):
  /// predicted LTR, time to rollover, warning level, recommended speed, baseline_triggered.
  const RolloverState<S>& rollover() const { return rollover_.state(); }
  const RolloverMonitor<S>& rollover_monitor() const { return rollover_; }
  CalibrationStatus calibration_status() const { return calibration_; }

  /// What EcuApp::config_error() says for a calibration record that was not kOk.
  static constexpr const char* calibration_refusal(CalibrationStatus s) {
    switch (s) {
      case CalibrationStatus::kOk: return nullptr;
      case CalibrationStatus::kMissing: return "calibration record missing: running on the reference vehicle, loads never valid";
      case CalibrationStatus::kCorrupt: return "calibration record corrupt: running on the reference vehicle, loads never valid";
      case CalibrationStatus::kVersion: return "calibration record of another version: running on the reference vehicle, loads never valid";
      case CalibrationStatus::kOutOfRange: return "calibration record out of range: running on the reference vehicle, loads never valid";
      case CalibrationStatus::kNotAvailable: break;
    }
    return "calibration record unreadable";
  }

 private:
  static typename Observer::Gains gains(const EcuConfig& c) {
    Vector band;
    for (int i = 0; i < observer::kWheelCount; ++i) band[i] = S(c.deflection_band_m);
    band[Model::heave_index(0)] = S(c.heave_band_m);
    band[Model::roll_index(0)] = S(c.roll_band_rad);
    return observer::tune_gains<S, Model::kDof>(band, S(6.283185307179586) * S(c.bandwidth_hz), S(c.damping),
                                                c.switching);
  }

  using Forces = typename Pitch::PayloadVector;

  // A description for the parameters-only constructor: the reference description's payload and
  // calibration with these parameters and this layout.
  static observer::VehicleDescription describe(const observer::VehicleParams& params,
                                               const observer::TruckSensorGeometry& geometry,
                                               const observer::generated::PitchExtraParams& extra) {
    observer::VehicleDescription d = observer::reference_description();
    d.vehicle = params;
    d.geometry = geometry;
    d.extra = extra;
    return d;
  }

  // The twelve ride heights against the calibrated datum, lumped per group (the estimator's
  // stations) and taken from the design ride height, where the estimator's q = 0 is: the
  // sensor's calibrated offset out, then the design payload's compression from the datum in.
  void lumped_ride_heights(typename Pitch::Meas& y) const {
    S rh[observer::kRideHeightCount];
    for (int k = 0; k < observer::kRideHeightCount; ++k) rh[k] = decoder_.ride_heights_m()[k] - ride_height_offset_m_[k];
    pitch_.lump_ride_heights(rh, y);
    for (int i = 0; i < observer::kWheelCount; ++i) y[i] += datum_compression_m_[i];
  }

  // The rollover monitor at each step: the loads of this step (flagged when not valid), VDC2,
  // CCVS, the semitrailer IMU's lateral force, and the baseline's CG height from the payload.
  void step_rollover(std::uint64_t now_us, S dt, bool pitch, bool busy_step) {
    RolloverInputs<S> in;
    for (int j = 0; j < observer::kAxleCount; ++j) in.axle_ltr[j] = loads_.axle_ltr[j];
    in.loads_valid = health_.loads_valid();
    in.lateral_accel_mps2 = decoder_.lateral_accel_mps2();
    in.lateral_fresh = health_.lateral_fresh();
    in.yaw_rate_radps = decoder_.yaw_rate_radps();
    in.steering_wheel_angle_rad = decoder_.steering_wheel_angle_rad();
    in.steering_fresh = decoder_.steering_fresh(now_us);
    in.trailer_lateral_mps2 = decoder_.trailer_lateral_mps2();
    in.trailer_lateral_fresh = config_.semitrailer_imu && decoder_.trailer_lateral_fresh(now_us);
    in.speed_mps = decoder_.speed_mps();
    in.speed_fresh = health_.speed_fresh();
    in.cg_height_m = S(0);  // the design's
    if (pitch && running_ && payload_.settled()) {
      const S m = payload_.estimate().mass_kg;
      if (m >= S(0) && tare_kg_ + m > S(0))
        in.cg_height_m = (tare_kg_ * tare_cg_height_m_ + m * payload_cg_height_m_) / (tare_kg_ + m);
    }
    rollover_.step(in, dt, busy_step);
  }

  // The seed's estimator knows no payload: the compiled-in static loads, valid with the loads.
  StaticWeights seed_weights() const {
    StaticWeights w = seed_weights_;
    w.valid = health_.loads_valid();
    return w;
  }

  // The seed's 8-dof observer on WL_SUSPENSION_A/B (EstimatorKind::kSeed8Dof).
  void step_seed(std::uint64_t now_us, S dt, std::uint32_t periods) {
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
      loads_ = observer::estimate_loads(observer_.model(), observer_.x1(), observer_.x2(), in);
      add_declared_sigma();
      health_.set(InputHealth::kLoadsValid, loads_.load_N.allFinite() && integrity_.consistent());
      const observer::StepStatus st = observer_.step(decoder_.measured(), in, dt);
      ++counters_.observer_steps;
      if (st == observer::StepStatus::kOk) {
        convergence_.update(observer_.innovation());
        // The integrity test on the innovations in units of each sensor's one sigma (a third of
        // its band, docs/model.md "Gains").
        Vector r;
        for (int i = 0; i < Model::kDof; ++i) r[i] = S(3) * observer_.innovation()[i] / observer_.gains().boundary_layer[i];
        integrity_.update(r, 0, Model::kDof);
      }
      if (st == observer::StepStatus::kReset) {
        ++counters_.observer_restarts;
        convergence_.restart();
        integrity_.restart();
      }
      if (st == observer::StepStatus::kRejectedInput) ++counters_.observer_rejected_steps;
    }
  }

  // The estimators on the model with pitch, from the truck's own sensors.
  void step_pitch(std::uint64_t now_us, S dt, std::uint32_t periods) {
    const bool trailer_ok = !config_.semitrailer_imu || decoder_.trailer_imu_fresh(now_us);
    health_.set(InputHealth::kDeflectionFresh,
                decoder_.ride_heights_fresh(now_us) && decoder_.tractor_imu_fresh(now_us) && trailer_ok);
    health_.set(InputHealth::kSpeedFresh, decoder_.speed_fresh(now_us));
    health_.set(InputHealth::kLateralFresh, decoder_.lateral_fresh(now_us));
    health_.set(InputHealth::kDeflectionPlausible, ride_heights_plausible(now_us));
    typename Model::Inputs in;
    // A step standing for several periods (a late step, or one road sample's in the
    // sensor-synchronous loop) predicts tick by tick, each tick with the road under the axles
    // there: the first tick's road now, the rest's in the prediction loop.
    const std::uint32_t predictions = periods < kMaxPredictionsPerStep ? periods : kMaxPredictionsPerStep;
    const std::uint32_t first_periods = predictions > 1 ? 1u : periods;
    health_.set(InputHealth::kRoadFresh, road_.inputs(config_, decoder_, health_.speed_fresh(), now_us, dt, first_periods,
                                                      in, periods - first_periods));
    std::uint32_t advanced = first_periods;
    // However the step ends, the travelled distance reaches now_us (a stopped estimator's road
    // must still move with the truck, or the road would never reach the axles).
    const auto finish_distance = [&]() {
      if (advanced < periods) {
        typename Model::Inputs rest;
        static_cast<void>(road_.inputs(config_, decoder_, health_.speed_fresh(), now_us, dt, periods - advanced, rest));
        advanced = periods;
      }
    };
    in.lateral_accel_mps2 = health_.lateral_fresh() ? decoder_.lateral_accel_mps2() : S(0);
    if (!health_.deflection_fresh() || !health_.road_fresh() || !health_.deflection_plausible() ||
        config_error_ != nullptr) {
      finish_distance();
      running_ = false;
      health_.set(InputHealth::kLoadsValid, false);
      return;
    }
    if (!running_) {
      // Start at the statics: the payload kept from before an input gap, else (the first start)
      // the static fit of the ride heights there are now.
      typename Pitch::Meas y0 = Pitch::Meas::Zero();
      lumped_ride_heights(y0);
      if (!payload_.has_estimate() || !config_.estimate_payload) {
        payload_.restart(now_us);
        pitch_.reset_to_static(config_.estimate_payload ? pitch_.payload_from_static(y0) : Forces::Zero());
      } else {
        pitch_.reset_to_static(payload_.forces());
      }
      integrity_.restart();
      running_ = true;
      ++counters_.observer_restarts;
      decoder_.drop_truck_samples();  // what arrived before the start is history
    }
    typename Pitch::Input u;
    for (int i = 0; i < observer::kWheelCount; ++i) {
      u[i] = in.road_m[i];
      u[observer::kWheelCount + i] = in.road_rate_mps[i];
    }
    u[12] = in.lateral_accel_mps2;
    // The IMU's x specific force is the path's (acceleration and grade) plus g times the
    // tractor's pitch against the road: take that out with the estimated pitch.
    u[13] = decoder_.tractor_longitudinal_mps2() +
            S(9.80665) * pitch_.state()[observer::pitch_coord::kTractorPitch];
    ++counters_.observer_steps;
    // One prediction per tick that passed (a late step, or a step per road sample in the
    // sensor-synchronous loop, catches up with the inputs of this step), at most
    // kMaxPredictionsPerStep: a longer stall counts as missed periods and the state jumps.
    for (std::uint32_t k = 0; k < predictions; ++k) {
      if (k > 0) {
        // The next tick's road (the last prediction takes the periods beyond the bound too).
        const std::uint32_t advance = k + 1 == predictions ? periods - advanced : 1u;
        advanced += advance;
        if (!road_.inputs(config_, decoder_, health_.speed_fresh(), now_us, dt, advance, in)) break;
        for (int i = 0; i < observer::kWheelCount; ++i) {
          u[i] = in.road_m[i];
          u[observer::kWheelCount + i] = in.road_rate_mps[i];
        }
      }
      if (!pitch_.predict(u, road_.group_road(), &road_.real_axle_road())) {
        // The loads held are the step before's: not this instant's, so not valid now.
        ++counters_.observer_rejected_steps;
        health_.set(InputHealth::kLoadsValid, false);
        finish_distance();
        return;
      }
    }
    finish_distance();
    typename Pitch::Meas y = Pitch::Meas::Zero(), w = Pitch::Meas::Zero();
    {
      const bool moving = !health_.speed_fresh() || decoder_.speed_mps() >= S(config_.standstill_speed_mps);
      pitch_.hold_payload(payload_.weighed_at_standstill() && moving);
    }
    // Each sample at its own instant: compared with the prediction for it, d ticks ago.
    std::uint64_t instant_us = 0;
    if (decoder_.take_ride_heights(instant_us)) {
      check_ride_height_line();
      lumped_ride_heights(y);
      if (correct(Pitch::kRideHeights, y, now_us, instant_us, w)) {
        const S speed = health_.speed_fresh() ? decoder_.speed_mps() : S(-1);
        const Forces instant = config_.estimate_payload ? pitch_.payload_from_static(y) : Forces::Zero();
        if (payload_.update(now_us, pitch_.payload_forces(), pitch_.static_loads_N(), instant, speed)) {
          // A trailer change: start again from its statics.
          pitch_.reset_to_static(instant);
          integrity_.restart();
        }
      }
    }
    if (decoder_.take_tractor_rates(instant_us)) {
      y[observer::pitch_meas::kTractorRollRate] = decoder_.tractor_roll_rate_radps();
      y[observer::pitch_meas::kTractorPitchRate] = decoder_.tractor_pitch_rate_radps();
      correct(Pitch::kTractorRates, y, now_us, instant_us, w);
    }
    if (decoder_.take_tractor_accel(instant_us)) {
      y[observer::pitch_meas::kTractorVertical] = decoder_.tractor_vertical_mps2() - S(9.80665);
      correct(Pitch::kTractorAccel, y, now_us, instant_us, w);
    }
    if (decoder_.take_trailer_imu(instant_us) && config_.semitrailer_imu) {
      y[observer::pitch_meas::kTrailerRollRate] = decoder_.trailer_roll_rate_radps();
      y[observer::pitch_meas::kTrailerPitchRate] = decoder_.trailer_pitch_rate_radps();
      y[observer::pitch_meas::kTrailerVertical] = decoder_.trailer_vertical_mps2() - S(9.80665);
      correct(Pitch::kTrailerImu, y, now_us, instant_us, w);
    }
    // The step's corrections share one walk through the stored predictions (correct() defers
    // them): the present state takes them here.
    pitch_.settle();
    // The loads of the present state, after this step's predictions and corrections: a step
    // that stands for several periods (a 100 Hz road sample's) would otherwise send the state of
    // the step before, a whole road period old.
    loads_ = pitch_.loads();
    add_declared_sigma();
    health_.set(InputHealth::kLoadsValid, loads_.load_N.allFinite() && integrity_.consistent() && payload_.settled());
    x1_.setZero();
    x2_.setZero();
    for (int i = 0; i < observer::kWheelCount; ++i) {
      x1_[i] = pitch_.extension_m(i);
      x2_[i] = pitch_.extension_rate_mps(i);
    }
    x1_[Model::heave_index(0)] = pitch_.state()[observer::pitch_coord::kTractorHeave];
    x1_[Model::roll_index(0)] = pitch_.state()[observer::pitch_coord::kTractorRoll];
    x2_[Model::heave_index(0)] = pitch_.state()[Pitch::kDof + observer::pitch_coord::kTractorHeave];
    x2_[Model::roll_index(0)] = pitch_.state()[Pitch::kDof + observer::pitch_coord::kTractorRoll];
    if (pitch_.resets() != pitch_resets_seen_) {
      pitch_resets_seen_ = pitch_.resets();
      ++counters_.observer_restarts;
      integrity_.restart();
    }
  }

  static constexpr std::uint32_t kMaxPredictionsPerStep = 50;

  // One group's sample, measured at instant_us, into the estimator: its delay in ticks from the
  // present (now_us, the state the step's predictions reached), the correction (deferred: the
  // step settles them all at once), the integrity monitor; a sample outside the history (too
  // old, or from the future) counts as late. True when the sample was used.
  bool correct(typename Pitch::Group group, const typename Pitch::Meas& y, std::uint64_t now_us, std::uint64_t instant_us,
               typename Pitch::Meas& w) {
    const std::int64_t age_us = static_cast<std::int64_t>(now_us - instant_us);
    const std::int64_t horizon_us = static_cast<std::int64_t>(Pitch::kMaxLatencyTicks + 1) * config_.tick_us;
    int delay = 0;
    if (age_us < -static_cast<std::int64_t>(config_.tick_us / 2)) {
      delay = -1;
    } else if (age_us > horizon_us) {
      delay = Pitch::kMaxLatencyTicks + 1;
    } else {
      // Within the history: a 32-bit division (a 64-bit one is a library call on a Cortex-M).
      const std::uint32_t a = static_cast<std::uint32_t>(age_us < 0 ? 0 : age_us);
      delay = static_cast<int>((a + config_.tick_us / 2) / config_.tick_us);
    }
    const typename Pitch::SampleUse use = pitch_.defer_correction_at(group, y, delay, w);
    if (use == Pitch::SampleUse::kTooOld || use == Pitch::SampleUse::kFuture) ++counters_.late_samples;
    if (use != Pitch::SampleUse::kCorrected) return false;
    integrity_.update(w, Pitch::group_first(group), Pitch::group_count(group));
    return true;
  }

  // What the estimator's covariance cannot know, added to each wheel's band: the declared
  // uncertainty of the static loads and of the dynamic part; the covariance part grows with
  // the innovations when they are larger than the design expects.
  void add_declared_sigma() {
    const S nis = integrity_.mean_nis();
    const S inflate = nis > S(1) ? nis : S(1);
    for (int i = 0; i < observer::kWheelCount; ++i) {
      const S f_static = S(static_N_[i]);
      const S dyn = loads_.load_N[i] - f_static;
      const S a = S(config_.load_sigma_static_fraction) * f_static;
      const S b = S(config_.load_sigma_dynamic_fraction) * dyn;
      const S c = loads_.load_sigma_N[i];
      const S v = c * c * inflate + a * a + b * b;
      loads_.load_sigma_N[i] = v > S(0) ? std::sqrt(v) : S(0);
    }
  }

  bool ride_heights_plausible(std::uint64_t now_us) {
    if (config_.stuck_timeout_us == 0) return true;
    const bool moving = health_.speed_fresh() && decoder_.speed_mps() >= S(config_.stuck_min_speed_mps);
    const bool ok = decoder_.ride_height_stuck().plausible(now_us, moving, config_.stuck_timeout_us);
    if (!ok && health_.deflection_plausible()) ++counters_.stuck_detections;
    sensor_frozen_ = !ok;
    return ok && ride_heights_in_line_;
  }

  // The axles of a three-axle group under one rigid frame, on equal springs, deflect along a
  // line (the frame's heave and pitch): the middle axle's reading off the line through the
  // outer two, averaged over a second (the road's part averages out), is a sensor off its
  // calibration, which the payload states would otherwise take for a load (issue 15).
  void check_ride_height_line() {
    const S a = S(config_.ride_height_period_us) * S(1e-6);  // per second of averaging
    bool in_line = true;
    for (int j = 0, first = 0; j < observer::kAxleCount; first += geometry_.axles_in_group[j], ++j) {
      if (geometry_.axles_in_group[j] != 3) continue;
      const S o0 = S(geometry_.axle_offset_m[first]), o1 = S(geometry_.axle_offset_m[first + 1]),
              o2 = S(geometry_.axle_offset_m[first + 2]);
      if (!(std::abs(o2 - o0) > S(0.1))) continue;
      for (int side = 0; side < 2; ++side) {
        const S h0 = decoder_.ride_heights_m()[2 * first + side] - ride_height_offset_m_[2 * first + side];
        const S h1 = decoder_.ride_heights_m()[2 * (first + 1) + side] - ride_height_offset_m_[2 * (first + 1) + side];
        const S h2 = decoder_.ride_heights_m()[2 * (first + 2) + side] - ride_height_offset_m_[2 * (first + 2) + side];
        const S off_line = h1 - (h0 * (o2 - o1) + h2 * (o1 - o0)) / (o2 - o0);
        S& m = line_residual_m_[side];
        m = line_samples_ == 0 ? off_line : m + a * (off_line - m);
        if (S(line_samples_) * a >= S(1) && std::abs(m) > S(config_.ride_height_line_limit_m)) in_line = false;
      }
    }
    if (line_samples_ < 100000u) ++line_samples_;
    ride_heights_in_line_ = in_line;
  }

  const Vector& x1_out() const { return config_.estimator == EstimatorKind::kSeed8Dof ? observer_.x1() : x1_; }
  const Vector& x2_out() const { return config_.estimator == EstimatorKind::kSeed8Dof ? observer_.x2() : x2_; }

  static bool same_design(const observer::PitchEstimatorTuning& a, const observer::PitchEstimatorTuning& b) {
    return a.tick_s == b.tick_s && a.ride_height_period_ticks == b.ride_height_period_ticks &&
           a.tractor_rate_period_ticks == b.tractor_rate_period_ticks &&
           a.tractor_accel_period_ticks == b.tractor_accel_period_ticks &&
           a.trailer_imu_period_ticks == b.trailer_imu_period_ticks &&
           a.ride_height_latency_ticks == b.ride_height_latency_ticks && a.imu_latency_ticks == b.imu_latency_ticks &&
           a.semitrailer_imu == b.semitrailer_imu && a.ride_height_sigma_m == b.ride_height_sigma_m &&
           a.gyro_sigma_radps == b.gyro_sigma_radps && a.accel_sigma_mps2 == b.accel_sigma_mps2 &&
           a.body_heave_psd == b.body_heave_psd && a.body_angle_psd == b.body_angle_psd && a.wheel_psd == b.wheel_psd &&
           a.nonlinear_suspension == b.nonlinear_suspension && a.correction == b.correction &&
           a.switching == b.switching && a.boundary_sigmas == b.boundary_sigmas &&
           a.riccati_iterations == b.riccati_iterations &&
           a.estimate_payload == b.estimate_payload && a.payload_force_psd == b.payload_force_psd &&
           a.payload_moment_psd == b.payload_moment_psd;
  }

 public:
  /// The pitch estimator's tuning an EcuConfig asks for.
  static observer::PitchEstimatorTuning pitch_tuning(const EcuConfig& c) {
    observer::PitchEstimatorTuning t;
    t.tick_s = static_cast<double>(c.tick_us) * 1e-6;
    const auto ticks = [&](std::uint32_t period_us) { return static_cast<std::uint16_t>(period_us / c.tick_us); };
    t.ride_height_period_ticks = ticks(c.ride_height_period_us);
    t.tractor_rate_period_ticks = ticks(c.tractor_rate_period_us);
    t.tractor_accel_period_ticks = ticks(c.tractor_accel_period_us);
    t.trailer_imu_period_ticks = ticks(c.trailer_imu_period_us);
    t.ride_height_latency_ticks = static_cast<std::uint16_t>((c.ride_height_latency_us + c.tick_us / 2) / c.tick_us);
    t.imu_latency_ticks = static_cast<std::uint16_t>((c.imu_latency_us + c.tick_us / 2) / c.tick_us);
    t.semitrailer_imu = c.semitrailer_imu;
    t.ride_height_sigma_m = static_cast<double>(c.ride_height_sigma_m);
    t.gyro_sigma_radps = static_cast<double>(c.gyro_sigma_radps);
    t.accel_sigma_mps2 = static_cast<double>(c.accel_sigma_mps2);
    t.body_heave_psd = static_cast<double>(c.body_heave_psd);
    t.body_angle_psd = static_cast<double>(c.body_angle_psd);
    t.wheel_psd = static_cast<double>(c.wheel_psd);
    t.correction = c.estimator == EstimatorKind::kPitchSlidingMode ? observer::PitchCorrection::kSlidingMode
                                                                   : observer::PitchCorrection::kKalman;
    t.switching = c.switching;
    t.estimate_payload = c.estimate_payload;
    t.payload_force_psd = static_cast<double>(c.payload_force_psd);
    t.payload_moment_psd = static_cast<double>(c.payload_moment_psd);
    return t;
  }
 private:
  // The seed's observer corrects every tick, the pitch estimators every sensor period: the
  // window and the dwell are given in sensor periods and counted in corrections.
  static std::uint16_t integrity_window(const EcuConfig& c) {
    const std::uint32_t per = c.estimator == EstimatorKind::kSeed8Dof ? c.ride_height_period_us / c.tick_us : 1u;
    const std::uint32_t n = c.integrity_window * per;
    return static_cast<std::uint16_t>(n > 0xFFFFu ? 0xFFFFu : n);
  }
  static std::uint16_t integrity_lost(const EcuConfig& c) {
    const std::uint32_t per = c.estimator == EstimatorKind::kSeed8Dof ? c.ride_height_period_us / c.tick_us : 1u;
    const std::uint32_t n = c.integrity_lost_corrections * per;
    return static_cast<std::uint16_t>(n > 0xFFFFu ? 0xFFFFu : n);
  }

  // False while some measured coordinate has been frozen for longer than stuck_timeout_us with
  // the truck moving (StuckDetector); counts each time it becomes so.
  bool deflections_plausible(std::uint64_t now_us) {
    if (config_.stuck_timeout_us == 0) return true;
    const bool moving = health_.speed_fresh() && decoder_.speed_mps() >= S(config_.stuck_min_speed_mps);
    const bool ok = decoder_.stuck().plausible(now_us, moving, config_.stuck_timeout_us);
    if (!ok && health_.deflection_plausible()) ++counters_.stuck_detections;
    sensor_frozen_ = !ok;
    return ok;
  }

  // Every fault of the DTC table judged at this step (after the outputs: the step's send
  // failures count), then DM1/DM2/DM11 and the BAM in progress.
  void update_diagnostics(std::uint64_t now_us, const PendingRequests& rq) {
    const bool pitch = config_.estimator != EstimatorKind::kSeed8Dof;
    DtcMask c = 0;
    const auto set = [&c](DtcId id, bool on) {
      if (on) c |= dtc_bit(id);
    };
    set(kDtcRideHeightsMissing, pitch ? !decoder_.ride_heights_fresh(now_us) : !decoder_.deflection_fresh(now_us));
    set(kDtcSpeedMissing, !decoder_.speed_fresh(now_us));
    set(kDtcLateralMissing, !decoder_.lateral_fresh(now_us));
    set(kDtcRoadMissing, config_.road_mode == RoadMode::kPreview ? !decoder_.preview_fresh(now_us)
                                                                  : !decoder_.wheel_road_fresh(now_us));
    set(kDtcTractorImuMissing, pitch && !decoder_.tractor_imu_fresh(now_us));
    set(kDtcTrailerImuMissing, pitch && config_.semitrailer_imu && !decoder_.trailer_imu_fresh(now_us));
    set(kDtcRideHeightsStuck, sensor_frozen_);
    set(kDtcRideHeightsOffLine, pitch && !ride_heights_in_line_);
    set(kDtcCalibrationInvalid, calibration_ != CalibrationStatus::kOk);
    set(kDtcConfigurationRefused, config_error_ != nullptr && calibration_ == CalibrationStatus::kOk);
    set(kDtcIntegrityFailed, running_ && !integrity_.consistent() && integrity_.mean_nis() > integrity_.limit());
    DtcMask e = 0;
    const std::uint8_t rejects = decoder_.take_value_rejects();
    using In = InputDecoder<S>;
    const auto ev = [&e, rejects](DtcId id, std::uint8_t input) {
      if (rejects & input) e |= dtc_bit(id);
    };
    ev(kDtcRideHeightsOutOfRange, In::kInputRideHeights);
    ev(kDtcSpeedOutOfRange, In::kInputSpeed);
    ev(kDtcLateralOutOfRange, In::kInputLateral);
    ev(kDtcRoadOutOfRange, In::kInputRoad);
    ev(kDtcTractorImuOutOfRange, In::kInputTractorImu);
    ev(kDtcTrailerImuOutOfRange, In::kInputTrailerImu);
    if (decoder_.take_bus_off_report() || bus_error_) e |= dtc_bit(kDtcBusOff);
    bus_error_ = false;
    if (counters_.send_failures != send_failures_seen_) e |= dtc_bit(kDtcTransmitOverrun);
    const DtcMask changed = dtcs_.update(diagnostics_clock_us_, c, e);
    diagnostics_.step(diagnostics_clock_us_, dtcs_, changed, rq, bus_, counters_);
    send_failures_seen_ = counters_.send_failures;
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
  std::uint64_t diagnostics_clock_us_ = 0;  ///< monotonic: the periods of every step so far
  EcuConfig config_;
  Observer observer_;  ///< holds the seed's model (no second copy here: 284 B on the M4F)
  observer::ConvergenceMonitor<S, Model::kDof> convergence_;
  Pitch pitch_;
  observer::IntegrityMonitor<S> integrity_;
  Vector x1_ = Vector::Zero(), x2_ = Vector::Zero();  ///< the pitch estimators' state in the seed's coordinates
  S static_N_[observer::kWheelCount] = {};  ///< each wheel's static load (the band's reference)
  std::uint32_t pitch_resets_seen_ = 0;
  hal::CanBus& bus_;
  InputDecoder<S> decoder_;
  RoadInput<S> road_;
  OutputEncoder<S> encoder_;
  PayloadMonitor<S> payload_;
  StaticWeights seed_weights_;  ///< the seed mode's VW/CVW: the compiled-in statics
  CalibrationStatus calibration_ = CalibrationStatus::kOk;
  S datum_compression_m_[observer::kWheelCount] = {};  ///< design payload's compression from the datum
  S ride_height_offset_m_[observer::kRideHeightCount] = {};
  observer::TruckSensorGeometry geometry_;
  S line_residual_m_[2] = {S(0), S(0)};
  std::uint32_t line_samples_ = 0;
  bool ride_heights_in_line_ = true;
  LoopSchedule schedule_;
  EcuCounters counters_;
  InputHealth health_;
  std::int16_t sample_counter_ = -1;  ///< the sample the last step answered (-1: no counter)
  bool running_ = false;
  observer::LoadEstimate<S> loads_;
  // Issue 17: the DTCs and the J1939-73 messages.
  DtcMonitor dtcs_;
  DiagnosticMessages<S> diagnostics_{config_.own_source};
  std::uint32_t send_failures_seen_ = 0;  ///< counters_.send_failures at the last DTC update
  bool sensor_frozen_ = false;            ///< the stuck check's verdict of the last step
  bool bus_error_ = false;                ///< receive() saw CanStatus::kError since the last step
  RolloverMonitor<S> rollover_;
  S tare_kg_ = S(0), tare_cg_height_m_ = S(0), payload_cg_height_m_ = S(0);  ///< the baseline's CG height
};

}  // namespace wheelload::app
