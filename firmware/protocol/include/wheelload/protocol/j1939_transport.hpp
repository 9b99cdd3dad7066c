#pragma once
/// J1939-73 diagnostic message packing (DM1 / DM2: lamps and 4 bytes per DTC) and the J1939-21
/// transport protocol's broadcast frames (TP.CM BAM, TP.DT). Packing only: the timing (one BAM
/// at a time, packets 50-200 ms apart) is app/diagnostic_messages.hpp's. Freestanding: no heap,
/// no exceptions.
#include <cstdint>

namespace wheelload::protocol {

/// J1939-21 transport protocol PGNs (PDU1: the destination, global for a BAM, goes in PS).
inline constexpr std::uint32_t kPgnTpCm = 0xEC00;
inline constexpr std::uint32_t kPgnTpDt = 0xEB00;
/// TP.CM control byte of a broadcast announce message.
inline constexpr std::uint8_t kTpCmBam = 32;
/// Data bytes per TP.DT packet.
inline constexpr int kTpDtPayload = 7;
/// The longest message the transport protocol carries (255 packets of 7 bytes).
inline constexpr int kTpMaxMessageBytes = 255 * kTpDtPayload;

/// J1939-73 occurrence count: 7 bits, 127 = not available, so a count saturates at 126.
inline constexpr std::uint8_t kOccurrenceCountMax = 126;

/// One DTC as DM1/DM2 carry it.
struct Dtc {
  std::uint32_t spn = 0;        ///< 19 bits
  std::uint8_t fmi = 0;         ///< 5 bits
  std::uint8_t occurrence = 0;  ///< 7 bits (126 at most)
};

/// The four lamps of DM1/DM2 byte 0: each 0 off, 1 on.
struct DmLamps {
  bool protect = false;
  bool amber_warning = false;
  bool red_stop = false;
  bool malfunction = false;
};

/// Packets a message of `bytes` takes (7 data bytes each).
constexpr int tp_packet_count(int bytes) { return (bytes + kTpDtPayload - 1) / kTpDtPayload; }

/// Writes DTC `d` into out[0..3] (J1939-73 version 4 layout, conversion method 0): SPN bits 0-7,
/// SPN bits 8-15, SPN bits 16-18 in the top 3 bits with the FMI below, then CM (0) and the
/// occurrence count (saturated at 126).
constexpr void pack_dtc(const Dtc& d, std::uint8_t* out) {
  const std::uint8_t oc = d.occurrence > kOccurrenceCountMax ? kOccurrenceCountMax : d.occurrence;
  out[0] = static_cast<std::uint8_t>(d.spn & 0xFFu);
  out[1] = static_cast<std::uint8_t>((d.spn >> 8) & 0xFFu);
  out[2] = static_cast<std::uint8_t>((((d.spn >> 16) & 0x7u) << 5) | (d.fmi & 0x1Fu));
  out[3] = static_cast<std::uint8_t>(oc & 0x7Fu);  // bit 7: conversion method 0
}

/// Packs a DM1/DM2 message into out (capacity `cap` bytes): the lamp byte, the flash byte (all
/// "do not flash"), then each DTC. With no DTC the J1939-73 "no DTC" form: 8 bytes, the DTC
/// bytes zero and the last two 0xFF. With one DTC 6 bytes padded to 8 with 0xFF (a single
/// frame). Returns the message's length (8 for zero or one DTC, 2 + 4 n above), or 0 when it
/// does not fit `cap`.
constexpr int pack_dm_message(const DmLamps& lamps, const Dtc* dtcs, int count, std::uint8_t* out, int cap) {
  const int len = count <= 1 ? 8 : 2 + 4 * count;
  if (len > cap || len > kTpMaxMessageBytes || count < 0) return 0;
  out[0] = static_cast<std::uint8_t>((lamps.malfunction ? 1u : 0u) << 6 | (lamps.red_stop ? 1u : 0u) << 4 |
                                     (lamps.amber_warning ? 1u : 0u) << 2 | (lamps.protect ? 1u : 0u));
  out[1] = 0xFF;
  if (count == 0) {
    out[2] = out[3] = out[4] = out[5] = 0;
    out[6] = out[7] = 0xFF;
    return len;
  }
  for (int k = 0; k < count; ++k) pack_dtc(dtcs[k], out + 2 + 4 * k);
  if (count == 1) out[6] = out[7] = 0xFF;
  return len;
}

/// TP.CM BAM (8 bytes): control 32, the message size (little-endian), the packet count, 0xFF
/// (reserved in a BAM), the PGN carried (3 bytes little-endian).
constexpr void pack_tp_cm_bam(int message_bytes, std::uint32_t pgn, std::uint8_t* out) {
  out[0] = kTpCmBam;
  out[1] = static_cast<std::uint8_t>(message_bytes & 0xFF);
  out[2] = static_cast<std::uint8_t>((message_bytes >> 8) & 0xFF);
  out[3] = static_cast<std::uint8_t>(tp_packet_count(message_bytes));
  out[4] = 0xFF;
  out[5] = static_cast<std::uint8_t>(pgn & 0xFFu);
  out[6] = static_cast<std::uint8_t>((pgn >> 8) & 0xFFu);
  out[7] = static_cast<std::uint8_t>((pgn >> 16) & 0xFFu);
}

/// TP.DT packet `sequence` (1..) of `message` (`message_bytes` long), 8 bytes: the sequence
/// number, then the message's bytes 7 (sequence - 1) .. +6, past its end 0xFF.
constexpr void pack_tp_dt(const std::uint8_t* message, int message_bytes, int sequence, std::uint8_t* out) {
  out[0] = static_cast<std::uint8_t>(sequence);
  const int first = kTpDtPayload * (sequence - 1);
  for (int k = 0; k < kTpDtPayload; ++k) {
    const int at = first + k;
    out[1 + k] = at < message_bytes ? message[at] : 0xFF;
  }
}

}  // namespace wheelload::protocol
