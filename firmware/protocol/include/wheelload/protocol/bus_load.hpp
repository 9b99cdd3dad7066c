#pragma once
/// Bus load from the protocol table (issue 16): a frame's bits on the wire, without dynamic
/// stuff bits and with the worst case of them, for classic CAN (11- and 29-bit identifiers) and
/// ISO CAN FD (ISO 11898-1:2015), and a bus profile's frames/s, bit/s and share of the bus's
/// time, per message and in total. Header-only, constexpr, no allocation.
///
/// Bits counted, every frame including the 3-bit intermission (so frames/s x time per frame is
/// the time the bus is taken):
/// - classic: SOF, identifier (11, or 11 + SRR + IDE + 18), RTR, IDE/r1, r0, DLC 4, data 8n,
///   CRC-15, CRC delimiter, ACK slot and delimiter, EOF 7, intermission 3: 47 + 8n bits
///   (standard), 67 + 8n (extended; an 8-byte extended frame is 131 bits). Dynamic stuffing
///   covers SOF through the CRC sequence: L = 34 + 8n (standard) or 54 + 8n (extended) bits.
/// - CAN FD: SOF, identifier, RRS, IDE, FDF, res, BRS (17 bits standard, 36 extended) at the
///   nominal rate; ESI, DLC 4, data 8n, stuff count 4 (3 Gray-coded bits and parity), CRC-17
///   (up to 16 data bytes) or CRC-21, and the fixed stuff bits of the CRC field (one before
///   the stuff count, one after every fourth bit: 6 with CRC-17, 7 with CRC-21) at the data
///   rate when BRS is set; CRC delimiter, ACK slot and delimiter, EOF 7, intermission 3 (13
///   bits) at the nominal rate again. BRS and the CRC delimiter straddle the rate switch and
///   are counted whole at the nominal rate, which overstates the time slightly. Dynamic
///   stuffing covers SOF through the data field (L = 22 + 8n standard, 41 + 8n extended); a
///   dynamic stuff bit due after the last data bit is not sent (the first fixed stuff bit
///   stands in for it).
/// "Unstuffed" counts no dynamic stuff bits (the FD fixed stuff bits are always sent, so they
/// are in both figures).
///
/// Worst case: one stuff bit follows five equal bits and starts the next run, so the densest
/// stuffing is the pattern 0 0000 1111 0000 ...: a stuff bit after bit 5 of the stuffed region
/// and after every fourth bit from there: floor((L - 1) / 4) stuff bits when one may follow the
/// region's last bit (classic), floor((L - 2) / 4) when it may not (FD). Of an FD frame's
/// stuff bits, those after bits 5, 9, ... up to the bit before BRS go at the nominal rate
/// (a stuff bit after BRS already goes at the data rate): floor((La - 2) / 4) with La the bits
/// SOF..BRS; the pattern reaches both counts at once. This is the bound the usual CAN
/// schedulability analyses use (Davis et al. 2007); a real frame's fixed bits and CRC keep it
/// somewhat below (tests/protocol/can_frame_bits.py builds the real bit sequences and checks).
#include <cstdint>

#include "wheelload/protocol/bus_profiles.hpp"
#include "wheelload/protocol/protocol_table.hpp"

namespace wheelload::protocol {

/// The bits of one frame at each rate.
struct FrameBits {
  std::uint16_t nominal_bits = 0;  ///< at the nominal (arbitration) rate; all of a classic frame
  std::uint16_t data_bits = 0;     ///< at the data rate (an FD frame with BRS); 0 otherwise
  constexpr int total() const { return nominal_bits + data_bits; }
};

/// The CAN FD payload length a frame of `bytes` is sent with: the next of 0..8, 12, 16, 20, 24,
/// 32, 48, 64 (a sender pads); 64 for more.
constexpr int fd_padded_length(int bytes) {
  if (bytes <= 8) return bytes < 0 ? 0 : bytes;
  if (bytes <= 24) return (bytes + 3) / 4 * 4;
  if (bytes <= 32) return 32;
  return bytes <= 48 ? 48 : 64;
}

/// The CRC sequence's width of an FD frame of `bytes`: CRC-17 up to 16 bytes, CRC-21 above.
constexpr int fd_crc_bits(int bytes) { return fd_padded_length(bytes) <= 16 ? 17 : 21; }

/// Worst-case dynamic stuff bits in a stuffed region of `region_bits`; `after_last` when a
/// stuff bit may follow the region's last bit (classic CRC sequence: yes; FD data field: no).
constexpr int worst_stuff_bits(int region_bits, bool after_last) {
  const int n = after_last ? region_bits - 1 : region_bits - 2;
  return n <= 0 ? 0 : n / 4;
}

/// The bits of a data frame with `bytes` of payload (classic: at most 8; FD: padded to an FD
/// length). `brs`: the FD data phase at the data rate (without it every bit is nominal).
constexpr FrameBits frame_bits(bool extended, bool fd, bool brs, int bytes, bool worst_case_stuffing) {
  FrameBits f;
  if (!fd) {
    const int n = bytes < 0 ? 0 : (bytes > 8 ? 8 : bytes);
    const int stuffed = (extended ? 54 : 34) + 8 * n;  // SOF .. CRC sequence
    const int fixed = 13;                               // CRC delimiter, ACK 2, EOF 7, intermission 3
    const int stuff = worst_case_stuffing ? worst_stuff_bits(stuffed, true) : 0;
    f.nominal_bits = static_cast<std::uint16_t>(stuffed + fixed + stuff);
    return f;
  }
  const int n = fd_padded_length(bytes);
  const int arbitration = extended ? 36 : 17;  // SOF .. BRS
  const int control_data = 1 + 4 + 8 * n;      // ESI, DLC, data
  const int crc = fd_crc_bits(n);
  const int crc_field = 4 + crc + (crc == 17 ? 6 : 7);  // stuff count, CRC, fixed stuff bits
  const int tail = 13;                                  // CRC delimiter, ACK 2, EOF 7, intermission 3
  int stuff_nominal = 0, stuff_data = 0;
  if (worst_case_stuffing) {
    const int total = worst_stuff_bits(arbitration + control_data, false);
    stuff_nominal = worst_stuff_bits(arbitration, false);
    stuff_data = total - stuff_nominal;
  }
  const int nominal = arbitration + tail + stuff_nominal;
  const int data = control_data + crc_field + stuff_data;
  if (brs) {
    f.nominal_bits = static_cast<std::uint16_t>(nominal);
    f.data_bits = static_cast<std::uint16_t>(data);
  } else {
    f.nominal_bits = static_cast<std::uint16_t>(nominal + data);
  }
  return f;
}

/// The time a frame takes on the bus, in seconds.
constexpr double frame_time_s(const FrameBits& f, std::uint32_t nominal_bps, std::uint32_t data_bps) {
  return static_cast<double>(f.nominal_bits) / nominal_bps + static_cast<double>(f.data_bits) / data_bps;
}

/// The bits of one frame of message `id` (J1939: 29-bit identifiers; FD with BRS for the FD
/// messages) as the profile sends it: classic frames stay classic on an FD bus.
constexpr FrameBits message_frame_bits(MessageId id, bool worst_case_stuffing) {
  const MessageDef& m = kMessages[id];
  return frame_bits(true, m.fd, m.fd, m.dlc, worst_case_stuffing);
}

/// One message's share of a profile's traffic.
struct MessageLoad {
  MessageId id = kMessageCount;
  std::uint16_t period_ms = 0;
  int frames_per_period = 1;      ///< VW: 6
  double frames_per_s = 0.0;
  FrameBits unstuffed{};          ///< one frame, no dynamic stuff bits
  FrameBits worst{};              ///< one frame, worst-case stuffing
  double bits_per_s = 0.0;        ///< worst case: frames/s x worst.total() (bits at either rate)
  double bus_share_pct = 0.0;     ///< worst case: frames/s x the frame's time, in % of the bus
  double bus_share_unstuffed_pct = 0.0;
};

/// A profile's traffic: every periodic message of its frame set (in_profile), table order.
struct ProfileLoad {
  MessageLoad messages[kMessageCount] = {};
  int message_count = 0;
  double frames_per_s = 0.0;
  double bits_per_s = 0.0;  ///< worst case
  double bus_share_pct = 0.0;  ///< worst case
  double bus_share_unstuffed_pct = 0.0;
};

/// The bus load of `profile` from the table: the frames the profile sends periodically
/// (on-request and event frames, and the bench feed, excluded).
constexpr ProfileLoad profile_load(const BusProfile& profile) {
  ProfileLoad p;
  for (int i = 0; i < kMessageCount; ++i) {
    const auto id = static_cast<MessageId>(i);
    if (!in_profile(profile, id)) continue;
    MessageLoad& m = p.messages[p.message_count++];
    m.id = id;
    m.period_ms = profile.period_ms[id];
    m.frames_per_period = frames_per_period(id);
    m.frames_per_s = 1000.0 * m.frames_per_period / m.period_ms;
    m.unstuffed = message_frame_bits(id, false);
    m.worst = message_frame_bits(id, true);
    m.bits_per_s = m.frames_per_s * m.worst.total();
    m.bus_share_pct =
        100.0 * m.frames_per_s * frame_time_s(m.worst, profile.nominal_bitrate_bps, profile.data_bitrate_bps);
    m.bus_share_unstuffed_pct =
        100.0 * m.frames_per_s * frame_time_s(m.unstuffed, profile.nominal_bitrate_bps, profile.data_bitrate_bps);
    p.frames_per_s += m.frames_per_s;
    p.bits_per_s += m.bits_per_s;
    p.bus_share_pct += m.bus_share_pct;
    p.bus_share_unstuffed_pct += m.bus_share_unstuffed_pct;
  }
  return p;
}

}  // namespace wheelload::protocol
