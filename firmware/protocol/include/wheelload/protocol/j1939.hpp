#pragma once
/// SAE J1939 identifier arithmetic and the raw-value conventions (valid / error / not available).
/// Decoding is by PGN; the source address is data (tools that match exact identifiers break
/// when a node's address changes).
#include <cstdint>

namespace wheelload::protocol {

/// 29-bit J1939 identifier from its parts. For PDU1 PGNs (PF < 240) the PS byte of `pgn` must
/// be 0 and `destination` is placed there; for PDU2 it is ignored.
constexpr std::uint32_t make_j1939_id(std::uint8_t priority, std::uint32_t pgn, std::uint8_t source,
                                      std::uint8_t destination = 0xFF) {
  const std::uint32_t pf = (pgn >> 8) & 0xFFu;
  const std::uint32_t pgn_field = pf < 240 ? ((pgn & 0x3FF00u) | destination) : (pgn & 0x3FFFFu);
  return (static_cast<std::uint32_t>(priority & 0x7u) << 26) | (pgn_field << 8) | source;
}

/// The PGN of a 29-bit identifier (PDU1: the destination byte is cleared).
constexpr std::uint32_t pgn_of(std::uint32_t id) {
  const std::uint32_t pgn = (id >> 8) & 0x3FFFFu;
  return ((pgn >> 8) & 0xFFu) < 240 ? (pgn & 0x3FF00u) : pgn;
}
constexpr std::uint8_t source_of(std::uint32_t id) { return static_cast<std::uint8_t>(id & 0xFFu); }
constexpr std::uint8_t priority_of(std::uint32_t id) { return static_cast<std::uint8_t>((id >> 26) & 0x7u); }

/// What a raw field holds, by the J1939 ranges for its width (SAE J1939-71):
/// 16 bit: 0x0000-0xFAFF valid, 0xFE00-0xFEFF error, 0xFF00-0xFFFF not available;
/// 8 bit: 0x00-0xFA valid, 0xFE error, 0xFF not available; 2 bit: 0-1 valid, 2 error, 3 n/a.
/// 10 bit (WL_LOAD_SIGMA's bands): 0x000-0x3FC valid, 0x3FD reserved, 0x3FE error, 0x3FF not
/// available, and the same for every width from 9 to 15 bits (WL_SENSOR_FD's 12-, 13- and
/// 14-bit fields): all ones not available, all ones - 1 error, all ones - 2 reserved; 3 bit
/// (WL_STATUS_B's CalibrationStatus): 0-4 valid, 5 reserved, 6 error, 7 not available; 24 bit (the PGNs of RQST and ACKM): as J1939's 4-byte fields, by the top byte,
/// 0x000000-0xFAFFFF valid, 0xFE0000-0xFEFFFF error, 0xFF0000-0xFFFFFF not available.
/// J1939-71's tables found here give codes for 1-, 2- and 4-byte and 2-bit fields only; the
/// 9..15-, 3- and 24-bit codes are this protocol's choice, the 8-bit pattern carried to that width
/// (the two top codes error and not available, all ones = not available, as for every width).
enum class RawState : std::uint8_t { kValid, kError, kNotAvailable, kReserved };

/// The widths that have error and not-available codes (classify_raw's): 2, 3, 8, 9..16 and 24
/// bits. Every raw value of any other width means something (counters, J1939-73's 1-, 5- and
/// 7-bit DTC fields), so "not available" cannot be sent in one.
constexpr bool has_special_codes(std::uint8_t bits) {
  return bits == 2 || bits == 3 || bits == 8 || (bits >= 9 && bits <= 16) || bits == 24;
}

constexpr RawState classify_raw(std::uint32_t raw, std::uint8_t bits) {
  if (bits == 2) return raw == 3 ? RawState::kNotAvailable : (raw == 2 ? RawState::kError : RawState::kValid);
  if (bits == 8) {
    if (raw == 0xFF) return RawState::kNotAvailable;
    if (raw == 0xFE) return RawState::kError;
    return raw <= 0xFA ? RawState::kValid : RawState::kReserved;
  }
  if (bits == 16) {
    if (raw >= 0xFF00) return RawState::kNotAvailable;
    if (raw >= 0xFE00) return RawState::kError;
    return raw <= 0xFAFF ? RawState::kValid : RawState::kReserved;
  }
  if (bits >= 9 && bits <= 15) {
    const std::uint32_t ones = (1u << bits) - 1u;
    if (raw == ones) return RawState::kNotAvailable;
    if (raw == ones - 1u) return RawState::kError;
    return raw <= ones - 3u ? RawState::kValid : RawState::kReserved;
  }
  if (bits == 24) {
    if (raw >= 0xFF0000u) return RawState::kNotAvailable;
    if (raw >= 0xFE0000u) return RawState::kError;
    return raw <= 0xFAFFFFu ? RawState::kValid : RawState::kReserved;
  }
  if (bits == 3) {
    if (raw == 7) return RawState::kNotAvailable;
    if (raw == 6) return RawState::kError;
    return raw <= 4 ? RawState::kValid : RawState::kReserved;
  }
  // Other widths (counters, bit fields) have no reserved ranges in this protocol.
  return RawState::kValid;
}

/// All ones in a field of `bits` (1..32).
constexpr std::uint32_t all_ones(std::uint8_t bits) { return bits >= 32 ? 0xFFFFFFFFu : ((1u << bits) - 1u); }
/// The largest valid raw value of a field of `bits` width.
constexpr std::uint32_t max_valid_raw(std::uint8_t bits) {
  if (bits == 24) return 0xFAFFFFu;
  if (bits >= 9 && bits <= 15) return all_ones(bits) - 3u;
  return bits == 16 ? 0xFAFFu : (bits == 8 ? 0xFAu : (bits == 3 ? 4u : (bits == 2 ? 1u : all_ones(bits))));
}
/// The modulo a wrapping count sent in a field of `bits` width is taken by, so that it never
/// reaches the reserved, error or not-available codes (64256 for 16 bits, 251 for 8 bits).
constexpr std::uint32_t count_modulo(std::uint8_t bits) { return max_valid_raw(bits) + 1u; }
/// The protocol table's 2-, 3-, 8-, 9..15-, 16- and 24-bit fields all have codes for these.
constexpr std::uint32_t not_available_raw(std::uint8_t bits) { return all_ones(bits); }
constexpr std::uint32_t error_raw(std::uint8_t bits) {
  if (bits == 24) return 0xFE0000u;
  return bits == 16 ? 0xFE00u : (bits == 8 ? 0xFEu : (bits == 2 ? 2u : all_ones(bits) - 1u));
}

}  // namespace wheelload::protocol
