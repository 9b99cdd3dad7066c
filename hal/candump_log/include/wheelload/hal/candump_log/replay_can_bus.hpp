#pragma once
/// ReplayCanBus: a hal::CanBus that plays a candump -l log back in log time, for bench replays
/// that repeat bit for bit. The caller drives the time with set_time_us() (log time: microseconds
/// since the Unix epoch, as in the file); receive() hands out, in file order, each frame whose
/// timestamp is <= that time. No clock is read.
///
/// CAN FD frames (`##` lines) are delivered like classic ones, at their times (fd, brs and the
/// whole payload kept). Skipped, never delivered: frames of other interfaces (with a filter), and
/// malformed lines (the reader counts and keeps them). Out-of-order or repeated timestamps are
/// passed through in file order: a frame stamped earlier than the one before it is released at
/// once, with its own (earlier) timestamp.
///
/// Host only: reading the file may allocate while the reader's line buffer grows.
#include <cstdint>
#include <optional>
#include <string>

#include "wheelload/hal/can_bus.hpp"
#include "wheelload/hal/candump_log/candump_log_reader.hpp"

namespace wheelload::hal::candump_log {

struct ReplayOptions {
  /// Only frames logged on this interface are replayed; empty: every interface.
  std::string interface_filter;
};

struct ReplayCounters {
  std::uint64_t frames_delivered = 0;      ///< receive() == kOk
  std::uint64_t fd_delivered = 0;          ///< of frames_delivered, CAN FD frames
  std::uint64_t skipped_interface = 0;     ///< frames of other interfaces skipped
  std::uint64_t skipped_malformed = 0;     ///< malformed lines skipped
  std::uint64_t frames_sent = 0;           ///< send() calls (forwarded or not)
};

class ReplayCanBus final : public CanBus {
 public:
  /// Replays from `reader`; `output`, if given, receives every frame sent to this bus (e.g. a
  /// CandumpLogWriter recording what the firmware answered). Both must outlive the bus.
  explicit ReplayCanBus(CandumpLogReader& reader, const ReplayOptions& options = {},
                        CanBus* output = nullptr);

  /// Sets the replay time (log time, microseconds since the Unix epoch). May go back; frames
  /// already handed out stay handed out.
  void set_time_us(std::uint64_t log_time_us) noexcept { now_us_ = log_time_us; }
  std::uint64_t time_us() const noexcept { return now_us_; }

  /// kOk: `out` is the next frame, its timestamp_us <= the replay time (the log's stamp, kept).
  /// kEmpty: the next frame is later than the replay time. kClosed: the log has ended.
  /// kError: strict reading stopped at a malformed line, or the file could not be read
  /// (reader().last_error() / read_failed() say which); every later call returns it again.
  CanStatus receive(CanFrame& out) override;
  /// Forwards to the output sink and returns its status; without one, counts and returns kOk.
  CanStatus send(const CanFrame& frame) override;

  /// The log time of the next frame to be delivered, reading ahead if needed; nullopt at the
  /// end of the log (or when receive() would return kError). Lets a replay jump over gaps.
  std::optional<std::uint64_t> next_frame_time_us();

  const ReplayCounters& counters() const noexcept { return counters_; }
  const CandumpLogReader& reader() const noexcept { return *reader_; }
  /// The interface name of the first frame read ahead for delivery (empty before that): what a
  /// replay writes on its output lines, learnt without reading the log twice (it may be a pipe).
  const std::string& first_interface() const noexcept { return first_interface_; }

 private:
  // Reads ahead to the next deliverable frame; returns its status (kOk: pending_ holds it).
  CanStatus fill();

  CandumpLogReader* reader_;
  ReplayOptions options_;
  CanBus* output_;
  std::uint64_t now_us_ = 0;
  bool have_pending_ = false;
  CanFrame pending_;
  std::string first_interface_;
  CanStatus end_status_ = CanStatus::kOk;  // kClosed / kError once the reader has nothing more
  ReplayCounters counters_;
};

}  // namespace wheelload::hal::candump_log
