#pragma once
/// J1939 requests (RQST, PGN 59904) to this ECU, held between the decoder that takes them
/// (input_decoder.hpp) and the encoder that answers them at the next step (output_encoder.hpp):
/// a request for a message this ECU sends (protocol::answers_request) sends it at once, every
/// frame of it (VW: all six axles); a request addressed to this ECU for any other PGN gets a
/// NACK (J1939-21); a global one for such a PGN is ignored. Fixed size, no heap.
#include <cstdint>

#include "wheelload/protocol/protocol_table.hpp"

namespace wheelload::app {

/// A NACK owed: the requester's source address and the PGN it asked for.
struct NackDue {
  std::uint8_t requester = 0;
  std::uint32_t pgn = 0;
};

/// The requests received since the last step.
struct PendingRequests {
  /// NACKs held per step: more distinct (requester, PGN) pairs in one step are dropped and
  /// counted (EcuCounters::requests_dropped), so a request flood cannot grow the answer burst.
  static constexpr int kMaxNacks = 4;
  std::uint32_t messages = 0;  ///< bit id set: message id (a protocol::MessageId) was requested
  NackDue nacks[kMaxNacks] = {};
  std::uint8_t nack_count = 0;

  bool requested(protocol::MessageId id) const { return id < protocol::kMessageCount && ((messages >> id) & 1u) != 0; }
  void request(protocol::MessageId id) { messages |= 1u << id; }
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
static_assert(protocol::kMessageCount <= 32, "PendingRequests::messages holds one bit per message");

}  // namespace wheelload::app
