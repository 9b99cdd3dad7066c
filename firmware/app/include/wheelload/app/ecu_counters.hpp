#pragma once
/// What the firmware application counts: frames in and out, every reason a frame was refused,
/// missed periods, stuck sensors and observer events. The status frame sends some of them
/// (output_encoder.hpp); a port may read them all (EcuApp::counters()).
#include <cstdint>

namespace wheelload::app {

/// Counters, all wrapping 32-bit. "Rejected" frames were meant for wheelload but unusable;
/// "ignored" frames are other traffic.
struct EcuCounters {
  std::uint32_t frames_received = 0;
  std::uint32_t frames_ignored = 0;
  std::uint32_t rejected_format = 0;   ///< remote or error frames with our PGNs, bus error frames
  std::uint32_t rejected_dlc = 0;
  std::uint32_t rejected_source = 0;   ///< not on the allow-list, or another node sending our outputs
  std::uint32_t rejected_value = 0;    ///< not available, error code or out of range
  std::uint32_t receive_budget_hits = 0;  ///< receive() stopped at its frame budget (flood)
  std::uint32_t missed_periods = 0;
  std::uint32_t stuck_detections = 0;  ///< times a measured coordinate was found frozen while moving
  std::uint32_t stale_frames = 0;  ///< road frames not newer than the last by their sample counter (ignored)
  std::uint32_t observer_steps = 0;
  std::uint32_t observer_restarts = 0;
  std::uint32_t observer_rejected_steps = 0;
  /// Truck sensor samples not used because their instant (receive time minus latency) lay
  /// outside the estimator's history: older than PitchEstimator::kMaxLatencyTicks, or after the
  /// present (a sensor latency configured too long, a frame held up in a queue).
  std::uint32_t late_samples = 0;
  /// J1939 requests (RQST) to this ECU or global: for a message it sends (answered at the next
  /// step; several in one step share one answer), NACKed (addressed to it, a PGN it does not
  /// send), NACKs dropped because PendingRequests::kMaxNacks were already due in the step.
  /// A request shorter than 3 bytes counts as rejected_dlc. A DM11 (a DM11 frame, or a Request
  /// for PGN 65235) counts as answered; its acknowledgments beyond
  /// PendingRequests::kMaxClearAcks in one step as dropped (issue 17).
  std::uint32_t requests_answered = 0;
  std::uint32_t requests_nacked = 0;
  std::uint32_t requests_dropped = 0;
  std::uint32_t frames_sent = 0;
  std::uint32_t send_failures = 0;
  std::uint32_t rejected_total() const { return rejected_format + rejected_dlc + rejected_source + rejected_value; }
};

}  // namespace wheelload::app
