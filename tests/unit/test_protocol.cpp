// The protocol table and its codec (firmware/protocol): table sanity (layout, ranges against the
// J1939 reserved codes of each width, PGNs, what J1939-71 specifies for the standard messages),
// the J1939 identifier helpers, raw classification, encode/decode round trips with
// not-available, error and out-of-range values, and the typed message views (messages.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <bitset>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "wheelload/protocol/bus_load.hpp"
#include "wheelload/protocol/bus_profiles.hpp"
#include "wheelload/protocol/codec.hpp"
#include "wheelload/protocol/j1939.hpp"
#include "wheelload/protocol/messages.hpp"
#include "wheelload/protocol/protocol_table.hpp"

namespace wp = wheelload::protocol;

namespace {

std::string where(const wp::MessageDef& m, const wp::SignalDef& s) { return std::string(m.name) + "." + s.name; }

const wp::MessageDef& message(const char* name) {
  for (const wp::MessageDef& m : wp::kMessages) {
    if (std::strcmp(m.name, name) == 0) return m;
  }
  ADD_FAILURE() << "no message " << name;
  return wp::kMessages[0];
}

const wp::SignalDef* signal(const wp::MessageDef& m, const char* name) {
  for (std::uint8_t k = 0; k < m.signal_count; ++k) {
    if (std::strcmp(m.signals[k].name, name) == 0) return &m.signals[k];
  }
  return nullptr;
}

/// The bits of a 64-byte (CAN FD) payload a signal occupies.
using PayloadBits = std::bitset<8 * 64>;
PayloadBits field_mask(const wp::SignalDef& s) {
  PayloadBits mask;
  for (int b = s.start_bit; b < s.start_bit + s.bits && b < 8 * 64; ++b) mask.set(static_cast<std::size_t>(b));
  return mask;
}

/// The raw value the codec's rounding gives a physical value (no range checks).
double raw_of(const wp::SignalDef& s, double v) { return std::floor((v - s.offset) / s.scale + 0.5); }

bool is_dbc_identifier(const char* s) {
  const std::size_t n = std::strlen(s);
  if (n == 0 || n > 32 || (s[0] >= '0' && s[0] <= '9')) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = s[i];
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

double half_step(const wp::SignalDef& s) { return 0.5 * s.scale * (1.0 + 1e-9); }

// The widths with J1939 error / not-available codes (j1939.hpp). J1939-73's DTC bit fields in
// DM1/DM2 (SPN bits, FMI, occurrence count, conversion method: 1, 5, 7 bits) have none: every
// raw value means something.
bool has_codes(const wp::SignalDef& s) { return wp::has_special_codes(s.bits); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// The table

TEST(ProtocolTable, MessagesAreWellFormed) {
  std::set<std::string> names;
  for (const wp::MessageDef& m : wp::kMessages) {
    SCOPED_TRACE(m.name);
    EXPECT_TRUE(is_dbc_identifier(m.name)) << "message names must be DBC identifiers of at most 32 characters";
    EXPECT_TRUE(names.insert(m.name).second) << "duplicate message name";
    // J1939's Request is 3 bytes, the two CAN FD frames 32 (an FD length), every other frame
    // 8. Only the request and the acknowledgment (events) and the diagnostics (on request,
    // issue 16) have no period (0).
    const bool request = std::strcmp(m.name, "RQST") == 0;
    const bool on_event = request || std::strcmp(m.name, "ACKM") == 0 || std::strncmp(m.name, "WL_RATES_", 9) == 0 ||
                          std::strncmp(m.name, "WL_STATE_", 9) == 0 || std::strcmp(m.name, "DM2") == 0 ||
                          std::strcmp(m.name, "DM11") == 0 || std::strncmp(m.name, "TP_", 3) == 0;
    const bool fd = std::strcmp(m.name, "WL_SENSOR_FD") == 0 || std::strcmp(m.name, "WL_OUTPUT_FD") == 0;
    EXPECT_EQ(m.fd, fd);
    EXPECT_EQ(m.dlc, request ? 3 : (fd ? 32 : 8));
    EXPECT_LE(m.priority, 7);
    if (on_event) EXPECT_EQ(m.period_ms, 0);
    else EXPECT_GT(m.period_ms, 0);
    EXPECT_LT(m.default_source, 0xFE) << "0xFE (null) and 0xFF (global) are not source addresses";
    ASSERT_NE(m.signals, nullptr);
    EXPECT_GE(m.signal_count, 1);
    EXPECT_NE(m.comment, nullptr);
    std::set<std::string> signal_names;
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      const wp::SignalDef& s = m.signals[k];
      EXPECT_TRUE(is_dbc_identifier(s.name)) << where(m, s) << ": not a DBC identifier of at most 32 characters";
      EXPECT_TRUE(signal_names.insert(s.name).second) << where(m, s) << ": duplicate signal name";
      EXPECT_NE(s.unit, nullptr);
      EXPECT_NE(s.comment, nullptr);
    }
  }
}

TEST(ProtocolTable, EverySignalFitsTheFrameAndTheCodec) {
  for (const wp::MessageDef& m : wp::kMessages) {
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      const wp::SignalDef& s = m.signals[k];
      EXPECT_GE(s.bits, 1) << where(m, s);
      EXPECT_LE(s.bits, 32) << where(m, s) << ": the codec handles fields of at most 32 bits";
      EXPECT_LE(s.start_bit + s.bits, 8 * 64) << where(m, s) << ": does not fit a CAN FD frame's 64 bytes";
      EXPECT_LE(s.start_bit + s.bits, 8 * m.dlc) << where(m, s) << ": does not fit the DLC";
    }
  }
}

TEST(ProtocolTable, NoTwoSignalsOfAMessageOverlap) {
  for (const wp::MessageDef& m : wp::kMessages) {
    PayloadBits used;
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      const wp::SignalDef& s = m.signals[k];
      EXPECT_TRUE((used & field_mask(s)).none()) << where(m, s) << " overlaps an earlier signal of " << m.name;
      used |= field_mask(s);
    }
  }
}

TEST(ProtocolTable, EveryRangeFitsItsRawWidthWithTheJ1939ReservedCodes) {
  for (const wp::MessageDef& m : wp::kMessages) {
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      const wp::SignalDef& s = m.signals[k];
      SCOPED_TRACE(where(m, s));
      ASSERT_TRUE(std::isfinite(s.scale) && std::isfinite(s.offset) && std::isfinite(s.min) && std::isfinite(s.max));
      ASSERT_GT(s.scale, 0.0);
      EXPECT_LT(s.min, s.max);
      const double lo = raw_of(s, s.min);
      const double hi = raw_of(s, s.max);
      EXPECT_GE(lo, 0.0) << "min " << s.min << " is below the offset " << s.offset;
      EXPECT_LE(hi, static_cast<double>(wp::max_valid_raw(s.bits)))
          << "max " << s.max << " needs raw " << hi << " but the largest valid raw value of a " << int(s.bits)
          << "-bit field is " << wp::max_valid_raw(s.bits) << " (above it: J1939 reserved, error "
          << wp::error_raw(s.bits) << " and not available " << wp::not_available_raw(s.bits)
          << "); the codec clips such values and decodes those raw values as not valid";
      if (hi <= static_cast<double>(wp::max_valid_raw(s.bits)) && lo >= 0.0) {
        EXPECT_EQ(wp::classify_raw(static_cast<std::uint32_t>(lo), s.bits), wp::RawState::kValid);
        EXPECT_EQ(wp::classify_raw(static_cast<std::uint32_t>(hi), s.bits), wp::RawState::kValid);
      }
    }
  }
}

TEST(ProtocolTable, PgnsAreUniqueAndFound) {
  std::set<std::uint32_t> pgns;
  for (std::uint8_t i = 0; i < wp::kMessageCount; ++i) {
    const wp::MessageDef& m = wp::kMessages[i];
    SCOPED_TRACE(m.name);
    EXPECT_TRUE(pgns.insert(m.pgn).second) << "PGN " << m.pgn << " used twice";
    EXPECT_LE(m.pgn, 0x3FFFFu);
    if (((m.pgn >> 8) & 0xFFu) < 240) {
      EXPECT_EQ(m.pgn & 0xFFu, 0u) << "a PDU1 PGN has PS = 0";
    }
    EXPECT_EQ(wp::find_message(m.pgn), static_cast<wp::MessageId>(i));
  }
  EXPECT_EQ(wp::find_message(0xFF99), wp::kMessageCount);
}

TEST(ProtocolTable, ProprietaryPgnsAreInProprietaryB) {
  for (const wp::MessageDef& m : wp::kMessages) {
    const bool proprietary = std::strncmp(m.name, "WL_", 3) == 0;
    if (proprietary) {
      EXPECT_GE(m.pgn, 0xFF00u) << m.name;
      EXPECT_LE(m.pgn, 0xFFFFu) << m.name;
    } else {
      EXPECT_FALSE(m.pgn >= 0xFF00u && m.pgn <= 0xFFFFu) << m.name << " is a J1939 message, not proprietary";
    }
  }
}

TEST(ProtocolTable, StandardMessagesFollowJ1939_71) {
  struct Expect {
    const char* message;
    const char* signal;
    int start_bit, bits;
    double scale, offset;
  };
  const Expect expected[] = {
      {"CCVS", "WheelBasedVehicleSpeed", 8, 16, 1.0 / 256.0, 0.0},       // SPN 84
      {"VDC2", "SteeringWheelAngle", 0, 16, 1.0 / 1024.0, -31.374},      // SPN 1807
      {"VDC2", "YawRate", 24, 16, 1.0 / 8192.0, -3.92},                  // SPN 1808
      {"VDC2", "LateralAcceleration", 40, 16, 1.0 / 2048.0, -15.687},    // SPN 1809
      {"VDC2", "LongitudinalAcceleration", 56, 8, 0.1, -12.5},           // SPN 1810
      {"VW", "AxleLocation", 0, 8, 1.0, 0.0},                            // SPN 928
      {"VW", "AxleWeight", 8, 16, 0.5, 0.0},                             // SPN 582
      {"VW", "TrailerWeight", 24, 16, 2.0, 0.0},                         // SPN 180
      {"VW", "CargoWeight", 40, 16, 2.0, 0.0},                           // SPN 181
      {"CVW", "PoweredVehicleWeight", 0, 16, 10.0, 0.0},                 // SPN 1585
      {"CVW", "GrossCombinationWeight", 16, 16, 10.0, 0.0},              // SPN 1760
      {"RQST", "RequestedPgn", 0, 24, 1.0, 0.0},                         // J1939-21
      {"ACKM", "ControlByte", 0, 8, 1.0, 0.0},                           // J1939-21
      {"ACKM", "GroupFunctionValue", 8, 8, 1.0, 0.0},
      {"ACKM", "AddressAcknowledged", 32, 8, 1.0, 0.0},
      {"ACKM", "AcknowledgedPgn", 40, 24, 1.0, 0.0},
  };
  EXPECT_EQ(message("CVW").pgn, 65136u);
  EXPECT_EQ(message("RQST").pgn, 59904u);
  EXPECT_EQ(message("ACKM").pgn, 59392u);
  EXPECT_EQ(message("RQST").direction, wp::Direction::kToEcu);
  EXPECT_EQ(message("ACKM").direction, wp::Direction::kFromEcu);
  // VW and CVW: J1939 sends them on request; this ECU also every second.
  EXPECT_EQ(message("VW").period_ms, 1000);
  EXPECT_EQ(message("CVW").period_ms, 1000);
  EXPECT_EQ(message("CCVS").pgn, 65265u);
  EXPECT_EQ(message("VDC2").pgn, 61449u);
  EXPECT_EQ(message("VW").pgn, 65258u);
  EXPECT_EQ(message("CCVS").period_ms, 100);
  EXPECT_EQ(message("VDC2").period_ms, 10);
  for (const Expect& e : expected) {
    SCOPED_TRACE(std::string(e.message) + "." + e.signal);
    const wp::SignalDef* s = signal(message(e.message), e.signal);
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->start_bit, e.start_bit);
    EXPECT_EQ(s->bits, e.bits);
    EXPECT_EQ(s->scale, e.scale);
    EXPECT_EQ(s->offset, e.offset);
  }
}

TEST(ProtocolTable, LoadSigmaFrameIsLaidOutAsSpecified) {
  // GIVEN the issue-14 band frame THEN: appended after every earlier message (their ids kept),
  // PGN 0xFF27, priority 3, from the ECU every 100 ms (issue 16's default profile: the bands
  // change slowly; the loads every 20 ms); six 10-bit bands of
  // 50 N per bit in bits 0..59, wheel order, 0..51,000 N; ModelConsistent a 2-bit state at 60.
  EXPECT_EQ(wp::kMsgLoadSigma, wp::kMsgSemitrailerImu + 1);
  const wp::MessageDef& m = wp::kMessages[wp::kMsgLoadSigma];
  EXPECT_STREQ(m.name, "WL_LOAD_SIGMA");
  EXPECT_EQ(m.pgn, 0xFF27u);
  EXPECT_EQ(m.priority, 3);
  EXPECT_EQ(m.default_source, wp::kSaWheelload);
  EXPECT_EQ(m.direction, wp::Direction::kFromEcu);
  EXPECT_EQ(m.period_ms, 100);
  ASSERT_EQ(m.signal_count, 7);
  const char* names[] = {"F1_FrontLeftLoadSigma",  "F2_FrontRightLoadSigma",  "F3_RearLeftLoadSigma",
                         "F4_RearRightLoadSigma", "F5_TrailerLeftLoadSigma", "F6_TrailerRightLoadSigma"};
  for (int i = 0; i < 6; ++i) {
    const wp::SignalDef& s = m.signals[i];
    SCOPED_TRACE(names[i]);
    EXPECT_STREQ(s.name, names[i]);
    EXPECT_EQ(s.start_bit, 10 * i);
    EXPECT_EQ(s.bits, 10);
    EXPECT_EQ(s.scale, 50.0);
    EXPECT_EQ(s.offset, 0.0);
    EXPECT_EQ(s.min, 0.0);
    EXPECT_EQ(s.max, 51000.0);
    EXPECT_STREQ(s.unit, "N");
  }
  const wp::SignalDef* mc = signal(m, "ModelConsistent");
  ASSERT_NE(mc, nullptr);
  EXPECT_EQ(mc->start_bit, 60);
  EXPECT_EQ(mc->bits, 2);
  EXPECT_EQ(mc->max, 1.0);
  // Bits 62-63 are reserved: sent as ones.
  const double v[] = {100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 1.0};
  std::uint8_t d[64];
  wp::encode_message(m, v, nullptr, d);
  EXPECT_EQ(d[7] >> 6, 0x3);
  // 51,000 N is the largest valid raw value of 10 bits (1020): above it the reserved codes.
  std::uint8_t top[8];
  const double tops[] = {51000.0, 51000.0, 51000.0, 51000.0, 51000.0, 51000.0, 0.0};
  wp::encode_message(m, tops, nullptr, top);
  EXPECT_EQ(wp::extract_raw(top, 0, 10), 1020u);
  EXPECT_EQ(wp::extract_raw(top, 60, 2), 0u);
}

// ---------------------------------------------------------------------------------------------
// J1939 identifiers and raw codes

TEST(J1939, IdentifierHelpers) {
  static_assert(wp::make_j1939_id(6, 0xFEEA, 0x00) == 0x18FEEA00u, "constexpr");
  EXPECT_EQ(wp::priority_of(0x18FEEA00u), 6);
  EXPECT_EQ(wp::pgn_of(0x18FEEA00u), 0xFEEAu);
  EXPECT_EQ(wp::source_of(0x18FEEA00u), 0x00);
  EXPECT_EQ(wp::pgn_of(0x98FEEA00u & 0x1FFFFFFFu), 0xFEEAu);  // a DBC id with bit 31 set
  EXPECT_EQ(wp::make_j1939_id(6, 0xFEEA, 0x3A, 0x12), 0x18FEEA3Au) << "PDU2: the destination is ignored";
  // PDU1: the PS byte is the destination and is not part of the PGN.
  EXPECT_EQ(wp::make_j1939_id(6, 0xEA00, 0x3A, 0x00), 0x18EA003Au);
  EXPECT_EQ(wp::make_j1939_id(6, 0xEA00, 0x3A), 0x18EAFF3Au);
  EXPECT_EQ(wp::pgn_of(0x18EA173Au), 0xEA00u);
  EXPECT_EQ(wp::source_of(0x18EA173Au), 0x3A);
  // Data page and priority bits.
  EXPECT_EQ(wp::make_j1939_id(3, 0x1FF10, 0x2F), 0x0DFF102Fu);
  EXPECT_EQ(wp::pgn_of(0x0DFF102Fu), 0x1FF10u);
  EXPECT_EQ(wp::make_j1939_id(7, 0xF009, 0x0B), 0x1CF0090Bu);
  EXPECT_EQ(wp::priority_of(0x1CF0090Bu), 7);
  // Every table message survives the round trip through its identifier, from any source.
  for (const wp::MessageDef& m : wp::kMessages) {
    for (std::uint8_t sa : {m.default_source, std::uint8_t{0x17}, std::uint8_t{0xFD}}) {
      const std::uint32_t id = wp::make_j1939_id(m.priority, m.pgn, sa);
      EXPECT_LE(id, 0x1FFFFFFFu);
      EXPECT_EQ(wp::pgn_of(id), m.pgn) << m.name;
      EXPECT_EQ(wp::source_of(id), sa) << m.name;
      EXPECT_EQ(wp::priority_of(id), m.priority) << m.name;
      EXPECT_EQ(wp::find_message(wp::pgn_of(id)), wp::find_message(m.pgn));
    }
  }
}

TEST(J1939, RawClassificationByWidth) {
  using wp::RawState;
  EXPECT_EQ(wp::classify_raw(0x0000, 16), RawState::kValid);
  EXPECT_EQ(wp::classify_raw(0xFAFF, 16), RawState::kValid);
  EXPECT_EQ(wp::classify_raw(0xFB00, 16), RawState::kReserved);
  EXPECT_EQ(wp::classify_raw(0xFDFF, 16), RawState::kReserved);
  EXPECT_EQ(wp::classify_raw(0xFE00, 16), RawState::kError);
  EXPECT_EQ(wp::classify_raw(0xFEFF, 16), RawState::kError);
  EXPECT_EQ(wp::classify_raw(0xFF00, 16), RawState::kNotAvailable);
  EXPECT_EQ(wp::classify_raw(0xFFFF, 16), RawState::kNotAvailable);
  EXPECT_EQ(wp::classify_raw(0xFA, 8), RawState::kValid);
  EXPECT_EQ(wp::classify_raw(0xFB, 8), RawState::kReserved);
  EXPECT_EQ(wp::classify_raw(0xFE, 8), RawState::kError);
  EXPECT_EQ(wp::classify_raw(0xFF, 8), RawState::kNotAvailable);
  EXPECT_EQ(wp::classify_raw(0, 2), RawState::kValid);
  EXPECT_EQ(wp::classify_raw(1, 2), RawState::kValid);
  EXPECT_EQ(wp::classify_raw(2, 2), RawState::kError);
  EXPECT_EQ(wp::classify_raw(3, 2), RawState::kNotAvailable);
  // 10 bits (WL_LOAD_SIGMA): the 8-bit pattern, all ones not available.
  EXPECT_EQ(wp::classify_raw(0x000, 10), RawState::kValid);
  EXPECT_EQ(wp::classify_raw(0x3FC, 10), RawState::kValid);
  EXPECT_EQ(wp::classify_raw(0x3FD, 10), RawState::kReserved);
  EXPECT_EQ(wp::classify_raw(0x3FE, 10), RawState::kError);
  EXPECT_EQ(wp::classify_raw(0x3FF, 10), RawState::kNotAvailable);
  // 3 bits (WL_STATUS_B's CalibrationStatus): the same pattern, 7 not available.
  for (std::uint32_t raw = 0; raw <= 4; ++raw) EXPECT_EQ(wp::classify_raw(raw, 3), RawState::kValid) << raw;
  EXPECT_EQ(wp::classify_raw(5, 3), RawState::kReserved);
  EXPECT_EQ(wp::classify_raw(6, 3), RawState::kError);
  EXPECT_EQ(wp::classify_raw(7, 3), RawState::kNotAvailable);
  // 24 bits (the PGNs of RQST and ACKM): J1939's multi-byte pattern by the top byte.
  EXPECT_EQ(wp::classify_raw(0x03FFFF, 24), RawState::kValid);
  EXPECT_EQ(wp::classify_raw(0xFAFFFF, 24), RawState::kValid);
  EXPECT_EQ(wp::classify_raw(0xFB0000, 24), RawState::kReserved);
  EXPECT_EQ(wp::classify_raw(0xFE1234, 24), RawState::kError);
  EXPECT_EQ(wp::classify_raw(0xFFFFFF, 24), RawState::kNotAvailable);
  for (std::uint8_t bits : {std::uint8_t{2}, std::uint8_t{3}, std::uint8_t{8}, std::uint8_t{10}, std::uint8_t{16},
                            std::uint8_t{24}}) {
    EXPECT_EQ(wp::classify_raw(wp::not_available_raw(bits), bits), RawState::kNotAvailable) << int(bits);
    EXPECT_EQ(wp::classify_raw(wp::error_raw(bits), bits), RawState::kError) << int(bits);
    EXPECT_EQ(wp::classify_raw(wp::max_valid_raw(bits), bits), RawState::kValid) << int(bits);
  }
}

// ---------------------------------------------------------------------------------------------
// The codec

TEST(Codec, BitFieldsAreLittleEndian) {
  std::uint8_t d[64];
  std::memset(d, 0xFF, sizeof d);
  wp::insert_raw(d, 8, 16, 0x1234);
  EXPECT_EQ(d[0], 0xFF);
  EXPECT_EQ(d[1], 0x34);
  EXPECT_EQ(d[2], 0x12);
  EXPECT_EQ(d[3], 0xFF);
  EXPECT_EQ(wp::extract_raw(d, 8, 16), 0x1234u);
  wp::insert_raw(d, 4, 16, 0xABCD);  // unaligned, across three bytes
  EXPECT_EQ(wp::extract_raw(d, 4, 16), 0xABCDu);
  EXPECT_EQ(d[0] & 0x0F, 0x0F) << "bits below the field are untouched";
  wp::insert_raw(d, 62, 2, 0x1);
  EXPECT_EQ(d[7], 0x7F);
  EXPECT_EQ(wp::extract_raw(d, 62, 2), 1u);
  wp::insert_raw(d, 0, 32, 0xDEADBEEFu);
  EXPECT_EQ(wp::extract_raw(d, 0, 32), 0xDEADBEEFu);
  EXPECT_EQ(d[0], 0xEF);
  EXPECT_EQ(d[3], 0xDE);
}

TEST(Codec, KnownJ1939Frames) {
  std::uint8_t d[64];
  {
    const wp::MessageDef& m = message("CCVS");
    const double v[] = {80.0};
    wp::encode_message(m, v, nullptr, d);
    const std::uint8_t want[8] = {0xFF, 0x00, 0x50, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};  // 80 * 256 = 0x5000
    EXPECT_EQ(std::memcmp(d, want, 8), 0);
  }
  {
    const wp::MessageDef& m = message("VDC2");
    const double v[] = {0.0, 0.0, 0.0, 0.0};
    wp::encode_message(m, v, nullptr, d);
    // 15.687 * 2048 = 32126.98 -> 32127 = 0x7D7F at bytes 5-6; byte 2 (SPN 1811/1812) unused.
    EXPECT_EQ(d[2], 0xFF);
    EXPECT_EQ(d[5], 0x7F);
    EXPECT_EQ(d[6], 0x7D);
    EXPECT_EQ(d[7], 125);  // 12.5 / 0.1
  }
  {
    const wp::MessageDef& m = message("VW");
    const double v[] = {0x1F, 10000.0, 0.0, 0.0};
    const bool available[] = {true, true, false, false};
    wp::encode_message(m, v, available, d);
    const std::uint8_t want[8] = {0x1F, 0x20, 0x4E, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};  // 20000 = 0x4E20
    EXPECT_EQ(std::memcmp(d, want, 8), 0);
  }
}

template <typename S>
void check_every_valid_raw_round_trips() {
  std::uint8_t d[64];
  for (const wp::MessageDef& m : wp::kMessages) {
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      const wp::SignalDef& s = m.signals[k];
      const double lo = std::max(0.0, raw_of(s, s.min));
      const double hi = std::min(static_cast<double>(wp::max_valid_raw(s.bits)), raw_of(s, s.max));
      int failures = 0;
      for (auto raw = static_cast<std::uint32_t>(lo); raw <= static_cast<std::uint32_t>(hi) && failures < 3; ++raw) {
        std::memset(d, 0xFF, sizeof d);
        wp::insert_raw(d, s.start_bit, s.bits, raw);
        const wp::Decoded<S> got = wp::decode_signal<S>(s, d);
        if (got.status != wp::SignalStatus::kValid) {
          ADD_FAILURE() << where(m, s) << ": raw " << raw << " inside the range does not decode as valid";
          ++failures;
          continue;
        }
        const std::uint32_t back = wp::encode_signal<S>(s, got.value);
        if (back != raw) {
          ADD_FAILURE() << where(m, s) << ": raw " << raw << " decodes to " << got.value << ", which encodes to "
                        << back;
          ++failures;
        }
      }
    }
  }
}

TEST(Codec, EveryValidRawValueRoundTripsInDouble) { check_every_valid_raw_round_trips<double>(); }
TEST(Codec, EveryValidRawValueRoundTripsInFloat) { check_every_valid_raw_round_trips<float>(); }

TEST(Codec, PhysicalValuesRoundTripWithinHalfAStep) {
  std::uint8_t d[64];
  for (const wp::MessageDef& m : wp::kMessages) {
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      const wp::SignalDef& s = m.signals[k];
      std::vector<double> values = {s.min, s.max, s.min - 0.49 * s.scale, s.max + 0.49 * s.scale};
      for (int i = 0; i <= 1000; ++i) values.push_back(s.min + (s.max - s.min) * i / 1000.0);
      for (double v : values) {
        std::memset(d, 0xFF, sizeof d);
        wp::insert_raw(d, s.start_bit, s.bits, wp::encode_signal(s, v));
        const wp::Decoded<double> got = wp::decode_signal<double>(s, d);
        const bool ok = got.status == wp::SignalStatus::kValid && std::fabs(got.value - v) <= half_step(s);
        if (!ok) {
          ADD_FAILURE() << where(m, s) << ": " << v << " encodes to raw " << wp::encode_signal(s, v)
                        << ", which decodes to " << got.value << " (status " << int(got.status)
                        << "), not within half a step (" << 0.5 * s.scale << ")";
          break;  // one report per signal
        }
        const wp::Decoded<float> got_f = wp::decode_signal<float>(s, d);
        EXPECT_EQ(got_f.status, wp::SignalStatus::kValid) << where(m, s);
        // float: raw * scale + offset rounds to float precision of the larger of the terms.
        const double float_slack = 1e-6 * (std::fabs(s.offset) + std::fabs(v) + s.scale);
        EXPECT_NEAR(static_cast<double>(got_f.value), v, half_step(s) + float_slack) << where(m, s);
      }
    }
  }
}

TEST(Codec, NonFiniteAndOutOfRangeValuesEncodeAsTheErrorCode) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::uint8_t d[64];
  for (const wp::MessageDef& m : wp::kMessages) {
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      const wp::SignalDef& s = m.signals[k];
      SCOPED_TRACE(where(m, s));
      if (!has_codes(s)) continue;
      const std::uint32_t err = wp::error_raw(s.bits);
      EXPECT_EQ(wp::encode_signal(s, nan), err);
      EXPECT_EQ(wp::encode_signal(s, inf), err);
      EXPECT_EQ(wp::encode_signal(s, -inf), err);
      EXPECT_EQ(wp::encode_signal(s, std::numeric_limits<float>::quiet_NaN()), err);
      EXPECT_EQ(wp::encode_signal(s, s.max + 0.51 * s.scale), err);
      EXPECT_EQ(wp::encode_signal(s, s.min - 0.51 * s.scale), err);
      EXPECT_EQ(wp::encode_signal(s, s.max + 1e6 * s.scale), err);
      EXPECT_NE(wp::encode_signal(s, s.max + 0.49 * s.scale), err) << "half a step of slack";
      std::memset(d, 0xFF, sizeof d);
      wp::insert_raw(d, s.start_bit, s.bits, err);
      const wp::Decoded<double> got = wp::decode_signal<double>(s, d);
      EXPECT_EQ(got.status, wp::SignalStatus::kError);
      EXPECT_EQ(got.value, 0.0);
    }
  }
}

TEST(Codec, NotAvailableEncodesAndDecodesAsNotAvailable) {
  std::uint8_t d[64];
  for (const wp::MessageDef& m : wp::kMessages) {
    std::vector<double> values(m.signal_count);
    bool available[64];
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      values[k] = m.signals[k].min;
      available[k] = k % 2 == 1;  // every other signal not available
    }
    wp::encode_message(m, values.data(), available, d);
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      const wp::SignalDef& s = m.signals[k];
      SCOPED_TRACE(where(m, s));
      if (!has_codes(s)) continue;
      const wp::Decoded<double> got = wp::decode_signal<double>(s, d);
      if (available[k]) {
        EXPECT_EQ(got.status, wp::SignalStatus::kValid);
      } else {
        EXPECT_EQ(wp::extract_raw(d, s.start_bit, s.bits), wp::not_available_raw(s.bits));
        EXPECT_EQ(got.status, wp::SignalStatus::kNotAvailable);
        EXPECT_EQ(got.value, 0.0);
      }
    }
    // A frame of all ones (what J1939 senders put in unused bytes) is all not available.
    std::memset(d, 0xFF, sizeof d);
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      if (!has_codes(m.signals[k])) continue;
      EXPECT_EQ(wp::decode_signal<float>(m.signals[k], d).status, wp::SignalStatus::kNotAvailable)
          << where(m, m.signals[k]);
    }
  }
}

TEST(Codec, ReservedAndOutOfRangeRawValuesDecodeAsOutOfRange) {
  std::uint8_t d[64];
  std::memset(d, 0xFF, sizeof d);
  const wp::SignalDef& speed = message("CCVS").signals[0];
  wp::insert_raw(d, speed.start_bit, speed.bits, 0xFB00);
  EXPECT_EQ(wp::decode_signal<double>(speed, d).status, wp::SignalStatus::kOutOfRange);
  const wp::SignalDef* ltr = signal(message("WL_LTR"), "LtrAxle1");
  ASSERT_NE(ltr, nullptr);
  wp::insert_raw(d, ltr->start_bit, ltr->bits, 0);  // -3.2, outside -1 .. 1
  EXPECT_EQ(wp::decode_signal<double>(*ltr, d).status, wp::SignalStatus::kOutOfRange);
  wp::insert_raw(d, ltr->start_bit, ltr->bits, 32000);  // 0.0
  const wp::Decoded<double> zero = wp::decode_signal<double>(*ltr, d);
  EXPECT_EQ(zero.status, wp::SignalStatus::kValid);
  EXPECT_NEAR(zero.value, 0.0, 1e-12);
}

TEST(Codec, EncodeMessageSetsUnusedBitsAndKeepsSignalsApart) {
  std::uint8_t d[64];
  for (const wp::MessageDef& m : wp::kMessages) {
    std::vector<double> values(m.signal_count);
    PayloadBits used;
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      const wp::SignalDef& s = m.signals[k];
      values[k] = s.min + (s.max - s.min) * (0.1 + 0.8 * k / m.signal_count);
      used |= field_mask(s);
    }
    std::memset(d, 0x00, sizeof d);
    wp::encode_message(m, values.data(), nullptr, d);
    // Every bit of the encoded length (8 bytes, or the FD DLC) outside the signals is 1, and
    // nothing past it is written.
    const int length = m.dlc < 8 ? 8 : m.dlc;
    for (int b = 0; b < 8 * 64; ++b) {
      const bool bit = ((d[b / 8] >> (b % 8)) & 1) != 0;
      if (b >= 8 * length) {
        EXPECT_EQ(d[b / 8], 0) << m.name << ": byte " << b / 8 << " past the frame written";
        b += 7;
      } else if (!used.test(static_cast<std::size_t>(b))) {
        EXPECT_TRUE(bit) << m.name << ": unused bit " << b << " must be 1";
      }
    }
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      const wp::SignalDef& s = m.signals[k];
      EXPECT_EQ(wp::extract_raw(d, s.start_bit, s.bits), wp::encode_signal(s, values[k])) << where(m, s);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Typed views (messages.hpp)

namespace {

template <typename F, std::size_t... I>
void for_each_message(F&& f, std::index_sequence<I...>) {
  (f(std::integral_constant<wp::MessageId, static_cast<wp::MessageId>(I)>{}), ...);
}
/// Calls f(std::integral_constant<MessageId, id>) for every message of the table.
template <typename F>
void for_each_message(F&& f) {
  for_each_message(f, std::make_index_sequence<wp::kMessageCount>{});
}

/// A value inside signal k's range, different for each signal, off the raw grid.
double inside_value(const wp::SignalDef& s, int k) {
  const double f = 0.13 + 0.07 * (k % 11);  // 19-field FD views: keep f inside 0.13 .. 0.83
  return s.min + f * (s.max - s.min) + 0.3 * s.scale;
}

template <typename S>
void check_every_view_round_trips() {
  for_each_message([](auto id_constant) {
    constexpr wp::MessageId id = decltype(id_constant)::value;
    using View = typename wp::ViewOf<id, S>::type;
    const wp::MessageDef& m = wp::kMessages[id];
    SCOPED_TRACE(m.name);
    View in;
    for (int k = 0; k < wp::field_count<View>(); ++k) in.*View::kFields[k] = static_cast<S>(inside_value(m.signals[k], k));
    std::uint8_t data[64];
    wp::encode_view(in, data);
    View out;
    const wp::FieldMask valid = wp::decode_view(data, out);
    EXPECT_EQ(valid, wp::every_field<View>());
    EXPECT_TRUE(wp::all_valid(out, valid));
    for (int k = 0; k < wp::field_count<View>(); ++k) {
      const wp::SignalDef& sig = m.signals[k];
      SCOPED_TRACE(sig.name);
      // The table's quantisation: the nearest point of the signal's grid.
      const double quantised = sig.offset + raw_of(sig, static_cast<double>(in.*View::kFields[k])) * sig.scale;
      const double tolerance = std::is_same<S, float>::value ? 1e-6 * std::max(1.0, std::fabs(quantised)) : 1e-9;
      EXPECT_NEAR(static_cast<double>(out.*View::kFields[k]), quantised, tolerance);
      // Field k is signal k: the same bits decode through the table to the same value.
      EXPECT_EQ(out.*View::kFields[k], wp::decode_signal<S>(sig, data).value);
    }
  });
}

}  // namespace

TEST(MessageViews, EveryMessageHasAViewWithOneFieldPerSignal) {
  for_each_message([](auto id_constant) {
    constexpr wp::MessageId id = decltype(id_constant)::value;
    using View = typename wp::ViewOf<id, double>::type;
    static_assert(View::kId == id, "ViewOf maps a message to another message's view");
    EXPECT_EQ(wp::field_count<View>(), wp::kMessages[id].signal_count)
        << wp::kMessages[id].name << ": the view's fields and the table's signals differ in number";
    using FloatView = typename wp::ViewOf<id, float>::type;
    EXPECT_EQ(wp::field_count<FloatView>(), wp::kMessages[id].signal_count);
  });
}

TEST(MessageViews, EveryViewRoundTripsToTheTablesQuantisationInDouble) { check_every_view_round_trips<double>(); }
TEST(MessageViews, EveryViewRoundTripsToTheTablesQuantisationInFloat) { check_every_view_round_trips<float>(); }

TEST(MessageViews, NamedFieldsLandInTheirNamedSignals) {
  // A field set alone (the others not available) is found in the signal of its name.
  const auto expect_in = [](const auto& view, auto field, const char* signal_name, double value) {
    using View = std::decay_t<decltype(view)>;
    View v;
    v.*field = value;
    std::uint8_t data[64];
    wp::encode_view(v, data, wp::field_bit(field));
    const wp::MessageDef& m = wp::kMessages[View::kId];
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      const auto d = wp::decode_signal<double>(m.signals[k], data);
      if (std::strcmp(m.signals[k].name, signal_name) == 0) {
        EXPECT_EQ(d.status, wp::SignalStatus::kValid) << m.name << "." << signal_name;
        EXPECT_NEAR(d.value, value, half_step(m.signals[k])) << m.name << "." << signal_name;
      } else {
        EXPECT_EQ(d.status, wp::SignalStatus::kNotAvailable) << m.name << "." << m.signals[k].name;
      }
    }
  };
  expect_in(wp::SuspensionA<double>{}, &wp::SuspensionA<double>::q3_m, "Q3_RearLeftDeflection", 0.012);
  expect_in(wp::SuspensionB<double>{}, &wp::SuspensionB<double>::heave_m, "Z_TractorHeave", -0.021);
  expect_in(wp::SuspensionB<double>{}, &wp::SuspensionB<double>::roll_rad, "Theta_TractorRoll", 0.031);
  expect_in(wp::Ccvs<double>{}, &wp::Ccvs<double>::speed_kmh, "WheelBasedVehicleSpeed", 80.0);
  expect_in(wp::Vdc2<double>{}, &wp::Vdc2<double>::lateral_accel_mps2, "LateralAcceleration", 2.5);
  expect_in(wp::RoadPreview<double>{}, &wp::RoadPreview<double>::sample_counter, "SampleCounter", 17.0);
  expect_in(wp::RoadWheelB<double>{}, &wp::RoadWheelB<double>::u6_m, "U6_RoadTrailerRight", 0.004);
  expect_in(wp::LoadsA<double>{}, &wp::LoadsA<double>::f2_N, "F2_FrontRightLoad", 31000.0);
  expect_in(wp::LoadsB<double>{}, &wp::LoadsB<double>::answered_sample, "AnsweredSample", wp::kSampleCounterModulo - 1.0);
  expect_in(wp::LoadsB<double>{}, &wp::LoadsB<double>::vehicle_ltr, "LtrVehicle", -0.25);
  expect_in(wp::Ltr<double>{}, &wp::Ltr<double>::axle3_ltr, "LtrAxle3", 0.5);
  expect_in(wp::RatesB<double>{}, &wp::RatesB<double>::roll_radps, "Thetad_TractorRollRate", -0.2);
  expect_in(wp::StateB<double>{}, &wp::StateB<double>::heave_m, "Ze_TractorHeave", 0.01);
  expect_in(wp::VehicleWeight<double>{}, &wp::VehicleWeight<double>::axle_weight_kg, "AxleWeight", 7000.0);
  expect_in(wp::Status<double>{}, &wp::Status<double>::observer_converged, "ObserverConverged", 1.0);
  expect_in(wp::Status<double>{}, &wp::Status<double>::deflection_plausible, "DeflectionPlausible", 1.0);
  expect_in(wp::Status<double>{}, &wp::Status<double>::observer_restarts, "ObserverRestarts", 250.0);
  expect_in(wp::LoadSigma<double>{}, &wp::LoadSigma<double>::f1_sigma_N, "F1_FrontLeftLoadSigma", 1200.0);
  expect_in(wp::LoadSigma<double>{}, &wp::LoadSigma<double>::f4_sigma_N, "F4_RearRightLoadSigma", 2350.0);
  expect_in(wp::LoadSigma<double>{}, &wp::LoadSigma<double>::f6_sigma_N, "F6_TrailerRightLoadSigma", 50950.0);
  expect_in(wp::LoadSigma<double>{}, &wp::LoadSigma<double>::model_consistent, "ModelConsistent", 0.0);
  expect_in(wp::VehicleWeight<double>{}, &wp::VehicleWeight<double>::trailer_weight_kg, "TrailerWeight", 35000.0);
  expect_in(wp::VehicleWeight<double>{}, &wp::VehicleWeight<double>::cargo_weight_kg, "CargoWeight", 12000.0);
  expect_in(wp::CombinationWeight<double>{}, &wp::CombinationWeight<double>::gross_combination_kg, "GrossCombinationWeight", 40000.0);
  expect_in(wp::CombinationWeight<double>{}, &wp::CombinationWeight<double>::powered_vehicle_kg, "PoweredVehicleWeight", 18000.0);
  expect_in(wp::StatusB<double>{}, &wp::StatusB<double>::calibration_status, "CalibrationStatus", 4.0);
  expect_in(wp::StatusB<double>{}, &wp::StatusB<double>::payload_state, "PayloadState", 1.0);
  expect_in(wp::StatusB<double>{}, &wp::StatusB<double>::payload_valid, "PayloadValid", 1.0);
  expect_in(wp::Request<double>{}, &wp::Request<double>::requested_pgn, "RequestedPgn", 65258.0);
  expect_in(wp::Acknowledgment<double>{}, &wp::Acknowledgment<double>::acknowledged_pgn, "AcknowledgedPgn", 65259.0);
  // The CAN FD frames (issue 16).
  expect_in(wp::SensorFd<double>{}, &wp::SensorFd<double>::steer_left_m, "SteerLeftRideHeight", 0.0123);
  expect_in(wp::SensorFd<double>{}, &wp::SensorFd<double>::trailer3_right_m, "Trailer3RightRideHeight", -0.0456);
  expect_in(wp::SensorFd<double>{}, &wp::SensorFd<double>::roll_rate_degps, "TractorRollRate", -12.5);
  expect_in(wp::SensorFd<double>{}, &wp::SensorFd<double>::pitch_rate_degps, "TractorPitchRate", 3.25);
  expect_in(wp::SensorFd<double>{}, &wp::SensorFd<double>::vertical_mps2, "TractorVerticalAccel", 9.81);
  expect_in(wp::SensorFd<double>{}, &wp::SensorFd<double>::longitudinal_mps2, "TractorLongitudinalAccel", -4.2);
  expect_in(wp::SensorFd<double>{}, &wp::SensorFd<double>::road_right_m, "RoadRightAhead", 0.021);
  expect_in(wp::SensorFd<double>{}, &wp::SensorFd<double>::sample_counter, "SampleCounter", 199.0);
  expect_in(wp::OutputFd<double>{}, &wp::OutputFd<double>::f6_N, "F6_TrailerRightLoad", 41000.0);
  expect_in(wp::OutputFd<double>{}, &wp::OutputFd<double>::axle2_ltr, "LtrAxle2", -0.4);
  expect_in(wp::OutputFd<double>{}, &wp::OutputFd<double>::f3_sigma_N, "F3_RearLeftLoadSigma", 900.0);
  expect_in(wp::OutputFd<double>{}, &wp::OutputFd<double>::loads_valid, "LoadsValid", 1.0);
  expect_in(wp::OutputFd<double>{}, &wp::OutputFd<double>::answered_sample, "AnsweredSample", 42.0);
}

TEST(MessageViews, WeightAndRequestFramesHaveTheirJ1939Bytes) {
  // CVW (J1939-71 as public tables give it): 40,000 kg gross in bytes 2-3 at 10 kg/bit, little-endian.
  std::uint8_t data[8];
  wp::encode_view(wp::CombinationWeight<double>{18000.0, 40000.0}, data);
  EXPECT_EQ(data[0] | (data[1] << 8), 1800);
  EXPECT_EQ(data[2] | (data[3] << 8), 4000);
  for (int b = 4; b < 8; ++b) EXPECT_EQ(data[b], 0xFF) << "unused byte " << b;
  // RQST for VW (65258 = 0x00FEEA): bytes EA FE 00.
  wp::encode_view(wp::Request<double>{65258.0}, data);
  EXPECT_EQ(data[0], 0xEA);
  EXPECT_EQ(data[1], 0xFE);
  EXPECT_EQ(data[2], 0x00);
  // A NACK for PGN 0x00FF99 from requester 0xF9: 01 FF FF FF F9 99 FF 00 (J1939-21 layout).
  wp::encode_view(wp::Acknowledgment<double>{1.0, 0.0, 249.0, 65433.0}, data,
                  static_cast<wp::FieldMask>(~wp::field_bit(&wp::Acknowledgment<double>::group_function)));
  const std::uint8_t nack[8] = {0x01, 0xFF, 0xFF, 0xFF, 0xF9, 0x99, 0xFF, 0x00};
  for (int b = 0; b < 8; ++b) EXPECT_EQ(data[b], nack[b]) << "byte " << b;
  // WL_STATUS_B: CalibrationStatus 2 (corrupt), PayloadState 1 (learning), PayloadValid 0 in byte 0.
  wp::encode_view(wp::StatusB<double>{2.0, 1.0, 0.0}, data);
  EXPECT_EQ(data[0], 0x02 | 0x08 | (1 << 4) | (0 << 6)) << "bit 3 reserved (1)";
}

TEST(MessageViews, DecodeReportsWhichFieldsAreValid) {
  wp::RoadPreview<float> in{0.01f, -0.02f, 3.0f};
  std::uint8_t data[8];
  constexpr wp::FieldMask counter = wp::field_bit(&wp::RoadPreview<float>::sample_counter);
  wp::encode_view(in, data, static_cast<wp::FieldMask>(wp::every_field<wp::RoadPreview<float>>() & ~counter));
  wp::RoadPreview<float> out{1.0f, 1.0f, 1.0f};
  const wp::FieldMask valid = wp::decode_view(data, out);
  EXPECT_EQ(valid & counter, 0) << "a field sent as not available decodes as not valid";
  EXPECT_FALSE(wp::all_valid(out, valid));
  EXPECT_TRUE(wp::all_valid(out, valid, static_cast<wp::FieldMask>(~counter)));
  EXPECT_EQ(out.sample_counter, 0.0f) << "a field not valid is left 0, not its old value";
  EXPECT_NEAR(out.left_m, 0.01f, 1e-5f);
  // Only the wanted fields are decoded.
  wp::RoadPreview<float> only_left;
  EXPECT_EQ(wp::decode_view(data, only_left, wp::field_bit(&wp::RoadPreview<float>::left_m)),
            wp::field_bit(&wp::RoadPreview<float>::left_m));
  EXPECT_EQ(only_left.right_m, 0.0f);
  // A non-finite value goes out as the error code, not as a number.
  wp::Ccvs<double> speed{std::numeric_limits<double>::quiet_NaN()};
  wp::encode_view(speed, data);
  EXPECT_EQ(wp::decode_signal<double>(wp::kCcvsSignals[0], data).status, wp::SignalStatus::kError);
}

TEST(MessageViews, AxleLocationNamesTheAxle) {
  for (int j = 0; j < 6; ++j) {
    EXPECT_EQ(wp::axle_index_of(wp::axle_location_of(j)), j);
    EXPECT_EQ(wp::axle_location_of(j) & 0xF, 0xF) << "low nibble 0xF: the whole axle (SPN 928)";
  }
  EXPECT_EQ(wp::axle_location_of(0), 0x1F);
  EXPECT_EQ(wp::axle_location_of(5), 0x6F) << "the sixth real axle (the last semitrailer axle)";
}

TEST(Protocol, CountModuloStaysBelowTheReservedCodes) {
  EXPECT_EQ(wp::count_modulo(16), 64256u);
  EXPECT_EQ(wp::count_modulo(8), 251u);
  EXPECT_EQ(wp::classify_raw(wp::count_modulo(16) - 1, 16), wp::RawState::kValid);
  EXPECT_NE(wp::classify_raw(wp::count_modulo(16), 16), wp::RawState::kValid);
  EXPECT_NE(wp::classify_raw(wp::count_modulo(8), 8), wp::RawState::kValid);
  // The sample counter's last value is the top of its signal's range.
  EXPECT_EQ(signal(message("WL_ROAD_PREVIEW"), "SampleCounter")->max, wp::kSampleCounterModulo - 1);
  EXPECT_EQ(signal(message("WL_LOADS_B"), "AnsweredSample")->max, wp::kSampleCounterModulo - 1);
}

// ---------------------------------------------------------------------------------------------
// CAN FD frames and the 9..15-bit codes (issue 16)

TEST(J1939, OddWidthsHaveTheTenBitPattern) {
  // GIVEN the widths of WL_SENSOR_FD's fields WHEN classified THEN all ones is not available,
  // all ones - 1 the error code, all ones - 2 reserved and everything below valid, as for 10 bits.
  for (int width : {9, 10, 12, 13, 14, 15}) {
    SCOPED_TRACE(width);
    const auto bits = static_cast<std::uint8_t>(width);
    const std::uint32_t ones = (1u << bits) - 1u;
    EXPECT_EQ(wp::classify_raw(ones, bits), wp::RawState::kNotAvailable);
    EXPECT_EQ(wp::classify_raw(ones - 1u, bits), wp::RawState::kError);
    EXPECT_EQ(wp::classify_raw(ones - 2u, bits), wp::RawState::kReserved);
    EXPECT_EQ(wp::classify_raw(ones - 3u, bits), wp::RawState::kValid);
    EXPECT_EQ(wp::classify_raw(0, bits), wp::RawState::kValid);
    EXPECT_EQ(wp::max_valid_raw(bits), ones - 3u);
    EXPECT_EQ(wp::error_raw(bits), ones - 1u);
    EXPECT_EQ(wp::not_available_raw(bits), ones);
  }
  EXPECT_EQ(wp::max_valid_raw(10), 0x3FCu);  // the 10-bit codes did not move
  EXPECT_EQ(wp::error_raw(10), 0x3FEu);
}

TEST(Codec, FieldsAnywhereInA64BytePayload) {
  // GIVEN a 64-byte FD payload WHEN fields are written at unaligned offsets up to its last bit
  // THEN each reads back and no other bit changed.
  std::uint8_t d[64];
  std::memset(d, 0xA5, sizeof d);
  wp::insert_raw(d, 241, 8, 0x3C);
  EXPECT_EQ(wp::extract_raw(d, 241, 8), 0x3Cu);
  wp::insert_raw(d, 197, 12, 0xABC);
  EXPECT_EQ(wp::extract_raw(d, 197, 12), 0xABCu);
  wp::insert_raw(d, 480, 32, 0xDEADBEEFu);  // the last 4 bytes
  EXPECT_EQ(wp::extract_raw(d, 480, 32), 0xDEADBEEFu);
  EXPECT_EQ(d[60], 0xEF);
  EXPECT_EQ(d[63], 0xDE);
  wp::insert_raw(d, 509, 3, 0x5);  // the top 3 bits of byte 63
  EXPECT_EQ(d[63], static_cast<std::uint8_t>((0xDE & 0x1F) | (0x5 << 5)));
  EXPECT_EQ(wp::extract_raw(d, 480, 29), 0xDEADBEEFu & 0x1FFFFFFFu);
  EXPECT_EQ(d[59], 0xA5) << "the byte before the field is untouched";
  EXPECT_EQ(d[29], 0xA5);
}

TEST(ProtocolTable, FdFramesAreLaidOutAsSpecified) {
  // GIVEN WL_SENSOR_FD WHEN its layout is read THEN the 12 ride heights fill bits 0..155 at 13
  // bits in the RH A/B/C order, at 0.05 mm (finer than the sensors' 0.1 mm), the rates carry
  // ARI's 1/128 deg/s, the specific forces ACCS's 0.01 m/s^2, +g at rest sits inside the
  // vertical range, and the counter is the road frames' one.
  const wp::MessageDef& s = message("WL_SENSOR_FD");
  EXPECT_EQ(s.pgn, 0xFF19u);
  EXPECT_EQ(s.priority, 3);
  EXPECT_EQ(s.default_source, wp::kSaSuspensionSensors);
  EXPECT_EQ(s.direction, wp::Direction::kToEcu);
  EXPECT_TRUE(s.fd);
  ASSERT_EQ(s.signal_count, 19);
  const char* heights[] = {"SteerLeftRideHeight",    "SteerRightRideHeight",    "Drive1LeftRideHeight",
                           "Drive1RightRideHeight",  "Drive2LeftRideHeight",    "Drive2RightRideHeight",
                           "Trailer1LeftRideHeight", "Trailer1RightRideHeight", "Trailer2LeftRideHeight",
                           "Trailer2RightRideHeight", "Trailer3LeftRideHeight", "Trailer3RightRideHeight"};
  for (int k = 0; k < 12; ++k) {
    EXPECT_STREQ(s.signals[k].name, heights[k]);
    EXPECT_EQ(s.signals[k].start_bit, 13 * k);
    EXPECT_EQ(s.signals[k].bits, 13);
    EXPECT_LE(s.signals[k].scale, 1e-4) << "no coarser than the ride-height sensors' 0.1 mm";
    EXPECT_LE(s.signals[k].min, -0.2);
    EXPECT_GE(s.signals[k].max, 0.2);
  }
  for (const char* rate : {"TractorRollRate", "TractorPitchRate"}) {
    const wp::SignalDef* r = signal(s, rate);
    ASSERT_NE(r, nullptr) << rate;
    EXPECT_EQ(r->scale, 1.0 / 128.0);
    EXPECT_LE(r->min, -63.0);
    EXPECT_GE(r->max, 63.0);
  }
  const wp::SignalDef* vertical = signal(s, "TractorVerticalAccel");
  ASSERT_NE(vertical, nullptr);
  EXPECT_EQ(vertical->scale, 0.01);
  EXPECT_LT(vertical->min, -2.0 * 9.81);
  EXPECT_GT(vertical->max, 4.0 * 9.81);
  const wp::SignalDef* longitudinal = signal(s, "TractorLongitudinalAccel");
  ASSERT_NE(longitudinal, nullptr);
  EXPECT_EQ(longitudinal->scale, 0.01);
  EXPECT_LE(longitudinal->min, -20.0);
  EXPECT_GE(longitudinal->max, 20.0);
  const wp::MessageDef& preview = message("WL_ROAD_PREVIEW");
  for (int k = 0; k < 3; ++k) {
    const wp::SignalDef* fd = signal(s, preview.signals[k].name);
    ASSERT_NE(fd, nullptr) << preview.signals[k].name;
    EXPECT_EQ(fd->bits, preview.signals[k].bits);
    EXPECT_EQ(fd->scale, preview.signals[k].scale);
    EXPECT_EQ(fd->offset, preview.signals[k].offset);
    EXPECT_EQ(fd->max, preview.signals[k].max);
  }
  // GIVEN WL_OUTPUT_FD THEN every signal has the encoding of its namesake in the classic frames.
  const wp::MessageDef& o = message("WL_OUTPUT_FD");
  EXPECT_EQ(o.pgn, 0xFF29u);
  EXPECT_EQ(o.direction, wp::Direction::kFromEcu);
  EXPECT_EQ(o.default_source, wp::kSaWheelload);
  EXPECT_TRUE(o.fd);
  ASSERT_EQ(o.signal_count, 19);
  const char* classic[] = {"WL_LOADS_A", "WL_LOADS_B", "WL_LTR", "WL_LOAD_SIGMA", "WL_STATUS"};
  for (std::uint8_t k = 0; k < o.signal_count; ++k) {
    const wp::SignalDef& fd = o.signals[k];
    const wp::SignalDef* twin = nullptr;
    for (const char* name : classic) {
      if (twin == nullptr) twin = signal(message(name), fd.name);
    }
    if (twin == nullptr && std::strcmp(fd.name, "LtrVehicle") == 0) twin = signal(message("WL_LOADS_B"), "LtrVehicle");
    ASSERT_NE(twin, nullptr) << fd.name << " has no namesake in the classic output frames";
    EXPECT_EQ(fd.bits, twin->bits) << fd.name;
    EXPECT_EQ(fd.scale, twin->scale) << fd.name;
    EXPECT_EQ(fd.offset, twin->offset) << fd.name;
    EXPECT_EQ(fd.min, twin->min) << fd.name;
    EXPECT_EQ(fd.max, twin->max) << fd.name;
  }
  // The FD messages come after every older one (issue 17 put WL_ROLLOVER after WL_STATUS_B and
  // the five J1939-73 / J1939-21 messages after ACKM; the ids are compile-time indices, nothing
  // stores them).
  EXPECT_EQ(static_cast<int>(wp::kMsgRollover), 26);
  EXPECT_EQ(static_cast<int>(wp::kMsgAcknowledgment), 28);
  EXPECT_EQ(static_cast<int>(wp::kMsgSensorFd), 34);
  EXPECT_EQ(static_cast<int>(wp::kMsgOutputFd), 35);
}

TEST(Codec, FdFrameRoundTripsAndNotAvailableFields) {
  // GIVEN a whole sample in WL_SENSOR_FD with the vertical force not available WHEN encoded and
  // decoded THEN each field comes back to its resolution, the missing one is not available,
  // and the reserved bits 249..255 and bytes 32.. are untouched ones / unwritten.
  wp::SensorFd<double> in;
  for (int k = 0; k < 12; ++k) in.*wp::SensorFd<double>::kRideHeights[k] = -0.1 + 0.017 * k;
  in.roll_rate_degps = 5.5;
  in.pitch_rate_degps = -1.25;
  in.vertical_mps2 = 9.81;
  in.longitudinal_mps2 = 1.5;
  in.road_left_m = 0.01;
  in.road_right_m = -0.02;
  in.sample_counter = 123;
  std::uint8_t d[64];
  std::memset(d, 0x00, sizeof d);
  const wp::FieldMask missing = wp::field_bit(&wp::SensorFd<double>::vertical_mps2);
  wp::encode_view(in, d, static_cast<wp::FieldMask>(wp::kAllFields & ~missing));
  EXPECT_EQ(d[31] >> 1, 0x7F) << "bits 249..255 reserved, ones";
  for (int b = 32; b < 64; ++b) EXPECT_EQ(d[b], 0) << "byte " << b << " is past the 32-byte frame";
  wp::SensorFd<double> out;
  const wp::FieldMask valid = wp::decode_view(d, out);
  EXPECT_EQ(valid, static_cast<wp::FieldMask>(wp::every_field<wp::SensorFd<double>>() & ~missing));
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(out.*wp::SensorFd<double>::kRideHeights[k], -0.1 + 0.017 * k, 2.5e-5) << k;
  EXPECT_NEAR(out.roll_rate_degps, 5.5, 1.0 / 256.0);
  EXPECT_NEAR(out.pitch_rate_degps, -1.25, 1.0 / 256.0);
  EXPECT_NEAR(out.longitudinal_mps2, 1.5, 0.005);
  EXPECT_EQ(out.vertical_mps2, 0.0);
  EXPECT_NEAR(out.road_left_m, 0.01, 5e-6);
  EXPECT_NEAR(out.road_right_m, -0.02, 5e-6);
  EXPECT_EQ(out.sample_counter, 123.0);
  EXPECT_EQ(wp::decode_signal<double>(*signal(message("WL_SENSOR_FD"), "TractorVerticalAccel"), d).status,
            wp::SignalStatus::kNotAvailable);
}

// ---------------------------------------------------------------------------------------------
// Bus profiles and bus load (issue 16)

TEST(BusProfiles, NamesRatesAndLookup) {
  // GIVEN the three profiles THEN their names, bit rates and FD flags are the contract's, the
  // default is j1939-500k, and find_bus_profile finds each by its exact name only.
  EXPECT_STREQ(wp::bus_profile(wp::kDefaultBusProfile).name, "j1939-500k");
  const wp::BusProfile& p500 = wp::bus_profile(wp::BusProfileId::kJ1939_500k);
  const wp::BusProfile& p250 = wp::bus_profile(wp::BusProfileId::kJ1939_250k);
  const wp::BusProfile& fd = wp::bus_profile(wp::BusProfileId::kJ1939Fd);
  EXPECT_EQ(p500.nominal_bitrate_bps, 500000u);
  EXPECT_EQ(p500.data_bitrate_bps, 500000u);
  EXPECT_FALSE(p500.fd);
  EXPECT_STREQ(p250.name, "j1939-250k");
  EXPECT_EQ(p250.nominal_bitrate_bps, 250000u);
  EXPECT_EQ(p250.data_bitrate_bps, 250000u);
  EXPECT_STREQ(fd.name, "j1939-fd");
  EXPECT_EQ(fd.nominal_bitrate_bps, 500000u);
  EXPECT_EQ(fd.data_bitrate_bps, 2000000u);
  EXPECT_TRUE(fd.fd);
  for (int i = 0; i < wp::kBusProfileCount; ++i) {
    const auto id = static_cast<wp::BusProfileId>(i);
    wp::BusProfileId found = wp::BusProfileId::kJ1939Fd;
    EXPECT_TRUE(wp::find_bus_profile(wp::bus_profile(id).name, found));
    EXPECT_EQ(found, id);
  }
  wp::BusProfileId untouched = wp::BusProfileId::kJ1939_250k;
  EXPECT_FALSE(wp::find_bus_profile("j1939-500", untouched));
  EXPECT_FALSE(wp::find_bus_profile("J1939-500K", untouched));
  EXPECT_FALSE(wp::find_bus_profile("", untouched));
  EXPECT_FALSE(wp::find_bus_profile(nullptr, untouched));
  EXPECT_EQ(untouched, wp::BusProfileId::kJ1939_250k);
  static_assert(wp::bus_profile(wp::BusProfileId::kJ1939Fd).period_ms[wp::kMsgSensorFd] == 1, "constexpr");
}

TEST(BusProfiles, PeriodsAreTheContractsTable) {
  // GIVEN each profile THEN a few rows of common16.md's table, the FD frames only in the FD
  // profile, the diagnostics on request only, and the classic frames the FD frames replace off there.
  const auto period = [](wp::BusProfileId p, wp::MessageId m) { return wp::bus_profile(p).period_ms[m]; };
  using P = wp::BusProfileId;
  EXPECT_EQ(period(P::kJ1939_500k, wp::kMsgLoadsA), 20);
  EXPECT_EQ(period(P::kJ1939_250k, wp::kMsgLoadsA), 50);
  EXPECT_EQ(period(P::kJ1939Fd, wp::kMsgLoadsA), 0);
  EXPECT_EQ(period(P::kJ1939_500k, wp::kMsgRideHeightC), 10);
  EXPECT_EQ(period(P::kJ1939_250k, wp::kMsgRideHeightC), 20);
  EXPECT_EQ(period(P::kJ1939_500k, wp::kMsgAccs), 20);
  EXPECT_EQ(period(P::kJ1939Fd, wp::kMsgSemitrailerImu), 10);
  EXPECT_EQ(period(P::kJ1939_500k, wp::kMsgLoadSigma), 100);
  EXPECT_EQ(period(P::kJ1939Fd, wp::kMsgOutputFd), 20);
  EXPECT_EQ(period(P::kJ1939Fd, wp::kMsgSensorFd), 1);
  for (int i = 0; i < wp::kBusProfileCount; ++i) {
    const auto p = static_cast<P>(i);
    SCOPED_TRACE(wp::bus_profile(p).name);
    for (wp::MessageId m : {wp::kMsgRatesA, wp::kMsgRatesB, wp::kMsgStateA, wp::kMsgStateB, wp::kMsgRequest,
                            wp::kMsgAcknowledgment, wp::kMsgSsi}) {
      EXPECT_EQ(period(p, m), 0) << wp::kMessages[m].name;
    }
    EXPECT_EQ(period(p, wp::kMsgVehicleWeight), 1000);
    EXPECT_EQ(period(p, wp::kMsgStatus), 100);
    EXPECT_EQ(period(p, wp::kMsgCcvs), 100);
    EXPECT_EQ(period(p, wp::kMsgVdc2), 10);
    const bool fd = wp::bus_profile(p).fd;
    EXPECT_EQ(period(p, wp::kMsgSensorFd) != 0, fd);
    EXPECT_EQ(period(p, wp::kMsgOutputFd) != 0, fd);
    // Every output period divides the SampleCounter's modulo, so outputs phase with the samples
    // (VW and CVW's 1 s excepted: they do not answer a sample).
    for (int m = 0; m < wp::kMessageCount; ++m) {
      const std::uint16_t ms = wp::bus_profile(p).period_ms[m];
      if (wp::kMessages[m].direction != wp::Direction::kFromEcu || ms == 0 || ms >= 1000) continue;
      EXPECT_EQ(wp::kSampleCounterModulo % ms, 0) << wp::kMessages[m].name << " every " << ms << " ms";
    }
  }
}

TEST(BusProfiles, TheTablesOutputPeriodIsTheDefaultProfiles) {
  // GIVEN every output THEN the table's period (the DBC's GenMsgCycleTime) is the default
  // profile's wherever that profile sends it periodically, and else the one profile's that does
  // (WL_OUTPUT_FD) or 0 for what no profile sends periodically (diagnostics, ACKM).
  for (int m = 0; m < wp::kMessageCount; ++m) {
    if (wp::kMessages[m].direction != wp::Direction::kFromEcu) continue;
    SCOPED_TRACE(wp::kMessages[m].name);
    const std::uint16_t def = wp::bus_profile(wp::kDefaultBusProfile).period_ms[m];
    if (def != 0) {
      EXPECT_EQ(wp::kMessages[m].period_ms, def);
      continue;
    }
    std::uint16_t other = 0;
    for (int p = 0; p < wp::kBusProfileCount; ++p) {
      const std::uint16_t ms = wp::bus_profile(static_cast<wp::BusProfileId>(p)).period_ms[m];
      if (ms != 0) other = ms;
    }
    EXPECT_EQ(wp::kMessages[m].period_ms, other);
  }
}

TEST(BusLoad, KnownFrameLengths) {
  // GIVEN the figures of the literature WHEN computed THEN a classic extended 8-byte frame is
  // 131 bits unstuffed and 160 in the worst case, a standard one 111 / 135 (Davis et al.), and
  // a 64-byte FD extended frame without dynamic stuffing 86 + 512 bits (Linux's
  // CANFD_FRAME_OVERHEAD_EFF_BITS), the CRC-21 frames 5 bits longer than the CRC-17 ones.
  EXPECT_EQ(wp::frame_bits(true, false, false, 8, false).total(), 131);
  EXPECT_EQ(wp::frame_bits(true, false, false, 8, true).total(), 160);
  EXPECT_EQ(wp::frame_bits(false, false, false, 8, false).total(), 111);
  EXPECT_EQ(wp::frame_bits(false, false, false, 8, true).total(), 135);
  EXPECT_EQ(wp::frame_bits(true, true, true, 64, false).total(), 86 + 512);
  EXPECT_EQ(wp::frame_bits(true, true, true, 20, false).total() - wp::frame_bits(true, true, true, 16, false).total(),
            32 + 5);
  // Classic frames never have data-rate bits; FD without BRS is all nominal, with the same bits.
  EXPECT_EQ(wp::frame_bits(true, false, false, 8, true).data_bits, 0);
  const wp::FrameBits brs = wp::frame_bits(true, true, true, 32, true);
  const wp::FrameBits no_brs = wp::frame_bits(true, true, false, 32, true);
  EXPECT_EQ(no_brs.data_bits, 0);
  EXPECT_EQ(no_brs.nominal_bits, brs.total());
  // A 13-byte FD payload is sent as 16, a 33-byte one as 48.
  EXPECT_EQ(wp::frame_bits(true, true, true, 13, true).total(), wp::frame_bits(true, true, true, 16, true).total());
  EXPECT_EQ(wp::fd_padded_length(33), 48);
  EXPECT_EQ(wp::fd_padded_length(65), 64);
}

TEST(BusLoad, EachProfileMeetsItsTarget) {
  // GIVEN the profiles' frame sets WHEN their bus load is computed with worst-case stuffing THEN
  // j1939-500k <= 30 %, j1939-250k <= 40 %, j1939-fd <= 40 % (issue 16's targets), and the
  // frames per second are what common16.md's table adds up to.
  const wp::ProfileLoad l500 = wp::profile_load(wp::bus_profile(wp::BusProfileId::kJ1939_500k));
  const wp::ProfileLoad l250 = wp::profile_load(wp::bus_profile(wp::BusProfileId::kJ1939_250k));
  const wp::ProfileLoad lfd = wp::profile_load(wp::bus_profile(wp::BusProfileId::kJ1939Fd));
  EXPECT_LE(l500.bus_share_pct, 30.0);
  EXPECT_LE(l250.bus_share_pct, 40.0);
  EXPECT_LE(lfd.bus_share_pct, 40.0);
  // 500k: VDC2, road preview, ARI 100 each, ACCS 50, three ride heights 300, trailer IMU 50,
  // CCVS 10, loads/LTR 150, sigma 10, VW 6, CVW 1, the two status frames 20, WL_ROLLOVER 20,
  // DM1 1 (issue 17: its single frame; a BAM of n DTCs adds 1 + (2 + 4 n) / 7 frames each second).
  EXPECT_NEAR(l500.frames_per_s, 918.0, 1e-9);
  // Every classic frame here is 8 bytes extended (160 bits worst case): 918 x 160 / 500 k.
  EXPECT_NEAR(l500.bus_share_pct, 100.0 * 918.0 * 160.0 / 500000.0, 1e-6);
  EXPECT_NEAR(l250.frames_per_s, 100 + 50 + 50 + 50 + 150 + 50 + 10 + 60 + 10 + 6 + 1 + 20 + 20 + 1, 1e-9);
  // WL_SENSOR_FD at 1 kHz is most of the FD bus: 57 nominal bits at 500 k and 358 data bits
  // at 2 M per frame, 29.3 %.
  double sensor_fd_pct = 0.0;
  for (int i = 0; i < lfd.message_count; ++i) {
    if (lfd.messages[i].id == wp::kMsgSensorFd) sensor_fd_pct = lfd.messages[i].bus_share_pct;
    EXPECT_FALSE(wp::is_bench_feed(lfd.messages[i].id)) << "the bench feed is not part of a profile";
  }
  EXPECT_NEAR(sensor_fd_pct, 100.0 * 1000.0 * (57.0 / 500e3 + 358.0 / 2e6), 1e-6);
  // The unstuffed share is below the worst case, and both add up over the messages.
  for (const wp::ProfileLoad* l : {&l500, &l250, &lfd}) {
    EXPECT_LT(l->bus_share_unstuffed_pct, l->bus_share_pct);
    double sum = 0.0;
    for (int i = 0; i < l->message_count; ++i) sum += l->messages[i].bus_share_pct;
    EXPECT_NEAR(sum, l->bus_share_pct, 1e-9);
  }
}

// ------------------------------------------------------------------ the codec's cheaper float path
// encode_signal/encode_message/decode_fields convert a signal's scaling once for a run of signals
// that scale alike, halve the scale in S, and round with floor_value/ceil_value instead of the
// library's floorf/ceilf (the M4F's tick: docs/targets.md). The frames must be the same bytes as
// the codec wrote before: the reference below is that codec, as it was.
namespace {
namespace before {
inline std::uint32_t extract_raw(const std::uint8_t* data, std::uint16_t start_bit, std::uint8_t bits) {
  const int first = start_bit / 8, last = (start_bit + bits - 1) / 8;
  std::uint64_t word = 0;
  for (int b = last; b >= first; --b) word = (word << 8) | data[b];
  const std::uint64_t mask = bits >= 32 ? 0xFFFFFFFFull : ((1ull << bits) - 1ull);
  return static_cast<std::uint32_t>((word >> (start_bit % 8)) & mask);
}
inline void insert_raw(std::uint8_t* data, std::uint16_t start_bit, std::uint8_t bits, std::uint32_t raw) {
  const int first = start_bit / 8, last = (start_bit + bits - 1) / 8;
  std::uint64_t word = 0;
  for (int b = last; b >= first; --b) word = (word << 8) | data[b];
  const int shift = start_bit % 8;
  const std::uint64_t mask = (bits >= 32 ? 0xFFFFFFFFull : ((1ull << bits) - 1ull)) << shift;
  word = (word & ~mask) | ((static_cast<std::uint64_t>(raw) << shift) & mask);
  for (int b = first; b <= last; ++b) data[b] = static_cast<std::uint8_t>(word >> (8 * (b - first)));
}
template <typename S>
wp::Decoded<S> decode_signal(const wp::SignalDef& sig, const std::uint8_t* data) {
  const std::uint32_t raw = extract_raw(data, sig.start_bit, sig.bits);
  switch (wp::classify_raw(raw, sig.bits)) {
    case wp::RawState::kNotAvailable: return {S(0), wp::SignalStatus::kNotAvailable};
    case wp::RawState::kError: return {S(0), wp::SignalStatus::kError};
    case wp::RawState::kReserved: return {S(0), wp::SignalStatus::kOutOfRange};
    case wp::RawState::kValid: break;
  }
  const S value = static_cast<S>(raw) * static_cast<S>(sig.scale) + static_cast<S>(sig.offset);
  const S slack = static_cast<S>(0.5 * sig.scale);
  if (value < static_cast<S>(sig.min) - slack || value > static_cast<S>(sig.max) + slack) {
    return {S(0), wp::SignalStatus::kOutOfRange};
  }
  return {value, wp::SignalStatus::kValid};
}
template <typename S>
std::uint32_t encode_signal(const wp::SignalDef& sig, S value, bool available = true) {
  if (!available) return wp::not_available_raw(sig.bits);
  if (!std::isfinite(value)) return wp::error_raw(sig.bits);
  const S scale = static_cast<S>(sig.scale), offset = static_cast<S>(sig.offset);
  const S slack = S(0.5) * scale;
  if (value < static_cast<S>(sig.min) - slack || value > static_cast<S>(sig.max) + slack) return wp::error_raw(sig.bits);
  S raw = std::floor((value - offset) / scale + S(0.5));
  const S lo = std::ceil((static_cast<S>(sig.min) - offset) / scale - S(0.5) - S(1e-3));
  S hi = std::floor((static_cast<S>(sig.max) - offset) / scale + S(0.5) + S(1e-3));
  const S top = static_cast<S>(wp::max_valid_raw(sig.bits));
  if (hi > top) hi = top;
  if (raw < lo) raw = lo < S(0) ? S(0) : lo;
  if (raw > hi) raw = hi;
  return static_cast<std::uint32_t>(raw);
}
template <typename S>
void encode_message(const wp::MessageDef& msg, const S* values, const bool* available, std::uint8_t* data) {
  for (int b = 0; b < wp::encoded_length(msg); ++b) data[b] = 0xFF;
  for (std::uint8_t k = 0; k < msg.signal_count; ++k) {
    const wp::SignalDef& sig = msg.signals[k];
    before::insert_raw(data, sig.start_bit, sig.bits, before::encode_signal(sig, values[k], available ? available[k] : true));
  }
}
}  // namespace before

std::uint32_t bits_of(float v) {
  std::uint32_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

TEST(Codec, FloorAndCeilValueAreTheLibrarysBitForBit) {
  std::vector<float> xs = {0.0f, -0.0f, 0.25f, -0.25f, 0.5f, -0.5f, 0.999999f, -0.999999f, 1.0f, -1.0f, 1.5f, -1.5f,
                           2.5f, -2.5f, 64255.5f, -3.2f, 4194303.5f, -4194303.5f, 8388607.0f, 8388607.5f, -8388607.5f,
                           8388608.0f, -8388608.0f, 16777217.0f, 1e30f, -1e30f, std::numeric_limits<float>::denorm_min(),
                           -std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::min(),
                           std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(),
                           std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()};
  // Every 4099th bit pattern of the finite floats (a million, both signs, every exponent).
  for (std::uint64_t b = 0; b < 0x100000000ull; b += 4099) {
    float x = 0.0f;
    const std::uint32_t b32 = static_cast<std::uint32_t>(b);
    std::memcpy(&x, &b32, sizeof x);
    if (std::isfinite(x)) xs.push_back(x);
  }
  for (const float x : xs) {
    ASSERT_EQ(bits_of(wp::floor_value(x)), bits_of(std::floor(x))) << x;
    ASSERT_EQ(bits_of(wp::ceil_value(x)), bits_of(std::ceil(x))) << x;
  }
  EXPECT_TRUE(std::isnan(wp::floor_value(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(wp::ceil_value(std::numeric_limits<float>::quiet_NaN())));
}

TEST(Codec, HalvingTheScaleInFloatIsHalvingItInDoubleForEveryTableSignal) {
  for (const wp::MessageDef& m : wp::kMessages) {
    for (int k = 0; k < m.signal_count; ++k) {
      const wp::SignalDef& s = m.signals[k];
      EXPECT_EQ(bits_of(0.5f * static_cast<float>(s.scale)), bits_of(static_cast<float>(0.5 * s.scale))) << where(m, s);
    }
  }
}

TEST(Codec, RawFieldsReadAndWriteAsBeforeAtEveryOffsetAndWidth) {
  for (int start = 0; start < 64; ++start) {
    for (int bits = 1; bits <= 32 && start + bits <= 64 + 8; ++bits) {
      std::uint8_t data[16], ref[16];
      for (int b = 0; b < 16; ++b) data[b] = ref[b] = static_cast<std::uint8_t>(0x5A ^ (b * 37));
      const std::uint32_t raw = 0xDEADBEEFu ^ static_cast<std::uint32_t>(start * 131 + bits);
      wp::insert_raw(data, static_cast<std::uint16_t>(start), static_cast<std::uint8_t>(bits), raw);
      before::insert_raw(ref, static_cast<std::uint16_t>(start), static_cast<std::uint8_t>(bits), raw);
      ASSERT_EQ(std::memcmp(data, ref, sizeof data), 0) << start << " " << bits;
      ASSERT_EQ(wp::extract_raw(data, static_cast<std::uint16_t>(start), static_cast<std::uint8_t>(bits)),
                before::extract_raw(ref, static_cast<std::uint16_t>(start), static_cast<std::uint8_t>(bits)))
          << start << " " << bits;
    }
  }
}

template <typename S>
void check_frames_are_the_codecs_before() {
  for (const wp::MessageDef& m : wp::kMessages) {
    SCOPED_TRACE(m.name);
    std::vector<wp::SignalCoding<S>> codings(m.signal_count);
    wp::message_coding(m, codings.data());
    // Values across each signal's range and past its ends (the half-step slack, the clamps), some
    // not available, some not finite.
    for (int trial = 0; trial < 400; ++trial) {
      S values[64];
      bool available[64];
      for (int k = 0; k < m.signal_count; ++k) {
        const wp::SignalDef& s = m.signals[k];
        const double span = s.max - s.min;
        const int pick = (trial * 7 + k * 13) % 23;
        double v = s.min + span * ((trial * 0.6180339887 + k * 0.137) - std::floor(trial * 0.6180339887 + k * 0.137));
        if (pick == 0) v = s.min;
        if (pick == 1) v = s.max;
        if (pick == 2) v = s.min - 0.49 * s.scale;
        if (pick == 3) v = s.max + 0.49 * s.scale;
        if (pick == 4) v = s.min - 0.51 * s.scale;
        if (pick == 5) v = s.max + 0.51 * s.scale;
        if (pick == 6) v = std::numeric_limits<double>::quiet_NaN();
        values[k] = static_cast<S>(v);
        available[k] = pick != 7;
      }
      std::uint8_t got[64], with_codings[64], ref[64];
      wp::encode_message(m, values, available, got);
      wp::encode_message(m, values, available, with_codings, codings.data());
      before::encode_message(m, values, available, ref);
      const int n = wp::encoded_length(m);
      ASSERT_EQ(std::memcmp(got, ref, static_cast<std::size_t>(n)), 0) << "trial " << trial;
      ASSERT_EQ(std::memcmp(with_codings, ref, static_cast<std::size_t>(n)), 0) << "trial " << trial;
      for (int k = 0; k < m.signal_count; ++k) {
        ASSERT_EQ(wp::encode_signal(m.signals[k], values[k], available[k]),
                  before::encode_signal(m.signals[k], values[k], available[k]))
            << m.signals[k].name << " trial " << trial;
      }
      // Decoded as before, one signal at a time and a message at a time, raw values of every
      // kind (valid, reserved, error, not available) included.
      std::uint8_t noisy[64];
      for (int b = 0; b < n; ++b) noisy[b] = static_cast<std::uint8_t>(ref[b] ^ ((trial % 5 == 0) ? (trial * 29 + b * 53) : 0));
      S decoded[64];
      const wp::FieldMask valid = wp::decode_fields(m, noisy, wp::kAllFields, decoded);
      for (int k = 0; k < m.signal_count; ++k) {
        const wp::Decoded<S> a = wp::decode_signal<S>(m.signals[k], noisy);
        const wp::Decoded<S> b = before::decode_signal<S>(m.signals[k], noisy);
        ASSERT_EQ(a.status, b.status) << m.signals[k].name;
        ASSERT_EQ(a.value, b.value) << m.signals[k].name;
        ASSERT_EQ(((valid >> k) & 1u) != 0, b.status == wp::SignalStatus::kValid) << m.signals[k].name;
        ASSERT_EQ(decoded[k], b.status == wp::SignalStatus::kValid ? b.value : S(0)) << m.signals[k].name;
      }
    }
  }
}

// Neighbours that differ in one number only: each must be worked out on its own (the table has
// runs of identical scalings, which the test above covers, but no such near twins).
TEST(Codec, SignalsThatScaleAlmostAlikeAreEachEncodedWithTheirOwnScaling) {
  static const wp::SignalDef kTwins[] = {
      wp::SignalDef{"A", 0, 16, 5.0, 0.0, 0.0, 321275.0, "", ""},
      wp::SignalDef{"Scale", 16, 16, 4.0, 0.0, 0.0, 321275.0, "", ""},
      wp::SignalDef{"Offset", 32, 16, 4.0, -100.0, 0.0, 321275.0, "", ""},
      wp::SignalDef{"Max", 48, 16, 4.0, -100.0, 0.0, 1000.0, "", ""},
      wp::SignalDef{"Min", 64, 16, 4.0, -100.0, 500.0, 1000.0, "", ""},
      wp::SignalDef{"Bits", 80, 12, 4.0, -100.0, 500.0, 1000.0, "", ""},
  };
  const wp::MessageDef m("TWINS", 0xFF99, 6, 0x3A, 16, 0, wp::Direction::kFromEcu, kTwins, 6, "", true);
  EXPECT_FALSE(wp::same_scaling(kTwins[0], kTwins[1]));
  EXPECT_FALSE(wp::same_scaling(kTwins[1], kTwins[2]));
  EXPECT_FALSE(wp::same_scaling(kTwins[2], kTwins[3]));
  EXPECT_FALSE(wp::same_scaling(kTwins[3], kTwins[4]));
  EXPECT_FALSE(wp::same_scaling(kTwins[4], kTwins[5]));
  EXPECT_TRUE(wp::same_scaling(kTwins[0], wp::SignalDef{"B", 16, 16, 5.0, 0.0, 0.0, 321275.0, "", ""}));
  for (const float v : {0.0f, 480.0f, 600.0f, 999.0f, 1200.0f, 20000.0f}) {
    const float values[6] = {v, v, v, v, v, v};
    std::vector<wp::SignalCoding<float>> codings(6);
    wp::message_coding(m, codings.data());
    std::uint8_t got[16], with_codings[16], ref[16];
    wp::encode_message(m, values, nullptr, got);
    wp::encode_message(m, values, nullptr, with_codings, codings.data());
    before::encode_message(m, values, nullptr, ref);
    EXPECT_EQ(std::memcmp(got, ref, sizeof ref), 0) << v;
    EXPECT_EQ(std::memcmp(with_codings, ref, sizeof ref), 0) << v;
  }
}

TEST(Codec, FramesAreTheBytesTheCodecWroteBeforeInFloat) { check_frames_are_the_codecs_before<float>(); }
TEST(Codec, FramesAreTheBytesTheCodecWroteBeforeInDouble) { check_frames_are_the_codecs_before<double>(); }

}  // namespace
