#pragma once
/// Encoding and decoding of the protocol table's signals (little-endian bit fields with
/// J1939 not-available and error codes). Header-only, no allocation, no I/O.
#include <cmath>
#include <cstdint>

#include "wheelload/protocol/protocol_table.hpp"

namespace wheelload::protocol {

/// The raw bits of a little-endian field of `bits` (1..32) starting at `start_bit` (counted
/// from bit 0 of byte 0, up to a 64-byte CAN FD payload). Reads only the bytes the field spans.
inline std::uint32_t extract_raw(const std::uint8_t* data, std::uint16_t start_bit, std::uint8_t bits) {
  // A field of at most 32 bits at any bit offset spans at most 5 bytes: gather them into one
  // 64-bit word (little-endian), then shift and mask.
  const int first = start_bit / 8, last = (start_bit + bits - 1) / 8;
  std::uint64_t word = 0;
  for (int b = last; b >= first; --b) word = (word << 8) | data[b];
  const std::uint64_t mask = bits >= 32 ? 0xFFFFFFFFull : ((1ull << bits) - 1ull);
  return static_cast<std::uint32_t>((word >> (start_bit % 8)) & mask);
}

/// Writes `raw` into the field, leaving the other bits (also those of the bytes it shares) as
/// they are.
inline void insert_raw(std::uint8_t* data, std::uint16_t start_bit, std::uint8_t bits, std::uint32_t raw) {
  const int first = start_bit / 8, last = (start_bit + bits - 1) / 8;
  std::uint64_t word = 0;
  for (int b = last; b >= first; --b) word = (word << 8) | data[b];
  const int shift = start_bit % 8;
  const std::uint64_t mask = (bits >= 32 ? 0xFFFFFFFFull : ((1ull << bits) - 1ull)) << shift;
  word = (word & ~mask) | ((static_cast<std::uint64_t>(raw) << shift) & mask);
  for (int b = first; b <= last; ++b) data[b] = static_cast<std::uint8_t>(word >> (8 * (b - first)));
}

enum class SignalStatus : std::uint8_t {
  kValid,
  kNotAvailable,  ///< the sender says it has no value
  kError,         ///< the sender flags an error
  kOutOfRange,    ///< a valid-looking raw value outside the table's physical range, or reserved
};

template <typename S>
struct Decoded {
  S value;  ///< physical value; 0 unless status == kValid
  SignalStatus status;
};

/// Decodes one signal of a frame's data.
template <typename S>
Decoded<S> decode_signal(const SignalDef& sig, const std::uint8_t* data) {
  const std::uint32_t raw = extract_raw(data, sig.start_bit, sig.bits);
  switch (classify_raw(raw, sig.bits)) {
    case RawState::kNotAvailable:
      return {S(0), SignalStatus::kNotAvailable};
    case RawState::kError:
      return {S(0), SignalStatus::kError};
    case RawState::kReserved:
      return {S(0), SignalStatus::kOutOfRange};
    case RawState::kValid:
      break;
  }
  const S value = static_cast<S>(raw) * static_cast<S>(sig.scale) + static_cast<S>(sig.offset);
  // Half a resolution step of slack: the range ends need not sit exactly on the raw grid.
  const S slack = static_cast<S>(0.5 * sig.scale);
  if (value < static_cast<S>(sig.min) - slack || value > static_cast<S>(sig.max) + slack) {
    return {S(0), SignalStatus::kOutOfRange};
  }
  return {value, SignalStatus::kValid};
}

/// The raw value for a physical value: not available when `available` is false, the error
/// code for a non-finite value or one outside the table's range (never clipped silently).
template <typename S>
std::uint32_t encode_signal(const SignalDef& sig, S value, bool available = true) {
  // All arithmetic in S: on a Cortex-M4F double is software emulated (about 2,700 instructions
  // per signal in double, docs/targets.md). Raw values stay below 2^16, exact in float.
  if (!available) return not_available_raw(sig.bits);
  if (!std::isfinite(value)) return error_raw(sig.bits);
  const S scale = static_cast<S>(sig.scale), offset = static_cast<S>(sig.offset);
  const S slack = S(0.5) * scale;
  if (value < static_cast<S>(sig.min) - slack || value > static_cast<S>(sig.max) + slack) return error_raw(sig.bits);
  S raw = std::floor((value - offset) / scale + S(0.5));
  // Keep the raw value on grid points that decode inside [min, max] with the decoder's half-step
  // slack (and inside the valid raw range), so that whatever is encoded decodes as valid.
  const S lo = std::ceil((static_cast<S>(sig.min) - offset) / scale - S(0.5) - S(1e-3));
  S hi = std::floor((static_cast<S>(sig.max) - offset) / scale + S(0.5) + S(1e-3));
  const S top = static_cast<S>(max_valid_raw(sig.bits));
  if (hi > top) hi = top;
  if (raw < lo) raw = lo < S(0) ? S(0) : lo;
  if (raw > hi) raw = hi;
  return static_cast<std::uint32_t>(raw);
}

/// The bytes encode_message writes for `msg`: its DLC, and at least 8 (a classic frame shorter
/// than 8 bytes, RQST's 3, still gets all 8 buffer bytes set, as before CAN FD).
constexpr int encoded_length(const MessageDef& msg) { return msg.dlc < 8 ? 8 : msg.dlc; }

/// Fills a frame's data bytes (encoded_length(msg): 8 for a classic frame, the DLC of an FD
/// frame, up to 64; `data` must hold that many): every byte starts as 0xFF (J1939: unused bits
/// are 1), then each signal is written from `values` (physical, table order) and `available` flags.
template <typename S>
void encode_message(const MessageDef& msg, const S* values, const bool* available, std::uint8_t* data) {
  for (int b = 0; b < encoded_length(msg); ++b) data[b] = 0xFF;
  for (std::uint8_t k = 0; k < msg.signal_count; ++k) {
    const SignalDef& sig = msg.signals[k];
    insert_raw(data, sig.start_bit, sig.bits, encode_signal(sig, values[k], available ? available[k] : true));
  }
}

}  // namespace wheelload::protocol
