#pragma once
/// The firmware's outputs: at each step, the frames that are due (each message at the period
/// its bus profile gives it, EcuConfig::bus_profile and protocol/bus_profiles.hpp; a period of 0:
/// only on request, as the diagnostics WL_RATES_* / WL_STATE_* in every profile), encoded through the table's typed views
/// (protocol/messages.hpp) and sent from the ECU's own source address. The status frames go
/// out at their period and at once (rate-limited) when a health flag changes. A J1939 request
/// (j1939_requests.hpp) sends the message asked for at this step, or a NACK.
#include <cmath>
#include <cstdint>
#include <limits>

#include "wheelload/app/calibration_record.hpp"
#include "wheelload/app/ecu_config.hpp"
#include "wheelload/app/ecu_counters.hpp"
#include "wheelload/app/input_health.hpp"
#include "wheelload/app/j1939_requests.hpp"
#include "wheelload/app/rollover_monitor.hpp"
#include "wheelload/hal/can_bus.hpp"
#include "wheelload/observer/load_estimator.hpp"
#include "wheelload/observer/truck_sensor_geometry.hpp"
#include "wheelload/observer/vehicle_model.hpp"
#include "wheelload/observer/vehicle_params.hpp"
#include "wheelload/protocol/bus_profiles.hpp"
#include "wheelload/protocol/j1939.hpp"
#include "wheelload/protocol/messages.hpp"

namespace wheelload::app {

/// The weights J1939's Vehicle Weight (VW) and Combination Vehicle Weight (CVW) carry: ESTIMATED
/// STATIC weights (what the truck would weigh standing on a weighbridge), never the dynamic
/// loads of the instant. Sent as "not available" while `valid` is false; a field that is not a
/// finite number (e.g. a payload nobody estimates) is "not available" on its own, and a negative
/// or too large one goes out as the J1939 error code, never clipped.
struct StaticWeights {
  float axle_kg[observer::kRealAxleCount] = {};  ///< each real axle, front to back (steer, 2 drive, 3 semitrailer)
  float semitrailer_kg = 0.0f;  ///< the semitrailer's total mass with its payload (VW's TrailerWeight)
  float payload_kg = 0.0f;      ///< the payload (VW's CargoWeight)
  float gcw_kg = 0.0f;          ///< gross combination weight: all axles (CVW)
  float powered_kg = 0.0f;      ///< what the tractor's axles carry, kingpin load included (CVW)
  bool valid = false;
};

/// FOR NOW (issue 15; the payload estimator replaces it): the weights of the compiled-in static
/// loads, each lumped group's load split equally over its real axles (`geometry`), the payload
/// not estimated (NaN: not available). Not valid; the caller sets `valid` with the loads.
inline StaticWeights compiled_static_weights(const observer::VehicleParams& params,
                                             const observer::TruckSensorGeometry& geometry) {
  const observer::StaticLoads st = observer::static_loads(params);
  const double g = params.gravity_mps2;
  StaticWeights w;
  int real = 0;
  for (int j = 0; j < observer::kAxleCount; ++j) {
    const int n = geometry.axles_in_group[j];
    const double group_kg = (st.wheel_N[2 * j] + st.wheel_N[2 * j + 1]) / g;
    for (int a = 0; a < n && real < observer::kRealAxleCount; ++a) w.axle_kg[real++] = static_cast<float>(group_kg / n);
  }
  w.semitrailer_kg = static_cast<float>((st.kingpin_N + st.wheel_N[4] + st.wheel_N[5]) / g);
  w.payload_kg = std::numeric_limits<float>::quiet_NaN();
  w.gcw_kg = static_cast<float>(st.total_weight_N / g);
  w.powered_kg = static_cast<float>((st.wheel_N[0] + st.wheel_N[1] + st.wheel_N[2] + st.wheel_N[3]) / g);
  return w;
}

/// WL_STATUS_B's CalibrationStatus values: calibration_record.hpp's CalibrationStatus (7: not available).
/// WL_STATUS_B's PayloadState values.
enum class PayloadState : std::uint8_t { kSettled = 0, kLearning = 1, kRestarted = 2, kNotAvailable = 3 };

/// What one step has to say: the loads of this instant, the observer's state, the health.
template <typename S>
struct OutputSnapshot {
  const observer::LoadEstimate<S>& loads;
  const typename observer::VehicleModel<S, 1>::Vector& x1;  ///< estimated deflections, heave, roll
  const typename observer::VehicleModel<S, 1>::Vector& x2;  ///< their rates
  bool running;                ///< the observer is running (x1, x2 mean something)
  InputHealth health;          ///< with kConverged set as the status frame is to say it
  std::int16_t sample_counter; ///< the sample this step answers (-1: no counter)
  const EcuCounters& counters;
  /// The integrity monitor's verdict: the model explains the sensors (WL_LOAD_SIGMA's
  /// ModelConsistent, sent while the observer runs). Defaults to true for an estimator without
  /// a monitor.
  bool model_consistent = true;
  /// What VW and CVW carry (at their period and on request).
  StaticWeights weights{};
  /// WL_STATUS_B: the calibration record's state (a CalibrationStatus value; 5 and 6 are sent
  /// as not available) and the payload estimate's (a PayloadState value).
  std::uint8_t calibration_status = static_cast<std::uint8_t>(CalibrationStatus::kNotAvailable);
  std::uint8_t payload_state = static_cast<std::uint8_t>(PayloadState::kNotAvailable);
  /// The J1939 requests received since the last step: answered at this one.
  PendingRequests requests{};
  /// WL_ROLLOVER: the rollover monitor's state after this step (app/rollover_monitor.hpp).
  RolloverState<S> rollover{};
};

/// WL_ROLLOVER's fields for one step and which go out: each of the monitor's values with its
/// own flag (the LTRs with valid loads, the time to rollover when a lift is predicted within the
/// horizon, the level and the baseline while the lateral acceleration is fresh).
template <typename S>
protocol::FieldMask rollover_fields(const RolloverState<S>& r, protocol::Rollover<S>& v) {
  using View = protocol::Rollover<S>;
  protocol::FieldMask available = 0;
  const auto add = [&available](S View::*f) { available = static_cast<protocol::FieldMask>(available | protocol::field_bit(f)); };
  if (r.ltr_available) {
    // A course far past wheel lift saturates at the signal's range ("at least this"), never the
    // error code.
    const S top = static_cast<S>(protocol::kRolloverSignals[0].max);
    v.predicted_ltr = r.ltr_predicted > top ? top : (r.ltr_predicted < -top ? -top : r.ltr_predicted);
    v.worst_axle_ltr = r.ltr_worst_now;
    add(&View::predicted_ltr);
    add(&View::worst_axle_ltr);
  }
  if (r.recommended_speed_available) {
    v.recommended_speed_kmh = r.recommended_speed_mps * S(3.6);
    add(&View::recommended_speed_kmh);
  }
  if (r.has_time_to_rollover) {
    // Beyond the signal's 5 s: not available, as "none within the horizon" (the horizon is shorter).
    v.time_to_rollover_s = r.time_to_rollover_s;
    if (r.time_to_rollover_s <= S(5)) add(&View::time_to_rollover_s);
  }
  if (r.level >= 0) {
    v.warning_level = S(r.level);
    add(&View::warning_level);
  }
  if (r.baseline_available) {
    v.baseline_trigger = S(r.baseline_triggered ? 1 : 0);
    add(&View::baseline_trigger);
  }
  return available;
}

/// WL_STATUS_B's fields for one step and which go out. PayloadValid: not available without a
/// payload estimate (PayloadState 3); else 1 when the payload has settled and goes out valid in
/// VW's CargoWeight. PayloadState 2 (restarted) goes out as J1939's 2-bit error code.
template <typename S>
protocol::FieldMask status_b_fields(std::uint8_t calibration_status, std::uint8_t payload_state,
                                    const StaticWeights& w, protocol::StatusB<S>& v) {
  using View = protocol::StatusB<S>;
  protocol::FieldMask available = 0;
  if (calibration_status <= static_cast<std::uint8_t>(CalibrationStatus::kOutOfRange)) {
    v.calibration_status = S(calibration_status);
    available = static_cast<protocol::FieldMask>(available | protocol::field_bit(&View::calibration_status));
  }
  if (payload_state < static_cast<std::uint8_t>(PayloadState::kNotAvailable)) {
    v.payload_state = payload_state == static_cast<std::uint8_t>(PayloadState::kRestarted)
                          ? std::numeric_limits<S>::quiet_NaN()  // the encoder sends the error code
                          : S(payload_state);
    const bool settled = payload_state == static_cast<std::uint8_t>(PayloadState::kSettled);
    v.payload_valid = S(settled && w.valid && std::isfinite(w.payload_kg) ? 1 : 0);
    available = static_cast<protocol::FieldMask>(available | protocol::field_bit(&View::payload_state) |
                                                 protocol::field_bit(&View::payload_valid));
  }
  return available;
}

/// WL_LOAD_SIGMA's fields for one step, and which of them go out (the rest as "not available").
/// A wheel's band goes out only with valid loads and as a positive finite number: 0 (no band
/// reported), a negative or a non-finite one is "not available", never a made-up band. A band
/// wider than the signal's range saturates at its top (51,000 N: "at least this wide"), and one
/// narrower than half a bit goes out as one bit (50 N), so that a band the estimator reports
/// never reads as none. ModelConsistent goes out while the observer runs, valid loads or not: a
/// consumer needs to know why LoadsValid dropped.
template <typename S>
protocol::FieldMask load_sigma_fields(const observer::LoadEstimate<S>& loads, bool loads_valid, bool running,
                                      bool model_consistent, protocol::LoadSigma<S>& v) {
  using View = protocol::LoadSigma<S>;
  protocol::FieldMask available = 0;
  for (int i = 0; i < observer::kWheelCount; ++i) {
    const protocol::SignalDef& sig = protocol::kMessages[View::kId].signals[i];
    const S top = static_cast<S>(sig.max), bit = static_cast<S>(sig.scale);
    S sigma_N = loads.load_sigma_N[i];
    const bool reported = loads_valid && std::isfinite(sigma_N) && sigma_N > S(0);
    if (sigma_N > top) sigma_N = top;
    if (sigma_N < S(0.5) * bit) sigma_N = bit;
    v.*View::kFields[i] = reported ? sigma_N : S(0);
    if (reported) available = static_cast<protocol::FieldMask>(available | (1u << i));
  }
  v.model_consistent = S(model_consistent ? 1 : 0);
  if (running) available = static_cast<protocol::FieldMask>(available | protocol::field_bit(&View::model_consistent));
  return available;
}

template <typename S>
class OutputEncoder {
 public:
  using Model = observer::VehicleModel<S, 1>;
  static constexpr int kHeave = Model::heave_index(0);
  static constexpr int kRoll = Model::roll_index(0);

  /// Keeps a reference to `config` and `bus` (the caller's, which outlive the encoder).
  OutputEncoder(const EcuConfig& config, hal::CanBus& bus)
      : config_(config), bus_(bus), fd_bus_(protocol::bus_profile(config.bus_profile).fd),
        counter_ticks_(sample_counter_ticks(config)) {
    const protocol::BusProfile& profile = protocol::bus_profile(config_.bus_profile);
    for (int m = 0; m < protocol::kMessageCount; ++m) {
      if (protocol::kMessages[m].direction != protocol::Direction::kFromEcu) continue;
      const std::uint32_t period_ms = profile.period_ms[m];
      const std::uint32_t ticks = (period_ms * 1000u) / config_.tick_us;
      // Period 0: on request or event only (the diagnostics, ACKM, and the frames the profile's
      // frame set does not have); a period shorter than a tick: every step.
      period_steps_[m] = period_ms == 0 ? 0 : (ticks == 0 ? 1 : ticks);
    }
    // A bench or a simulation that scores the estimated state asks for the diagnostics with
    // the loads (EcuConfig::periodic_diagnostics); a truck's bus has them on request only.
    if (config_.periodic_diagnostics) {
      const std::uint32_t loads = period_steps_[fd_bus_ ? protocol::kMsgOutputFd : protocol::kMsgLoadsA];
      for (protocol::MessageId m : {protocol::kMsgRatesA, protocol::kMsgRatesB, protocol::kMsgStateA, protocol::kMsgStateB})
        period_steps_[m] = loads;
    }
    // Which periods the counter can phase (its modulo in ticks a multiple of the period): fixed
    // by the configuration, so worked out once here, not in due() at every step.
    static_assert(protocol::kMessageCount <= 64, "phased_ is a 64-bit mask");
    for (int m = 0; m < protocol::kMessageCount; ++m) {
      const std::uint32_t period = period_steps_[m];
      if (period != 0 && (static_cast<std::uint32_t>(protocol::kSampleCounterModulo) * counter_ticks_) % period == 0)
        phased_ |= std::uint64_t(1) << m;
    }
  }

  /// The load burst (WL_LOADS_A and what goes with it, or the CAN FD output frame) is due at
  /// this step, the one send_due() is called for next: the step's busiest part.
  bool loads_due(std::int16_t sample_counter) const {
    return due(fd_bus_ ? protocol::kMsgOutputFd : protocol::kMsgLoadsA, sample_counter);
  }

  /// Sends the frames due at this step, then counts the step. Counts every frame sent or
  /// refused by the bus in `counters` (frames_sent, send_failures).
  void send_due(const OutputSnapshot<S>& out, EcuCounters& counters) {
    const observer::LoadEstimate<S>& loads = out.loads;
    const bool lv = out.health.loads_valid();
    const protocol::FieldMask loads_available = lv ? protocol::kAllFields : 0;
    const std::int16_t sample = out.sample_counter;
    if (due_or_requested(protocol::kMsgLoadsA, sample, out.requests)) {
      const protocol::LoadsA<S> v{loads.load_N[0], loads.load_N[1], loads.load_N[2], loads.load_N[3]};
      send(v, loads_available, counters);
    }
    if (due_or_requested(protocol::kMsgLoadsB, sample, out.requests)) {
      const protocol::LoadsB<S> v{loads.load_N[4], loads.load_N[5], loads.vehicle_ltr, S(sample < 0 ? 0 : sample)};
      constexpr protocol::FieldMask answered = protocol::field_bit(&protocol::LoadsB<S>::answered_sample);
      const protocol::FieldMask available =
          static_cast<protocol::FieldMask>((loads_available & ~answered) | (sample >= 0 ? answered : 0u));
      send(v, available, counters);
    }
    // The bands with the loads they qualify, before WL_LTR (a bus reader that waits for
    // WL_LOADS_B and drains the rest of the burst has them with the loads).
    if (due_or_requested(protocol::kMsgLoadSigma, sample, out.requests)) {
      protocol::LoadSigma<S> v;
      const protocol::FieldMask available = load_sigma_fields(loads, lv, out.running, out.model_consistent, v);
      send(v, available, counters);
    }
    if (due_or_requested(protocol::kMsgLtr, sample, out.requests)) {
      const protocol::Ltr<S> v{loads.axle_ltr[0], loads.axle_ltr[1], loads.axle_ltr[2], loads.vehicle_ltr};
      send(v, loads_available, counters);
    }
    // The CAN FD profile's one output frame: the loads, LTRs, bands and flags together, their
    // classic frames' encodings and availability rules. Never on a classic bus (a request for
    // it there goes unanswered: the controller could not send it).
    if (fd_bus_ && due_or_requested(protocol::kMsgOutputFd, sample, out.requests)) {
      using Fd = protocol::OutputFd<S>;
      protocol::LoadSigma<S> sigma;
      const protocol::FieldMask sigma_available = load_sigma_fields(loads, lv, out.running, out.model_consistent, sigma);
      Fd v;
      for (int i = 0; i < observer::kWheelCount; ++i) v.*Fd::kFields[i] = loads.load_N[i];
      v.vehicle_ltr = loads.vehicle_ltr;
      v.axle1_ltr = loads.axle_ltr[0];
      v.axle2_ltr = loads.axle_ltr[1];
      v.axle3_ltr = loads.axle_ltr[2];
      protocol::FieldMask available = lv ? protocol::field_range(0, 10) : 0u;  // six loads, four LTRs
      for (int i = 0; i < observer::kWheelCount; ++i) {
        v.*Fd::kFields[10 + i] = sigma.*protocol::LoadSigma<S>::kFields[i];
        if ((sigma_available >> i) & 1u) available |= protocol::field_bit(Fd::kFields[10 + i]);
      }
      v.loads_valid = S(lv ? 1 : 0);
      available |= protocol::field_bit(&Fd::loads_valid);
      v.model_consistent = sigma.model_consistent;
      if (sigma_available & protocol::field_bit(&protocol::LoadSigma<S>::model_consistent))
        available |= protocol::field_bit(&Fd::model_consistent);
      v.answered_sample = S(sample < 0 ? 0 : sample);
      if (sample >= 0) available |= protocol::field_bit(&Fd::answered_sample);
      send(v, available, counters);
    }
    // WL_ROLLOVER at its period, and at once when the warning level or the baseline's trigger
    // changes: a warning's onset is on the bus within the step, not up to a period later (the
    // monitor's debounce and minimum hold already bound how often either changes).
    {
      const RolloverState<S>& r = out.rollover;
      const bool changed = have_sent_rollover_ && (r.level != sent_rollover_level_ ||
                                                   r.baseline_triggered != sent_baseline_triggered_);
      if (due_or_requested(protocol::kMsgRollover, sample, out.requests) || changed) {
        protocol::Rollover<S> v;
        const protocol::FieldMask available = rollover_fields(r, v);
        send(v, available, counters);
        sent_rollover_level_ = r.level;
        sent_baseline_triggered_ = r.baseline_triggered;
        have_sent_rollover_ = true;
      }
    }
    const protocol::FieldMask state_available = out.running ? protocol::kAllFields : 0;
    const auto& x1 = out.x1;
    const auto& x2 = out.x2;
    if (due_or_requested(protocol::kMsgRatesA, sample, out.requests)) send(protocol::RatesA<S>{x2[0], x2[1], x2[2], x2[3]}, state_available, counters);
    if (due_or_requested(protocol::kMsgRatesB, sample, out.requests)) {
      send(protocol::RatesB<S>{x2[4], x2[5], x2[kHeave], x2[kRoll]}, state_available, counters);
    }
    if (due_or_requested(protocol::kMsgStateA, sample, out.requests)) send(protocol::StateA<S>{x1[0], x1[1], x1[2], x1[3]}, state_available, counters);
    if (due_or_requested(protocol::kMsgStateB, sample, out.requests)) {
      send(protocol::StateB<S>{x1[4], x1[5], x1[kHeave], x1[kRoll]}, state_available, counters);
    }
    // The weights: every real axle's frame each period and on request (a request for VW is for
    // all of them: J1939 sends the axles one frame each).
    const PendingRequests& rq = out.requests;
    const StaticWeights& w = out.weights;
    const auto weight_field = [&w](float kg) { return w.valid && std::isfinite(kg); };
    if (due(protocol::kMsgVehicleWeight, sample) || rq.requested(protocol::kMsgVehicleWeight)) {
      using VW = protocol::VehicleWeight<S>;
      // Six frames of one message: its signals' scalings converted once for all of them.
      protocol::SignalCoding<S> codings[protocol::field_count<VW>()];
      protocol::message_coding(protocol::kMessages[VW::kId], codings);
      for (int j = 0; j < observer::kRealAxleCount; ++j) {
        const VW v{S(protocol::axle_location_of(j)), S(w.axle_kg[j]), S(w.semitrailer_kg), S(w.payload_kg)};
        const protocol::FieldMask available = static_cast<protocol::FieldMask>(
            protocol::field_bit(&VW::axle_location) | (weight_field(w.axle_kg[j]) ? protocol::field_bit(&VW::axle_weight_kg) : 0u) |
            (weight_field(w.semitrailer_kg) ? protocol::field_bit(&VW::trailer_weight_kg) : 0u) |
            (weight_field(w.payload_kg) ? protocol::field_bit(&VW::cargo_weight_kg) : 0u));
        send(v, available, counters, codings);
      }
    }
    if (due(protocol::kMsgCombinationWeight, sample) || rq.requested(protocol::kMsgCombinationWeight)) {
      using CVW = protocol::CombinationWeight<S>;
      const CVW v{S(w.powered_kg), S(w.gcw_kg)};
      const protocol::FieldMask available = static_cast<protocol::FieldMask>(
          (weight_field(w.powered_kg) ? protocol::field_bit(&CVW::powered_vehicle_kg) : 0u) |
          (weight_field(w.gcw_kg) ? protocol::field_bit(&CVW::gross_combination_kg) : 0u));
      send(v, available, counters);
    }
    // The status frame at its period, and at once (rate-limited) when an input or validity flag
    // changes, so a consumer learns what is wrong within the input's timeout, not up to a status
    // period later. ObserverConverged too: it latches, so a change is news (a restart, a fault).
    // WL_STATUS_B goes with it, and a change of its fields is news too.
    const std::uint8_t flags = out.health.word;
    protocol::StatusB<S> status_b;
    const protocol::FieldMask status_b_available =
        status_b_fields(out.calibration_status, out.payload_state, out.weights, status_b);
    std::uint8_t status_b_data[hal::kCanFdMaxLength];
    protocol::encode_view(status_b, status_b_data, status_b_available);
    const std::uint8_t status_b_word = status_b_data[0];  // all three fields are in byte 0
    const bool changed = have_sent_status_ && (flags != sent_status_flags_ || status_b_word != sent_status_b_word_) &&
                         static_cast<std::uint64_t>(step_count_ - status_step_) * config_.tick_us >= config_.status_min_gap_us;
    const bool status_requested = rq.requested(protocol::kMsgStatus) || rq.requested(protocol::kMsgStatusB);
    if (due(protocol::kMsgStatus, sample) || changed || status_requested) {
      sent_status_flags_ = flags;
      sent_status_b_word_ = status_b_word;
      have_sent_status_ = true;
      status_step_ = step_count_;
      const InputHealth h = out.health;
      const EcuCounters& c = out.counters;
      const auto flag = [](bool b) { return S(b ? 1 : 0); };
      // J1939 reserves the top of each raw range: counters wrap below it.
      const protocol::Status<S> v{flag(h.converged()),
                                  flag(h.deflection_fresh()),
                                  flag(h.speed_fresh()),
                                  flag(h.lateral_fresh()),
                                  flag(h.road_fresh()),
                                  flag(h.loads_valid()),
                                  flag(config_.road_mode == RoadMode::kPerWheel),
                                  flag(h.deflection_plausible()),
                                  S(c.rejected_total() % protocol::count_modulo(16)),
                                  S(c.missed_periods % protocol::count_modulo(16)),
                                  S(status_sequence_ % protocol::count_modulo(8)),
                                  S(c.observer_restarts % protocol::count_modulo(8))};
      send(v, protocol::kAllFields, counters);
      ++status_sequence_;
      // The bytes encoded above for the change check, not encoded again.
      hal::CanFrame f = frame_header(protocol::kMsgStatusB);
      for (int b = 0; b < protocol::encoded_length(protocol::kMessages[protocol::kMsgStatusB]); ++b) f.data[b] = status_b_data[b];
      transmit(f, counters);
    }
    // NACKs to requests addressed to this ECU for PGNs it does not send (J1939-21: to global,
    // the requester named in the data).
    for (std::uint8_t k = 0; k < rq.nack_count; ++k) send_nack(rq.nacks[k], counters);
    if (sample >= 0) {
      have_counter_ = true;
      last_counter_step_ = step_count_;
    }
    ++step_count_;
  }

 private:
  // With a sample counter, the fast frames go out in phase with it (the counter's modulo is a
  // multiple of their period in ticks), so a lockstep peer knows which sample each answer
  // belongs to.
  // The counter counts the road frames (one per counter_ticks_ ticks): the frame is due on the
  // sample whose period holds a multiple of the frame's period (with 20 ms road samples and
  // 50 ms loads: the samples at 60, 100, 160, 200 ms, on average every 50 ms).
  bool due(protocol::MessageId id, std::int16_t sample_counter) const {
    const std::uint32_t period = period_steps_[id];
    if (period == 0) return false;  // on event only
    const bool phased = ((phased_ >> id) & 1u) != 0;
    if (phased && sample_counter >= 0) {
      return (static_cast<std::uint32_t>(sample_counter) * counter_ticks_) % period < counter_ticks_;
    }
    // The ticks between the road frames of a counting stream (the timer loop) send nothing of
    // what the counter phases: the next frame with a counter does.
    if (phased && counter_recent()) return false;
    return step_count_ % period == 0;
  }

  // A road frame with a counter came within the last two road periods.
  bool counter_recent() const {
    return have_counter_ && step_count_ - last_counter_step_ <= 2u * counter_ticks_;
  }

  bool due_or_requested(protocol::MessageId id, std::int16_t sample_counter, const PendingRequests& rq) const {
    return due(id, sample_counter) || rq.requested(id);
  }

  void send_nack(const NackDue& n, EcuCounters& counters) {
    using Ack = protocol::Acknowledgment<S>;
    const Ack v{S(static_cast<int>(protocol::AckControl::kNack)), S(0), S(0), S(n.pgn)};
    // The group function not available (0xFF: the request was not a group function).
    const protocol::FieldMask available = static_cast<protocol::FieldMask>(
        protocol::field_bit(&Ack::control) | protocol::field_bit(&Ack::acknowledged_pgn));
    S values[protocol::field_count<Ack>()];
    bool avail[protocol::field_count<Ack>()];
    protocol::view_values(v, available, values, avail);
    hal::CanFrame f = build_frame(Ack::kId, values, avail);
    // The requester's address is a bit pattern, not a measured value: written as it is, so that
    // an address the 8-bit value codes call reserved (0xFB-0xFD) still names its node.
    const protocol::SignalDef& address = protocol::kAcknowledgmentSignals[2];
    protocol::insert_raw(f.data, address.start_bit, address.bits, n.requester);
    transmit(f, counters);
  }

  // `codings`: the message's (protocol::message_coding), for a caller that sends it many times.
  template <class View>
  void send(const View& v, protocol::FieldMask available, EcuCounters& counters,
            const protocol::SignalCoding<S>* codings = nullptr) {
    S values[protocol::field_count<View>()];
    bool avail[protocol::field_count<View>()];
    protocol::view_values(v, available, values, avail);
    send_values(View::kId, values, avail, counters, codings);
  }
  // One copy of the frame assembly for every message (not one per view: flash on the MCU).
  void send_values(protocol::MessageId id, const S* values, const bool* available, EcuCounters& counters,
                   const protocol::SignalCoding<S>* codings = nullptr) {
    transmit(build_frame(id, values, available, codings), counters);
  }
  // PDU1 messages (ACKM) go to global.
  hal::CanFrame build_frame(protocol::MessageId id, const S* values, const bool* available,
                            const protocol::SignalCoding<S>* codings = nullptr) const {
    hal::CanFrame f = frame_header(id);
    protocol::encode_message(protocol::kMessages[id], values, available, f.data, codings);
    return f;
  }
  // A frame of message `id` from this ECU, its data not yet written (zeros).
  hal::CanFrame frame_header(protocol::MessageId id) const {
    hal::CanFrame f;
    const protocol::MessageDef& msg = protocol::kMessages[id];
    f.id = protocol::make_j1939_id(msg.priority, msg.pgn, config_.own_source, protocol::kGlobalAddress);
    f.extended = true;
    f.dlc = msg.dlc;
    f.fd = msg.fd;   // the FD frames with bit-rate switch: their data phase at the data rate
    f.brs = msg.fd;
    return f;
  }
  void transmit(const hal::CanFrame& f, EcuCounters& counters) {
    if (bus_.send(f) == hal::CanStatus::kOk) ++counters.frames_sent;
    else ++counters.send_failures;
  }

  const EcuConfig& config_;
  hal::CanBus& bus_;
  bool fd_bus_ = false;  ///< the profile's bus is CAN FD: the FD frames may go out
  std::uint32_t period_steps_[protocol::kMessageCount] = {};
  std::uint32_t counter_ticks_ = 1;  ///< ticks per SampleCounter count
  std::uint64_t phased_ = 0;  ///< bit m: message m's period divides the counter's modulo in ticks
  bool have_counter_ = false;        ///< a step has carried a counter
  std::uint32_t last_counter_step_ = 0;  ///< step_count_ of the last step with a counter
  std::uint32_t step_count_ = 0;
  std::uint32_t status_sequence_ = 0;
  std::uint32_t status_step_ = 0;  ///< step_count_ at the last status frame
  std::uint8_t sent_status_flags_ = 0;
  std::uint8_t sent_status_b_word_ = 0;
  bool have_sent_status_ = false;
  std::int8_t sent_rollover_level_ = -1;  ///< the warning level in the last WL_ROLLOVER sent
  bool sent_baseline_triggered_ = false;
  bool have_sent_rollover_ = false;
};

}  // namespace wheelload::app
