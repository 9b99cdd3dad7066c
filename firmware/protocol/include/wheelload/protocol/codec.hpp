#pragma once
/// Encoding and decoding of the protocol table's signals (little-endian bit fields with
/// J1939 not-available and error codes). Header-only, no allocation, no I/O.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "wheelload/protocol/protocol_table.hpp"

namespace wheelload::protocol {

/// The raw bits of a little-endian field of `bits` (1..32) starting at `start_bit` (counted
/// from bit 0 of byte 0, up to a 64-byte CAN FD payload). Reads only the bytes the field spans.
inline std::uint32_t extract_raw(const std::uint8_t* data, std::uint16_t start_bit, std::uint8_t bits) {
  const int first = start_bit / 8, last = (start_bit + bits - 1) / 8;
  const int shift = start_bit % 8;
  if (shift + bits <= 32) {
    // The field within four bytes (every field of the table but a 32-bit one off a byte
    // boundary): 32-bit arithmetic, which a Cortex-M does in one instruction where a 64-bit
    // shift by a variable amount takes eight.
    std::uint32_t word = 0;
    for (int b = last; b >= first; --b) word = (word << 8) | data[b];
    const std::uint32_t mask = bits >= 32 ? 0xFFFFFFFFu : ((1u << bits) - 1u);
    return (word >> shift) & mask;
  }
  // A field of at most 32 bits at any bit offset spans at most 5 bytes: gather them into one
  // 64-bit word (little-endian), then shift and mask.
  std::uint64_t word = 0;
  for (int b = last; b >= first; --b) word = (word << 8) | data[b];
  const std::uint64_t mask = bits >= 32 ? 0xFFFFFFFFull : ((1ull << bits) - 1ull);
  return static_cast<std::uint32_t>((word >> shift) & mask);
}

/// Writes `raw` into the field, leaving the other bits (also those of the bytes it shares) as
/// they are.
inline void insert_raw(std::uint8_t* data, std::uint16_t start_bit, std::uint8_t bits, std::uint32_t raw) {
  const int first = start_bit / 8, last = (start_bit + bits - 1) / 8;
  const int shift = start_bit % 8;
  if (shift + bits <= 32) {
    // Within four bytes: in 32 bits (extract_raw says why).
    std::uint32_t word = 0;
    for (int b = last; b >= first; --b) word = (word << 8) | data[b];
    const std::uint32_t mask = (bits >= 32 ? 0xFFFFFFFFu : ((1u << bits) - 1u)) << shift;
    word = (word & ~mask) | ((raw << shift) & mask);
    for (int b = first; b <= last; ++b, word >>= 8) data[b] = static_cast<std::uint8_t>(word);
    return;
  }
  std::uint64_t word = 0;
  for (int b = last; b >= first; --b) word = (word << 8) | data[b];
  const std::uint64_t mask = (bits >= 32 ? 0xFFFFFFFFull : ((1ull << bits) - 1ull)) << shift;
  word = (word & ~mask) | ((static_cast<std::uint64_t>(raw) << shift) & mask);
  for (int b = first; b <= last; ++b) data[b] = static_cast<std::uint8_t>(word >> (8 * (b - first)));
}

/// std::floor and std::ceil, bit for bit (the sign of a zero included) for every finite or
/// infinite argument, a NaN giving a NaN; in float without the library call (a Cortex-M4F's
/// FPU has no rounding instruction: floorf and ceilf are some 25 instructions of integer code
/// each, and encode_signal takes three per signal).
template <typename S>
S floor_value(S x) {
  return std::floor(x);
}
template <typename S>
S ceil_value(S x) {
  return std::ceil(x);
}
template <>
inline float floor_value<float>(float x) {
  if (!(std::fabs(x) < 8388608.0f)) return x;  // 2^23 and beyond: already whole (or inf, NaN)
  float t = static_cast<float>(static_cast<std::int32_t>(x));  // towards zero, exact below 2^23
  if (t > x) t -= 1.0f;
  return t == 0.0f ? std::copysign(t, x) : t;  // floor(-0) = -0
}
template <>
inline float ceil_value<float>(float x) {
  if (!(std::fabs(x) < 8388608.0f)) return x;
  float t = static_cast<float>(static_cast<std::int32_t>(x));
  if (t < x) t += 1.0f;
  return t == 0.0f ? std::copysign(t, x) : t;  // ceil(-0.5) = -0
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
/// A signal's scaling in S, converted from the table's doubles (on a single-precision FPU each
/// conversion is a library call; a signal takes four), so that the signals of a message that
/// share one scaling (the four loads of WL_LOADS_A, WL_STATUS's eight flags) convert it once.
template <typename S>
struct SignalScaling {
  S scale = S(1), offset = S(0);
  S low = S(0), high = S(0);  ///< [min, max] widened by the half step of slack the decoder allows
  S min = S(0), max = S(0);
};

template <typename S>
SignalScaling<S> signal_scaling(const SignalDef& sig) {
  SignalScaling<S> c;
  c.scale = static_cast<S>(sig.scale);
  c.offset = static_cast<S>(sig.offset);
  c.min = static_cast<S>(sig.min);
  c.max = static_cast<S>(sig.max);
  // Half a resolution step of slack: the range ends need not sit exactly on the raw grid.
  // Halved in S, not in double (software on a single-precision FPU): the same value, halving
  // being exact and rounding to S the same mantissa (for every scale of the table: test_protocol).
  const S slack = S(0.5) * c.scale;
  c.low = c.min - slack;
  c.high = c.max + slack;
  return c;
}

namespace detail {
inline bool same_bits(double a, double b) {
  std::uint64_t x = 0, y = 0;
  std::memcpy(&x, &a, sizeof x);
  std::memcpy(&y, &b, sizeof y);
  return x == y;  // not a == b: a double comparison is a library call on a single-precision FPU
}
}  // namespace detail

/// True when `a` and `b` scale alike (width, scale, offset and range bit for bit): what
/// signal_scaling() and signal_coding() make of one holds for the other.
inline bool same_scaling(const SignalDef& a, const SignalDef& b) {
  return a.bits == b.bits && detail::same_bits(a.scale, b.scale) && detail::same_bits(a.offset, b.offset) &&
         detail::same_bits(a.min, b.min) && detail::same_bits(a.max, b.max);
}

/// decode_signal() of a raw value that classify_raw() found valid, with the signal's scaling
/// already converted (signal_scaling(sig)).
template <typename S>
Decoded<S> decode_scaled(const SignalScaling<S>& c, std::uint32_t raw) {
  const S value = static_cast<S>(raw) * c.scale + c.offset;
  if (value < c.low || value > c.high) {
    return {S(0), SignalStatus::kOutOfRange};
  }
  return {value, SignalStatus::kValid};
}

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
  return decode_scaled(signal_scaling<S>(sig), raw);
}

/// What encode_signal works out from the table before it looks at the value: the scaling, and
/// the raw values that decode inside [min, max] with the decoder's half-step slack (and inside
/// the valid raw range), which the raw value is kept within.
template <typename S>
struct SignalCoding {
  SignalScaling<S> scaling;
  S raw_low = S(0), raw_high = S(0);
};

template <typename S>
SignalCoding<S> signal_coding(const SignalDef& sig) {
  SignalCoding<S> c;
  c.scaling = signal_scaling<S>(sig);
  const SignalScaling<S>& k = c.scaling;
  c.raw_low = ceil_value((k.min - k.offset) / k.scale - S(0.5) - S(1e-3));
  c.raw_high = floor_value((k.max - k.offset) / k.scale + S(0.5) + S(1e-3));
  const S top = static_cast<S>(max_valid_raw(sig.bits));
  if (c.raw_high > top) c.raw_high = top;
  return c;
}

/// encode_signal() of an available value with the signal's coding worked out (signal_coding(sig)).
template <typename S>
std::uint32_t encode_coded(const SignalDef& sig, const SignalCoding<S>& c, S value) {
  if (!std::isfinite(value)) return error_raw(sig.bits);
  const SignalScaling<S>& k = c.scaling;
  if (value < k.low || value > k.high) return error_raw(sig.bits);
  S raw = floor_value((value - k.offset) / k.scale + S(0.5));
  if (raw < c.raw_low) raw = c.raw_low < S(0) ? S(0) : c.raw_low;
  if (raw > c.raw_high) raw = c.raw_high;
  return static_cast<std::uint32_t>(raw);
}

/// The raw value for a physical value: not available when `available` is false, the error
/// code for a non-finite value or one outside the table's range (never clipped silently).
template <typename S>
std::uint32_t encode_signal(const SignalDef& sig, S value, bool available = true) {
  // All arithmetic in S: on a Cortex-M4F double is software emulated (about 2,700 instructions
  // per signal in double, docs/targets.md). Raw values stay below 2^16, exact in float.
  if (!available) return not_available_raw(sig.bits);
  return encode_coded(sig, signal_coding<S>(sig), value);  // a non-finite value: the error code
}

/// The bytes encode_message writes for `msg`: its DLC, and at least 8 (a classic frame shorter
/// than 8 bytes, RQST's 3, still gets all 8 buffer bytes set, as before CAN FD).
constexpr int encoded_length(const MessageDef& msg) { return msg.dlc < 8 ? 8 : msg.dlc; }

/// Each signal's coding (signal_coding()) of message `msg` into codings[0..signal_count-1]: a run
/// of signals that scale alike (same_scaling()) converted once. For a caller that encodes many
/// frames of one message (VW's one frame per axle): encode_message() with `codings`.
template <typename S>
void message_coding(const MessageDef& msg, SignalCoding<S>* codings) {
  for (std::uint8_t k = 0; k < msg.signal_count; ++k) {
    if (k > 0 && same_scaling(msg.signals[k - 1], msg.signals[k])) {
      codings[k] = codings[k - 1];
    } else {
      codings[k] = signal_coding<S>(msg.signals[k]);
    }
  }
}

/// Fills a frame's data bytes (encoded_length(msg): 8 for a classic frame, the DLC of an FD
/// frame, up to 64; `data` must hold that many): every byte starts as 0xFF (J1939: unused bits
/// are 1), then each signal is written from `values` (physical, table order) and `available` flags.
/// Each signal as encode_signal() encodes it; the coding is worked out once for a run of
/// signals that scale alike, or taken from `codings` (message_coding(msg)) when given.
template <typename S>
void encode_message(const MessageDef& msg, const S* values, const bool* available, std::uint8_t* data,
                    const SignalCoding<S>* codings = nullptr) {
  for (int b = 0; b < encoded_length(msg); ++b) data[b] = 0xFF;
  SignalCoding<S> coding;
  const SignalDef* coded = nullptr;  // the signal `coding` was worked out for
  for (std::uint8_t k = 0; k < msg.signal_count; ++k) {
    const SignalDef& sig = msg.signals[k];
    std::uint32_t raw = 0;
    // A non-finite value: encode_coded()'s error code.
    if (available != nullptr && !available[k]) {
      raw = not_available_raw(sig.bits);
    } else if (codings != nullptr) {
      raw = encode_coded(sig, codings[k], values[k]);
    } else {
      if (coded == nullptr || !same_scaling(*coded, sig)) {
        coding = signal_coding<S>(sig);
        coded = &sig;
      }
      raw = encode_coded(sig, coding, values[k]);
    }
    insert_raw(data, sig.start_bit, sig.bits, raw);
  }
}

}  // namespace wheelload::protocol
