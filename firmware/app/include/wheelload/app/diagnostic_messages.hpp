#pragma once
/// J1939-73 DM1 / DM2 / DM11 and the J1939-21 TP.BAM sender (issue 17), stepped by EcuApp after
/// the other outputs of each step:
///   DM1   every kDm1PeriodMs, the "no DTC" form when nothing is active, and at once when a DTC
///         changes state (J1939-73: at most one such extra DM1 per DTC per second; a DTC that
///         changes again within the second waits for the next periodic DM1), and on request;
///   DM2   on request (previously active DTCs);
///   DM11  (a DM11 frame, or a Request for PGN 65235) clears the DTCs (DtcMonitor::clear) and,
///         when the request was addressed to this ECU, is answered with ACKM's positive
///         acknowledgment to global (J1939-21: a global request gets no acknowledgment);
///   BAM   a DM1/DM2 of more than one DTC (over 8 bytes) goes as TP.CM BAM to global, then its
///         TP.DT packets kBamPacketGapMs apart (J1939-21: 50-200 ms); a new BAM never starts
///         before the last one has ended, and a DM due meanwhile waits (a single-frame one too,
///         so the DMs go out in order). A DM1 or DM2 asked for by a destination-specific
///         request is answered the same way, to global: this ECU implements BAM, not RTS/CTS.
/// Fixed size, no heap.
#include <cstdint>

#include "wheelload/app/diagnostic_trouble_codes.hpp"
#include "wheelload/app/ecu_counters.hpp"
#include "wheelload/app/j1939_requests.hpp"
#include "wheelload/hal/can_bus.hpp"
#include "wheelload/protocol/j1939.hpp"
#include "wheelload/protocol/j1939_transport.hpp"
#include "wheelload/protocol/messages.hpp"

namespace wheelload::app {

/// DM1's period (J1939-73).
inline constexpr std::uint32_t kDm1PeriodMs = 1000;
/// The gap between a BAM's frames: J1939-21's 50 ms lower bound (a receiver may count on that
/// much time per packet; the upper bound, 200 ms, is where receivers time out).
inline constexpr std::uint32_t kBamPacketGapMs = 50;

/// The DM1 / DM2 longest message: lamps and every DTC of the table.
inline constexpr int kDmMaxBytes = 2 + 4 * kDtcCount;

template <typename S>
class DiagnosticMessages {
 public:
  /// `own_source`: this ECU's address (the frames' source).
  explicit DiagnosticMessages(std::uint8_t own_source) : own_source_(own_source) {}

  /// One step at now_us: takes the DM requests of `rq`, clears `dtcs` on DM11, notes the DTCs
  /// that changed state (`changed`, what DtcMonitor::update returned), then sends what is due.
  void step(std::uint64_t now_us, DtcMonitor& dtcs, DtcMask changed, const PendingRequests& rq, hal::CanBus& bus,
            EcuCounters& counters) {
    if (!started_) {
      started_ = true;
      next_dm1_us_ = now_us;  // the first DM1 at once, then every second
    }
    if (rq.clear_dtcs) {
      changed |= dtcs.clear();
      for (std::uint8_t k = 0; k < rq.clear_ack_count; ++k) send_ack(rq.clear_acks[k], bus, counters);
    }
    // A state change sends a DM1 at once, once per DTC per second.
    const DtcMask news = changed & ~changes_sent_;
    if (news != 0) {
      dm1_due_ = true;
      changes_sent_ |= news;
    }
    if (rq.requested(protocol::kMsgDm1)) dm1_due_ = true;
    if (rq.requested(protocol::kMsgDm2)) dm2_due_ = true;

    if (bam_active_) {
      step_bam(now_us, bus, counters);
      if (bam_active_) return;  // what is due waits for the BAM's end
    }
    if (now_us < bam_end_us_) return;  // and a gap after its last packet
    const bool periodic = now_us >= next_dm1_us_;
    if (dm1_due_ || periodic) {
      dm1_due_ = false;
      if (periodic) {
        // A new second of state changes starts with each periodic DM1; the period keeps its
        // phase unless the sender fell a whole period behind.
        changes_sent_ = 0;
        next_dm1_us_ += kDm1PeriodMs * 1000u;
        if (next_dm1_us_ <= now_us) next_dm1_us_ = now_us + kDm1PeriodMs * 1000u;
      }
      send_dm(protocol::kMsgDm1, dtcs.active(), dtcs, now_us, bus, counters);
      if (bam_active_) return;
    }
    if (dm2_due_) {
      dm2_due_ = false;
      send_dm(protocol::kMsgDm2, dtcs.previously_active(), dtcs, now_us, bus, counters);
    }
  }

  /// A BAM is being sent.
  bool bam_active() const { return bam_active_; }

 private:
  void send_dm(protocol::MessageId id, DtcMask set, const DtcMonitor& dtcs, std::uint64_t now_us, hal::CanBus& bus,
               EcuCounters& counters) {
    protocol::Dtc list[kDtcCount];
    const int n = dtcs.list(set, list);
    // DM2's lamps are the lamps of the DTCs it lists, as DM1's are.
    const int len = protocol::pack_dm_message(DtcMonitor::lamps(set), list, n, message_, kDmMaxBytes);
    const std::uint32_t pgn = protocol::kMessages[id].pgn;
    if (len <= 8) {
      hal::CanFrame f = frame(protocol::kMessages[id].priority, pgn);
      for (int k = 0; k < 8; ++k) f.data[k] = message_[k];
      transmit(f, bus, counters);
      return;
    }
    message_bytes_ = len;
    packets_ = protocol::tp_packet_count(len);
    next_sequence_ = 1;
    hal::CanFrame cm = frame(protocol::kMessages[protocol::kMsgTpCm].priority, protocol::kPgnTpCm);
    protocol::pack_tp_cm_bam(len, pgn, cm.data);
    transmit(cm, bus, counters);
    bam_active_ = true;
    next_packet_us_ = now_us + kBamPacketGapMs * 1000u;
  }

  void step_bam(std::uint64_t now_us, hal::CanBus& bus, EcuCounters& counters) {
    if (now_us < next_packet_us_) return;
    hal::CanFrame dt = frame(protocol::kMessages[protocol::kMsgTpDt].priority, protocol::kPgnTpDt);
    protocol::pack_tp_dt(message_, message_bytes_, next_sequence_, dt.data);
    transmit(dt, bus, counters);
    // The next packet a gap after this one (a late step delays the rest, never bunches them).
    next_packet_us_ = now_us + kBamPacketGapMs * 1000u;
    if (next_sequence_ >= packets_) {
      bam_active_ = false;
      // The next message no sooner than a gap after the last packet either.
      bam_end_us_ = next_packet_us_;
      return;
    }
    ++next_sequence_;
  }

  void send_ack(const NackDue& to, hal::CanBus& bus, EcuCounters& counters) {
    const protocol::MessageDef& msg = protocol::kMessages[protocol::kMsgAcknowledgment];
    hal::CanFrame f = frame(msg.priority, msg.pgn);
    using Ack = protocol::Acknowledgment<S>;
    const Ack v{S(static_cast<int>(protocol::AckControl::kAck)), S(0), S(0), S(to.pgn)};
    protocol::encode_view(v, f.data,
                          static_cast<protocol::FieldMask>(protocol::field_bit(&Ack::control) |
                                                           protocol::field_bit(&Ack::acknowledged_pgn)));
    // The requester's address as it is (output_encoder.hpp's NACK does the same).
    const protocol::SignalDef& address = protocol::kAcknowledgmentSignals[2];
    protocol::insert_raw(f.data, address.start_bit, address.bits, to.requester);
    transmit(f, bus, counters);
  }

  // An 8-byte frame of `pgn` from this ECU, to global for the PDU1 ones (TP.CM, TP.DT, ACKM).
  hal::CanFrame frame(std::uint8_t priority, std::uint32_t pgn) const {
    hal::CanFrame f;
    f.id = protocol::make_j1939_id(priority, pgn, own_source_, protocol::kGlobalAddress);
    f.extended = true;
    f.dlc = 8;
    return f;
  }
  static void transmit(const hal::CanFrame& f, hal::CanBus& bus, EcuCounters& counters) {
    if (bus.send(f) == hal::CanStatus::kOk) ++counters.frames_sent;
    else ++counters.send_failures;
  }

  std::uint8_t message_[kDmMaxBytes] = {};
  std::uint64_t next_dm1_us_ = 0;
  std::uint64_t next_packet_us_ = 0;
  std::uint64_t bam_end_us_ = 0;
  DtcMask changes_sent_ = 0;
  int message_bytes_ = 0;
  int packets_ = 0;
  int next_sequence_ = 1;
  std::uint8_t own_source_;
  bool started_ = false;
  bool dm1_due_ = false;
  bool dm2_due_ = false;
  bool bam_active_ = false;
};

}  // namespace wheelload::app
