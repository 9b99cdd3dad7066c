#include "wheelload/hal/candump_log/replay_can_bus.hpp"

namespace wheelload::hal::candump_log {

ReplayCanBus::ReplayCanBus(CandumpLogReader& reader, const ReplayOptions& options, CanBus* output)
    : reader_(&reader), options_(options), output_(output) {}

CanStatus ReplayCanBus::fill() {
  if (have_pending_) return CanStatus::kOk;
  if (end_status_ != CanStatus::kOk) return end_status_;
  CandumpRecord record;
  for (;;) {
    switch (reader_->next(record)) {
      case CandumpLogReader::Next::kEnd:
        end_status_ = (reader_->stopped_on_error() || reader_->read_failed()) ? CanStatus::kError
                                                                              : CanStatus::kClosed;
        return end_status_;
      case CandumpLogReader::Next::kMalformed:
        // The reader keeps the message; in strict mode its next call ends the log (kError).
        ++counters_.skipped_malformed;
        break;
      case CandumpLogReader::Next::kFrame:
        if (!options_.interface_filter.empty() && record.interface != options_.interface_filter) {
          ++counters_.skipped_interface;
        } else {
          pending_ = record.frame;
          have_pending_ = true;
          if (first_interface_.empty()) first_interface_ = std::string(record.interface);
          return CanStatus::kOk;
        }
        break;
    }
  }
}

CanStatus ReplayCanBus::receive(CanFrame& out) {
  const CanStatus s = fill();
  if (s != CanStatus::kOk) return s;
  if (pending_.timestamp_us > now_us_) return CanStatus::kEmpty;
  out = pending_;
  have_pending_ = false;
  ++counters_.frames_delivered;
  if (out.fd) ++counters_.fd_delivered;
  return CanStatus::kOk;
}

CanStatus ReplayCanBus::send(const CanFrame& frame) {
  ++counters_.frames_sent;
  return output_ != nullptr ? output_->send(frame) : CanStatus::kOk;
}

std::optional<std::uint64_t> ReplayCanBus::next_frame_time_us() {
  if (fill() != CanStatus::kOk) return std::nullopt;
  return pending_.timestamp_us;
}

}  // namespace wheelload::hal::candump_log
