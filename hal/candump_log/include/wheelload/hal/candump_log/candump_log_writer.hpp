#pragma once
/// CandumpLogWriter: a hal::CanBus whose send() appends each frame to a log in exactly the
/// format of `candump -l` (see format_candump_line() in candump_line.hpp), so that can-utils'
/// canplayer, python-can and CandumpLogReader read it back.
///
/// Writing to a file path, the caller picks one of two modes, because neither suits every use:
/// - kAtomic: the log is written to "<path>.partial" and renamed to <path> by close() or the
///   destructor, so <path> is either absent or complete: a program killed mid-way leaves only
///   the .partial file. For logs that something else consumes whole (simulator output, test
///   fixtures, converted logs).
/// - kStreaming: lines go straight to <path> (flushed every flush_every_lines lines and on
///   close), so a long recording survives a crash up to the last flush; a line cut off mid-write
///   is then the file's last line without a newline, which CandumpLogReader reports as
///   truncated. For recordings of a live bus.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <ostream>
#include <string>

#include "wheelload/hal/can_bus.hpp"
#include "wheelload/hal/candump_log/candump_line.hpp"

namespace wheelload::hal::candump_log {

enum class CandumpFileMode : std::uint8_t { kAtomic, kStreaming };

struct CandumpWriterCounters {
  std::uint64_t lines_written = 0;   ///< send() == kOk
  std::uint64_t invalid_frames = 0;  ///< send() refused the frame (dlc > 8, id out of range)
  std::uint64_t write_errors = 0;    ///< the stream failed; the line may be lost
};

class CandumpLogWriter final : public CanBus {
 public:
  /// Writes to `out`, which must outlive the writer; `interface` is the name written on every
  /// line (e.g. "vcan0"; 1 to 64 characters, no blanks: else std::invalid_argument).
  CandumpLogWriter(std::ostream& out, std::string interface);
  /// Writes to the file `path` in `mode` (see the header comment). Throws std::runtime_error
  /// when the file cannot be created. kStreaming flushes after every `flush_every_lines` lines
  /// (1: every line, 0: only on close); kAtomic ignores it.
  CandumpLogWriter(const std::string& path, std::string interface, CandumpFileMode mode,
                   std::size_t flush_every_lines = 100);
  /// Changes the interface name written on the lines from now on (checked as in the
  /// constructor; throws std::invalid_argument). For a caller that learns the name from its
  /// input only once the input is being read (wheelload-replay reads its log once, as a stream).
  void set_interface(std::string interface);
  /// Calls close() (errors are dropped: call close() to see them).
  ~CandumpLogWriter() override;
  CandumpLogWriter(const CandumpLogWriter&) = delete;
  CandumpLogWriter& operator=(const CandumpLogWriter&) = delete;

  /// The time, in microseconds since the Unix epoch, written for frames whose timestamp_us is 0.
  void set_time_us(std::uint64_t now_us) noexcept { now_us_ = now_us; }

  /// Appends one line, stamped with frame.timestamp_us, or with the set_time_us() time when that
  /// is 0. kOk: written (to the stream's buffer). kError: the frame is invalid (dlc > 8,
  /// standard id > 0x7FF, extended id > 0x1FFFFFFF) or the stream failed. kClosed: after close().
  /// Error frames are written with CAN_ERR_FLAG, as candump does.
  CanStatus send(const CanFrame& frame) override;
  /// A writer has nothing to receive: always kEmpty.
  CanStatus receive(CanFrame& out) override;

  /// Flushes, closes the file and, in kAtomic mode, renames it into place. Returns false (with
  /// a message in last_error()) when writing, closing or renaming failed; a failed atomic log
  /// is left as <path>.partial. Later calls do nothing and return the same result.
  bool close();

  const CandumpWriterCounters& counters() const noexcept { return counters_; }
  const std::string& last_error() const noexcept { return last_error_; }
  /// The file being written (the .partial name in kAtomic mode); empty for a stream.
  const std::string& writing_path() const noexcept { return writing_path_; }

 private:
  std::ofstream file_;
  std::ostream* out_;
  std::string interface_;
  std::string line_buf_;  // sized once: send() does not allocate
  std::string final_path_;
  std::string writing_path_;
  CandumpFileMode mode_ = CandumpFileMode::kStreaming;
  std::size_t flush_every_lines_ = 0;
  std::size_t since_flush_ = 0;
  std::uint64_t now_us_ = 0;
  bool closed_ = false;
  bool close_ok_ = true;
  std::string last_error_;
  CandumpWriterCounters counters_;
};

}  // namespace wheelload::hal::candump_log
