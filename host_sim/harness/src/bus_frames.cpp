#include "wheelload/harness/bus_frames.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "wheelload/observer/vehicle_model.hpp"
#include "wheelload/protocol/codec.hpp"
#include "wheelload/protocol/messages.hpp"

namespace wheelload::harness {

using namespace wheelload::protocol;

hal::CanFrame frame_header(MessageId id, int source) {
  const MessageDef& m = kMessages[id];
  hal::CanFrame f;
  f.id = make_j1939_id(m.priority, m.pgn, static_cast<std::uint8_t>(source < 0 ? m.default_source : source));
  f.extended = true;
  f.dlc = m.dlc;
  f.fd = m.fd;  // a CAN FD message goes out as an FD frame with bit-rate switch (J1939-22 style)
  f.brs = m.fd;
  return f;
}

hal::CanFrame make_frame(MessageId id, SignalValues values, int source) {
  const MessageDef& m = kMessages[id];
  if (values.size < static_cast<std::size_t>(m.signal_count)) {
    throw std::invalid_argument(std::string("make_frame: ") + m.name + " has " + std::to_string(m.signal_count) +
                                " signals, " + std::to_string(values.size) + " values given");
  }
  hal::CanFrame f = frame_header(id, source);
  bool avail[16];
  for (int k = 0; k < m.signal_count; ++k) avail[k] = std::isfinite(values.data[k]);
  encode_message(m, values.data, avail, f.data);
  return f;
}

namespace {
// A view of frame `f`, every field not valid (not available, error, out of range) set to NaN;
// `all_valid` says whether every field was valid.
template <class View>
View decode_or_nan(const hal::CanFrame& f, bool& all_valid) {
  View v;
  const FieldMask valid = decode_view(f.data, v);
  for (int k = 0; k < field_count<View>(); ++k) {
    if ((valid & (1u << k)) == 0) v.*View::kFields[k] = std::numeric_limits<double>::quiet_NaN();
  }
  all_valid = protocol::all_valid(v, valid);
  return v;
}
// A status field or axle number as an integer; `na` when the field was not available (a NaN
// must not reach an integer conversion: that is undefined behaviour).
long integer_or(double v, long na) { return std::isfinite(v) ? static_cast<long>(v) : na; }
int flag_or(double v) { return static_cast<int>(integer_or(v, -1)); }

using Layout = observer::VehicleModel<double, 1>;  // the order of q and qd: wheels, heave, roll
constexpr int kHeave = Layout::heave_index(0);
constexpr int kRoll = Layout::roll_index(0);
}  // namespace

MessageId absorb_ecu_frame(const hal::CanFrame& f, EcuReport& r) {
  if (!f.extended || f.remote || f.error) return kMessageCount;
  const MessageId id = find_message(pgn_of(f.id));
  if (id == kMessageCount || kMessages[id].direction != Direction::kFromEcu) return kMessageCount;
  if (f.dlc != kMessages[id].dlc) return kMessageCount;
  ++r.frames;
  bool ok = true;
  switch (id) {
    case kMsgLoadsA: {
      const auto v = decode_or_nan<LoadsA<double>>(f, ok);
      r.load_N[0] = v.f1_N;
      r.load_N[1] = v.f2_N;
      r.load_N[2] = v.f3_N;
      r.load_N[3] = v.f4_N;
      r.loads_valid = ok;
      break;
    }
    case kMsgLoadsB: {
      const auto v = decode_or_nan<LoadsB<double>>(f, ok);
      r.load_N[4] = v.f5_N;
      r.load_N[5] = v.f6_N;
      r.vehicle_ltr = v.vehicle_ltr;
      r.loads_valid = r.loads_valid && std::isfinite(v.f5_N) && std::isfinite(v.f6_N) && std::isfinite(v.vehicle_ltr);
      r.answered_sample = std::isfinite(v.answered_sample) ? static_cast<int>(v.answered_sample) : -1;
      ++r.load_frames;
      break;
    }
    case kMsgOutputFd: {
      // CAN FD: the loads, LTRs and bands of one output in one frame; counts as a load update.
      const auto v = decode_or_nan<OutputFd<double>>(f, ok);
      r.load_N = {v.f1_N, v.f2_N, v.f3_N, v.f4_N, v.f5_N, v.f6_N};
      r.vehicle_ltr = v.vehicle_ltr;
      r.axle_ltr = {v.axle1_ltr, v.axle2_ltr, v.axle3_ltr};
      r.load_sigma_N = {v.f1_sigma_N, v.f2_sigma_N, v.f3_sigma_N, v.f4_sigma_N, v.f5_sigma_N, v.f6_sigma_N};
      r.model_consistent = flag_or(v.model_consistent);
      bool finite = std::isfinite(v.vehicle_ltr) && flag_or(v.loads_valid) == 1;
      for (const double x : r.load_N) finite = finite && std::isfinite(x);
      r.loads_valid = finite;
      r.answered_sample = std::isfinite(v.answered_sample) ? static_cast<int>(v.answered_sample) : -1;
      ++r.load_frames;
      break;
    }
    case kMsgLoadSigma: {
      const auto v = decode_or_nan<LoadSigma<double>>(f, ok);
      r.load_sigma_N = {v.f1_sigma_N, v.f2_sigma_N, v.f3_sigma_N, v.f4_sigma_N, v.f5_sigma_N, v.f6_sigma_N};
      r.model_consistent = flag_or(v.model_consistent);
      break;
    }
    case kMsgLtr: {
      const auto v = decode_or_nan<Ltr<double>>(f, ok);
      r.axle_ltr[0] = v.axle1_ltr;
      r.axle_ltr[1] = v.axle2_ltr;
      r.axle_ltr[2] = v.axle3_ltr;
      break;
    }
    case kMsgRatesA: {
      const auto v = decode_or_nan<RatesA<double>>(f, ok);
      r.qd[0] = v.q1_mps;
      r.qd[1] = v.q2_mps;
      r.qd[2] = v.q3_mps;
      r.qd[3] = v.q4_mps;
      break;
    }
    case kMsgRatesB: {
      const auto v = decode_or_nan<RatesB<double>>(f, ok);
      r.qd[4] = v.q5_mps;
      r.qd[5] = v.q6_mps;
      r.qd[kHeave] = v.heave_mps;
      r.qd[kRoll] = v.roll_radps;
      break;
    }
    case kMsgStateA: {
      const auto v = decode_or_nan<StateA<double>>(f, ok);
      r.q[0] = v.q1_m;
      r.q[1] = v.q2_m;
      r.q[2] = v.q3_m;
      r.q[3] = v.q4_m;
      r.state_valid = ok;
      break;
    }
    case kMsgStateB: {
      const auto v = decode_or_nan<StateB<double>>(f, ok);
      r.q[4] = v.q5_m;
      r.q[5] = v.q6_m;
      r.q[kHeave] = v.heave_m;
      r.q[kRoll] = v.roll_rad;
      r.state_valid = r.state_valid && ok;
      break;
    }
    case kMsgRollover: {
      const auto v = decode_or_nan<Rollover<double>>(f, ok);
      r.ltr_predicted = v.predicted_ltr;
      r.worst_axle_ltr = v.worst_axle_ltr;
      r.recommended_speed_mps = v.recommended_speed_kmh / 3.6;
      r.time_to_rollover_s = v.time_to_rollover_s;
      r.warning_level = flag_or(v.warning_level);
      r.baseline_triggered = flag_or(v.baseline_trigger);
      ++r.rollover_frames;
      break;
    }
    case kMsgVehicleWeight: {
      const auto v = decode_or_nan<VehicleWeight<double>>(f, ok);
      const long axle = axle_index_of(static_cast<int>(integer_or(v.axle_location, 0)));
      if (axle >= 0 && axle < static_cast<long>(r.axle_weight_kg.size())) r.axle_weight_kg[axle] = v.axle_weight_kg;
      break;
    }
    case kMsgStatus: {
      const auto v = decode_or_nan<Status<double>>(f, ok);
      r.have_status = true;
      r.converged = flag_or(v.observer_converged);
      r.deflection_fresh = flag_or(v.deflection_fresh);
      r.speed_fresh = flag_or(v.speed_fresh);
      r.lateral_fresh = flag_or(v.lateral_accel_fresh);
      r.road_fresh = flag_or(v.road_fresh);
      r.status_loads_valid = flag_or(v.loads_valid);
      r.road_mode = flag_or(v.road_mode);
      r.deflection_plausible = flag_or(v.deflection_plausible);
      r.rejected_frames = integer_or(v.rejected_frames, -1);
      r.missed_periods = integer_or(v.missed_periods, -1);
      r.sequence = integer_or(v.sequence_counter, -1);
      r.restarts = integer_or(v.observer_restarts, -1);
      ++r.status_frames;
      break;
    }
    default:
      break;
  }
  return id;
}

}  // namespace wheelload::harness
