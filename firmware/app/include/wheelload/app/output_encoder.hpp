#pragma once
/// The firmware's outputs: at each step, the frames that are due (each message at the period
/// the protocol table gives it), encoded through the table's typed views
/// (protocol/messages.hpp) and sent from the ECU's own source address. The status frame goes
/// out at its period and at once (rate-limited) when a health flag changes.
#include <cmath>
#include <cstdint>

#include "wheelload/app/ecu_config.hpp"
#include "wheelload/app/ecu_counters.hpp"
#include "wheelload/app/input_health.hpp"
#include "wheelload/hal/can_bus.hpp"
#include "wheelload/observer/load_estimator.hpp"
#include "wheelload/observer/vehicle_model.hpp"
#include "wheelload/protocol/j1939.hpp"
#include "wheelload/protocol/messages.hpp"

namespace wheelload::app {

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
};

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
  /// `gravity_mps2` turns an axle's load into the weight the Vehicle Weight frame carries.
  OutputEncoder(const EcuConfig& config, hal::CanBus& bus, S gravity_mps2)
      : config_(config), bus_(bus), g_(gravity_mps2) {
    for (int m = 0; m < protocol::kMessageCount; ++m) {
      const std::uint32_t ticks = (protocol::kMessages[m].period_ms * 1000u) / config_.tick_us;
      period_steps_[m] = ticks == 0 ? 1 : ticks;
    }
  }

  /// Sends the frames due at this step, then counts the step. Counts every frame sent or
  /// refused by the bus in `counters` (frames_sent, send_failures).
  void send_due(const OutputSnapshot<S>& out, EcuCounters& counters) {
    const observer::LoadEstimate<S>& loads = out.loads;
    const bool lv = out.health.loads_valid();
    const protocol::FieldMask loads_available = lv ? protocol::kAllFields : 0;
    const std::int16_t sample = out.sample_counter;
    if (due(protocol::kMsgLoadsA, sample)) {
      const protocol::LoadsA<S> v{loads.load_N[0], loads.load_N[1], loads.load_N[2], loads.load_N[3]};
      send(v, loads_available, counters);
    }
    if (due(protocol::kMsgLoadsB, sample)) {
      const protocol::LoadsB<S> v{loads.load_N[4], loads.load_N[5], loads.vehicle_ltr, S(sample < 0 ? 0 : sample)};
      constexpr protocol::FieldMask answered = protocol::field_bit(&protocol::LoadsB<S>::answered_sample);
      const protocol::FieldMask available =
          static_cast<protocol::FieldMask>((loads_available & ~answered) | (sample >= 0 ? answered : 0u));
      send(v, available, counters);
    }
    // The bands with the loads they qualify, before WL_LTR (a bus reader that waits for
    // WL_LOADS_B and drains the rest of the burst has them with the loads).
    if (due(protocol::kMsgLoadSigma, sample)) {
      protocol::LoadSigma<S> v;
      const protocol::FieldMask available = load_sigma_fields(loads, lv, out.running, out.model_consistent, v);
      send(v, available, counters);
    }
    if (due(protocol::kMsgLtr, sample)) {
      const protocol::Ltr<S> v{loads.axle_ltr[0], loads.axle_ltr[1], loads.axle_ltr[2], loads.vehicle_ltr};
      send(v, loads_available, counters);
    }
    const protocol::FieldMask state_available = out.running ? protocol::kAllFields : 0;
    const auto& x1 = out.x1;
    const auto& x2 = out.x2;
    if (due(protocol::kMsgRatesA, sample)) send(protocol::RatesA<S>{x2[0], x2[1], x2[2], x2[3]}, state_available, counters);
    if (due(protocol::kMsgRatesB, sample)) {
      send(protocol::RatesB<S>{x2[4], x2[5], x2[kHeave], x2[kRoll]}, state_available, counters);
    }
    if (due(protocol::kMsgStateA, sample)) send(protocol::StateA<S>{x1[0], x1[1], x1[2], x1[3]}, state_available, counters);
    if (due(protocol::kMsgStateB, sample)) {
      send(protocol::StateB<S>{x1[4], x1[5], x1[kHeave], x1[kRoll]}, state_available, counters);
    }
    if (due(protocol::kMsgVehicleWeight, sample)) {
      for (int j = 0; j < observer::kAxleCount; ++j) {
        const protocol::VehicleWeight<S> v{S(protocol::axle_location_of(j)),
                                           (loads.load_N[2 * j] + loads.load_N[2 * j + 1]) / g_, S(0), S(0)};
        // The axle location always; the weight when the loads are valid; the trailer's and the
        // cargo's weight are not known.
        constexpr protocol::FieldMask location = protocol::field_bit(&protocol::VehicleWeight<S>::axle_location);
        constexpr protocol::FieldMask weight = protocol::field_bit(&protocol::VehicleWeight<S>::axle_weight_kg);
        const protocol::FieldMask available = static_cast<protocol::FieldMask>(location | (lv ? weight : 0u));
        send(v, available, counters);
      }
    }
    // The status frame at its period, and at once (rate-limited) when an input or validity flag
    // changes, so a consumer learns what is wrong within the input's timeout, not up to a status
    // period later. ObserverConverged too: it latches, so a change is news (a restart, a fault).
    const std::uint8_t flags = out.health.word;
    const bool changed = have_sent_status_ && flags != sent_status_flags_ &&
                         static_cast<std::uint64_t>(step_count_ - status_step_) * config_.tick_us >= config_.status_min_gap_us;
    if (due(protocol::kMsgStatus, sample) || changed) {
      sent_status_flags_ = flags;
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
    }
    ++step_count_;
  }

 private:
  // With a sample counter, the fast frames go out in phase with it (the counter's modulo is a
  // multiple of their period in ticks), so a lockstep peer knows which sample each answer
  // belongs to.
  bool due(protocol::MessageId id, std::int16_t sample_counter) const {
    const std::uint32_t period = period_steps_[id];
    if (sample_counter >= 0 && static_cast<std::uint32_t>(protocol::kSampleCounterModulo) % period == 0) {
      return static_cast<std::uint32_t>(sample_counter) % period == 0;
    }
    return step_count_ % period == 0;
  }

  template <class View>
  void send(const View& v, protocol::FieldMask available, EcuCounters& counters) {
    S values[protocol::field_count<View>()];
    bool avail[protocol::field_count<View>()];
    protocol::view_values(v, available, values, avail);
    send_values(View::kId, values, avail, counters);
  }
  // One copy of the frame assembly for every message (not one per view: flash on the MCU).
  void send_values(protocol::MessageId id, const S* values, const bool* available, EcuCounters& counters) {
    hal::CanFrame f;
    const protocol::MessageDef& msg = protocol::kMessages[id];
    f.id = protocol::make_j1939_id(msg.priority, msg.pgn, config_.own_source);
    f.extended = true;
    f.dlc = msg.dlc;
    protocol::encode_message(msg, values, available, f.data);
    if (bus_.send(f) == hal::CanStatus::kOk) ++counters.frames_sent;
    else ++counters.send_failures;
  }

  const EcuConfig& config_;
  hal::CanBus& bus_;
  S g_;
  std::uint32_t period_steps_[protocol::kMessageCount] = {};
  std::uint32_t step_count_ = 0;
  std::uint32_t status_sequence_ = 0;
  std::uint32_t status_step_ = 0;  ///< step_count_ at the last status frame
  std::uint8_t sent_status_flags_ = 0;
  bool have_sent_status_ = false;
};

}  // namespace wheelload::app
