#pragma once
/// J1939 requests (RQST, PGN 59904) to this ECU, held between the decoder that takes them
/// (input_decoder.hpp) and the encoder that answers them at the next step (output_encoder.hpp):
/// a request for a message this ECU sends (protocol::answers_request) sends it at once, every
/// frame of it (VW: all six axles); a request addressed to this ECU for any other PGN gets a
/// NACK (J1939-21); a global one for such a PGN is ignored. Fixed size, no heap.
#include <cstdint>

#include "wheelload/protocol/protocol_table.hpp"

namespace wheelload::app {

/// A NACK (or a DM11 acknowledgment) owed: the requester's source address and the PGN it asked for.
struct NackDue {
  std::uint8_t requester = 0;
  std::uint32_t pgn = 0;
};

/// The requests received since the last step.
struct PendingRequests {
  /// NACKs held per step: more distinct (requester, PGN) pairs in one step are dropped and
  /// counted (EcuCounters::requests_dropped), so a request flood cannot grow the answer burst.
  static constexpr int kMaxNacks = 4;
  /// Positive acknowledgments of DM11 held per step (diagnostic_messages.hpp sends them).
  static constexpr int kMaxClearAcks = 2;
  std::uint64_t messages = 0;  ///< bit id set: message id (a protocol::MessageId) was requested
  NackDue nacks[kMaxNacks] = {};
  std::uint8_t nack_count = 0;
  /// DM11 (a DM11 frame, or a Request for PGN 65235): clear the DTCs at this step; the
  /// requests addressed to this ECU are acknowledged (ACKM control 0), at most kMaxClearAcks.
  bool clear_dtcs = false;
  NackDue clear_acks[kMaxClearAcks] = {};
  std::uint8_t clear_ack_count = 0;

  bool requested(protocol::MessageId id) const {
    return id < protocol::kMessageCount && ((messages >> id) & 1u) != 0;
  }
  void request(protocol::MessageId id) { messages |= std::uint64_t(1) << id; }
  /// Queues a DM11 acknowledgment unless the same requester has one queued; false when full.
  bool add_clear_ack(std::uint8_t requester, std::uint32_t pgn) {
    for (std::uint8_t k = 0; k < clear_ack_count; ++k) {
      if (clear_acks[k].requester == requester) return true;
    }
    if (clear_ack_count >= kMaxClearAcks) return false;
    clear_acks[clear_ack_count].requester = requester;
    clear_acks[clear_ack_count].pgn = pgn;
    ++clear_ack_count;
    return true;
  }
  /// Queues a NACK unless the same one is already queued; false when the queue is full.
  bool add_nack(std::uint8_t requester, std::uint32_t pgn) {
    for (std::uint8_t k = 0; k < nack_count; ++k) {
      if (nacks[k].requester == requester && nacks[k].pgn == pgn) return true;
    }
    if (nack_count >= kMaxNacks) return false;
    nacks[nack_count].requester = requester;
    nacks[nack_count].pgn = pgn;
    ++nack_count;
    return true;
  }
};
static_assert(protocol::kMessageCount <= 64, "PendingRequests::messages holds one bit per message");

}  // namespace wheelload::app
