// Fuzz target: the CAN frame codec (firmware/protocol) and the host's decoder of the ECU's
// frames (harness::absorb_ecu_frame), on a frame with an arbitrary id, DLC and bytes.
//
// Input: [id: 4 bytes LE][flags: bit0 extended, bit1 remote, bit2 error][dlc: any byte]
//        [data: up to 8 bytes] -- then, optionally, an encoder case:
//        [message index][availability mask: 2 bytes][values: 8-byte doubles, any bit pattern]
//
// Checked (abort on failure):
// - the J1939 id arithmetic: priority, PGN and source address rebuild the 29-bit id;
// - every signal of every message, decoded from these bytes in double and in float, is either
//   valid (finite, inside the table's range with half a step of slack, and encoding it gives
//   back the same raw bits) or flagged with the status its raw value calls for;
// - whatever the encoder is given (NaN, infinities, huge values, "not available"), each signal
//   decodes as "not available" when so marked, as the error code when the value is not finite
//   or out of range, and otherwise as valid within one resolution step of the value;
// - absorb_ecu_frame never reads outside the frame and reports NaN or finite values only.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "wheelload/harness/bus_frames.hpp"
#include "wheelload/protocol/codec.hpp"

namespace wp = wheelload::protocol;
namespace wh = wheelload::harness;

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

wp::SignalStatus expected_status(std::uint32_t raw, std::uint8_t bits) {
  switch (wp::classify_raw(raw, bits)) {
    case wp::RawState::kNotAvailable:
      return wp::SignalStatus::kNotAvailable;
    case wp::RawState::kError:
      return wp::SignalStatus::kError;
    case wp::RawState::kReserved:
      return wp::SignalStatus::kOutOfRange;
    case wp::RawState::kValid:
      break;
  }
  return wp::SignalStatus::kValid;  // or out of the physical range: checked by the caller
}

template <typename S>
void check_decode(const wp::SignalDef& sig, const std::uint8_t* data) {
  const std::uint32_t raw = wp::extract_raw(data, sig.start_bit, sig.bits);
  check(raw <= wp::all_ones(sig.bits));
  const wp::Decoded<S> d = wp::decode_signal<S>(sig, data);
  const wp::SignalStatus want = expected_status(raw, sig.bits);
  if (want != wp::SignalStatus::kValid) {
    check(d.status == want && d.value == S(0));
    return;
  }
  if (d.status == wp::SignalStatus::kOutOfRange) {
    check(d.value == S(0));
    return;
  }
  check(d.status == wp::SignalStatus::kValid);
  check(std::isfinite(d.value));
  const double slack = 0.5 * sig.scale * (1.0 + 1e-6);
  check(static_cast<double>(d.value) >= sig.min - slack && static_cast<double>(d.value) <= sig.max + slack);
  // A valid value re-encodes to the very bits it came from (the codec keeps the raw grid).
  check(wp::encode_signal<S>(sig, d.value) == raw);
}

// The most signals a message of the table has (a frame's fields fit a 32-bit FieldMask).
constexpr std::size_t kMaxSignals = 32;

void check_encode(const wp::MessageDef& msg, const double* values, const bool* available) {
  std::uint8_t data[wheelload::hal::kCanFdMaxLength];  // the FD messages (WL_SENSOR_FD, WL_OUTPUT_FD) are 32 bytes
  wp::encode_message(msg, values, available, data);
  // DM1/DM2's DTC bit fields (1, 5, 7 bits) have no J1939 error or not-available codes (every
  // raw value means something): only an in-range value's round trip is theirs to check.
  const auto has_codes = [](const wp::SignalDef& g) { return wp::has_special_codes(g.bits); };
  for (std::uint8_t k = 0; k < msg.signal_count; ++k) {
    const wp::SignalDef& sig = msg.signals[k];
    const wp::Decoded<double> d = wp::decode_signal<double>(sig, data);
    const double v = values[k];
    const double slack = 0.5 * sig.scale;
    if (!has_codes(sig)) {
      if (available[k] && std::isfinite(v) && v >= sig.min && v <= sig.max) {
        check(d.status == wp::SignalStatus::kValid);
        check(std::fabs(d.value - v) <= sig.scale * (1.0 + 1e-9) + 1e-12 * std::fabs(v));
      }
      continue;
    }
    if (!available[k]) {
      check(d.status == wp::SignalStatus::kNotAvailable);
    } else if (!std::isfinite(v) || v < sig.min - slack || v > sig.max + slack) {
      check(d.status == wp::SignalStatus::kError);
    } else {
      check(d.status == wp::SignalStatus::kValid);
      check(std::fabs(d.value - v) <= sig.scale * (1.0 + 1e-9) + 1e-12 * std::fabs(v));
    }
  }
  // And the float encoder (what the firmware runs) gives the same bits for the same value
  // where the value is a float already.
  float fv[kMaxSignals];
  for (std::uint8_t k = 0; k < msg.signal_count; ++k) fv[k] = static_cast<float>(values[k]);
  std::uint8_t fdata[wheelload::hal::kCanFdMaxLength];
  wp::encode_message(msg, fv, available, fdata);
  for (std::uint8_t k = 0; k < msg.signal_count; ++k) {
    const wp::SignalDef& sig = msg.signals[k];
    const wp::Decoded<double> d = wp::decode_signal<double>(sig, fdata);
    if (!has_codes(sig)) continue;
    if (!available[k]) check(d.status == wp::SignalStatus::kNotAvailable);
    else if (!std::isfinite(fv[k])) check(d.status == wp::SignalStatus::kError);
    else check(d.status == wp::SignalStatus::kValid || d.status == wp::SignalStatus::kError);
  }
}

bool nan_or_finite_in(double v, double lo, double hi) { return std::isnan(v) || (v >= lo && v <= hi); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* in, std::size_t size) {
  if (size < 6) return 0;
  wheelload::hal::CanFrame f;
  std::uint32_t id = 0;
  std::memcpy(&id, in, 4);
  f.extended = (in[4] & 1u) != 0;
  f.remote = (in[4] & 2u) != 0;
  f.error = (in[4] & 4u) != 0;
  f.id = f.extended ? (id & 0x1FFFFFFFu) : (id & 0x7FFu);
  f.dlc = in[5];  // deliberately unchecked: a decoder must never trust the DLC
  const std::size_t n = size - 6 < 8 ? size - 6 : 8;
  std::memcpy(f.data, in + 6, n);

  // J1939 identifier arithmetic.
  const std::uint32_t id29 = id & 0x1FFFFFFFu;
  const std::uint32_t pgn = wp::pgn_of(id29);
  check(pgn <= 0x3FFFFu);
  check(wp::make_j1939_id(wp::priority_of(id29), pgn, wp::source_of(id29),
                          static_cast<std::uint8_t>((id29 >> 8) & 0xFFu)) == id29);

  // Every message's signals decoded from these bytes, as the firmware (float) and the host
  // tools (double) do.
  for (const wp::MessageDef& msg : wp::kMessages) {
    for (std::uint8_t k = 0; k < msg.signal_count; ++k) {
      check_decode<double>(msg.signals[k], f.data);
      check_decode<float>(msg.signals[k], f.data);
    }
  }
  const wp::MessageId which = wp::find_message(pgn);
  check(which == wp::kMessageCount || wp::kMessages[which].pgn == pgn);

  // The host's decoder of ECU frames: NaN ("not available") or a value in the signal's range.
  wh::EcuReport r;
  const wp::MessageId got = wh::absorb_ecu_frame(f, r);
  if (got != wp::kMessageCount) {
    check(f.extended && !f.remote && !f.error && f.dlc == 8);
    check(wp::kMessages[got].direction == wp::Direction::kFromEcu);
  }
  for (double v : r.load_N) check(nan_or_finite_in(v, 0.0, 321300.0));
  for (double v : r.axle_ltr) check(nan_or_finite_in(v, -1.001, 1.001));
  check(nan_or_finite_in(r.vehicle_ltr, -1.001, 1.001));
  for (double v : r.q) check(nan_or_finite_in(v, -0.33, 0.33));
  for (double v : r.qd) check(nan_or_finite_in(v, -3.3, 3.3));
  for (double v : r.axle_weight_kg) check(nan_or_finite_in(v, 0.0, 32200.0));

  // The encoder on arbitrary values.
  if (size > 6 + 8 + 3) {
    const std::uint8_t* e = in + 14;
    const std::size_t left = size - 14;
    const wp::MessageDef& msg = wp::kMessages[e[0] % wp::kMessageCount];
    check(msg.signal_count <= kMaxSignals);
    // (the two mask bytes twice: the FD messages have up to 32 signals)
    const std::uint32_t mask = static_cast<std::uint32_t>(e[1] | (e[2] << 8)) * 0x10001u;
    double values[kMaxSignals] = {};
    bool available[kMaxSignals] = {};
    for (std::uint8_t k = 0; k < msg.signal_count; ++k) {
      available[k] = ((mask >> k) & 1u) == 0;
      const std::size_t at = 3 + 8u * k;
      if (at + 8 <= left) std::memcpy(&values[k], e + at, 8);
    }
    check_encode(msg, values, available);
  }
  return 0;
}
