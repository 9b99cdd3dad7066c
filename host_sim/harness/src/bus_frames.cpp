#include "wheelload/harness/bus_frames.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "wheelload/protocol/codec.hpp"

namespace wheelload::harness {

using namespace wheelload::protocol;

hal::CanFrame make_frame(MessageId id, SignalValues values, int source) {
  const MessageDef& m = kMessages[id];
  if (values.size < static_cast<std::size_t>(m.signal_count)) {
    throw std::invalid_argument(std::string("make_frame: ") + m.name + " has " + std::to_string(m.signal_count) +
                                " signals, " + std::to_string(values.size) + " values given");
  }
  hal::CanFrame f;
  f.id = make_j1939_id(m.priority, m.pgn, static_cast<std::uint8_t>(source < 0 ? m.default_source : source));
  f.extended = true;
  f.dlc = m.dlc;
  bool avail[16];
  for (int k = 0; k < m.signal_count; ++k) avail[k] = std::isfinite(values.data[k]);
  encode_message(m, values.data, avail, f.data);
  return f;
}

namespace {
double value_or_nan(const SignalDef& s, const std::uint8_t* data, bool& all_valid) {
  const auto d = decode_signal<double>(s, data);
  if (d.status != SignalStatus::kValid) {
    all_valid = false;
    return std::numeric_limits<double>::quiet_NaN();
  }
  return d.value;
}
// A status field or axle number as an integer; `na` when the field was not available (a NaN
// must not reach an integer conversion: that is undefined behaviour).
long integer_or(double v, long na) { return std::isfinite(v) ? static_cast<long>(v) : na; }
}  // namespace

MessageId absorb_ecu_frame(const hal::CanFrame& f, EcuReport& r) {
  if (!f.extended || f.remote || f.error || f.dlc != 8) return kMessageCount;
  const MessageId id = find_message(pgn_of(f.id));
  if (id == kMessageCount || kMessages[id].direction != Direction::kFromEcu) return kMessageCount;
  const MessageDef& m = kMessages[id];
  ++r.frames;
  bool ok = true;
  double v[16];
  for (int k = 0; k < m.signal_count; ++k) v[k] = value_or_nan(m.signals[k], f.data, ok);
  switch (id) {
    case kMsgLoadsA:
      for (int i = 0; i < 4; ++i) r.load_N[i] = v[i];
      r.loads_valid = ok;
      break;
    case kMsgLoadsB:
      r.load_N[4] = v[0];
      r.load_N[5] = v[1];
      r.vehicle_ltr = v[2];
      r.loads_valid = r.loads_valid && std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
      r.answered_sample = std::isfinite(v[3]) ? static_cast<int>(v[3]) : -1;
      ++r.load_frames;
      break;
    case kMsgLtr:
      for (int j = 0; j < 3; ++j) r.axle_ltr[j] = v[j];
      break;
    case kMsgRatesA:
      for (int i = 0; i < 4; ++i) r.qd[i] = v[i];
      break;
    case kMsgRatesB:
      for (int i = 0; i < 4; ++i) r.qd[4 + i] = v[i];
      break;
    case kMsgStateA:
      for (int i = 0; i < 4; ++i) r.q[i] = v[i];
      r.state_valid = ok;
      break;
    case kMsgStateB:
      for (int i = 0; i < 4; ++i) r.q[4 + i] = v[i];
      r.state_valid = r.state_valid && ok;
      break;
    case kMsgVehicleWeight: {
      const long axle = (integer_or(v[0], 0) >> 4) - 1;
      if (axle >= 0 && axle < 3) r.axle_weight_kg[axle] = v[1];
      break;
    }
    case kMsgStatus:
      r.have_status = true;
      r.converged = static_cast<int>(integer_or(v[0], -1));
      r.deflection_fresh = static_cast<int>(integer_or(v[1], -1));
      r.speed_fresh = static_cast<int>(integer_or(v[2], -1));
      r.lateral_fresh = static_cast<int>(integer_or(v[3], -1));
      r.road_fresh = static_cast<int>(integer_or(v[4], -1));
      r.status_loads_valid = static_cast<int>(integer_or(v[5], -1));
      r.road_mode = static_cast<int>(integer_or(v[6], -1));
      r.deflection_plausible = static_cast<int>(integer_or(v[7], -1));
      r.rejected_frames = integer_or(v[8], -1);
      r.missed_periods = integer_or(v[9], -1);
      r.sequence = integer_or(v[10], -1);
      r.restarts = integer_or(v[11], -1);
      ++r.status_frames;
      break;
    default:
      break;
  }
  return id;
}

}  // namespace wheelload::harness
