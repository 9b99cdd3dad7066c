#pragma once
/// CandumpLogReader: reads a candump -l log line by line (rules in candump_line.hpp), reporting
/// each malformed line and going on after it (strict mode stops at the first). Timestamps are
/// passed through as they are, out of order or repeated: the replay decides what to do.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <istream>
#include <string>
#include <vector>

#include "wheelload/hal/candump_log/candump_line.hpp"

namespace wheelload::hal::candump_log {

struct CandumpReaderOptions {
  /// Stop at the first malformed line: next() returns kMalformed for it and kEnd from then on.
  bool strict = false;
  /// A last line without a newline is taken as cut off mid-write (a killed candump, a copy
  /// stopped short) and reported as kTruncated even if what is left parses, because a cut
  /// through the data field still looks like a valid shorter frame. Set this to read such a
  /// line as a frame when it parses (hand-written files without a final newline).
  bool accept_unterminated_last_line = false;
  /// At most this many errors are kept in errors() (all are counted).
  std::size_t max_kept_errors = 100;
};

/// Line counts since the start of the input.
struct CandumpReaderCounters {
  std::uint64_t lines = 0;          ///< lines read, of every kind
  std::uint64_t frames = 0;         ///< frame lines returned by next(), FD ones included
  std::uint64_t comments = 0;       ///< lines not starting with '('
  std::uint64_t blank_lines = 0;
  std::uint64_t malformed = 0;      ///< malformed lines (truncated last line included)
  std::uint64_t fd_frames = 0;      ///< CAN FD frames (`##`)
  std::uint64_t remote_frames = 0;  ///< `#R` frames
  std::uint64_t error_frames = 0;   ///< frames with CAN_ERR_FLAG
};

class CandumpLogReader {
 public:
  enum class Next : std::uint8_t {
    kFrame,      ///< `out` holds the next frame line (classic, remote, error or FD)
    kMalformed,  ///< the next frame line is malformed: last_error() says why
    kEnd,        ///< end of input (or, in strict mode, after the first malformed line)
  };

  /// Reads the file at `path`. Throws std::runtime_error when it cannot be opened.
  explicit CandumpLogReader(const std::string& path, const CandumpReaderOptions& options = {});
  /// Reads `in`, which must outlive the reader; `source_name` names it in error messages.
  explicit CandumpLogReader(std::istream& in, std::string source_name = "<stream>",
                            const CandumpReaderOptions& options = {});
  CandumpLogReader(const CandumpLogReader&) = delete;
  CandumpLogReader& operator=(const CandumpLogReader&) = delete;

  /// Skips comment and blank lines up to the next frame line. On kFrame, out.interface points
  /// into the reader's line buffer: valid until the next call.
  Next next(CandumpRecord& out);

  /// The last malformed line seen (kind kNone before any).
  const CandumpLineError& last_error() const noexcept { return last_error_; }
  /// The first options.max_kept_errors malformed lines, in order.
  const std::vector<CandumpLineError>& errors() const noexcept { return errors_; }
  const CandumpReaderCounters& counters() const noexcept { return counters_; }
  /// True once strict mode has stopped at a malformed line.
  bool stopped_on_error() const noexcept { return stopped_; }
  /// True when the input could not be read (an I/O error, not the end of the file).
  bool read_failed() const noexcept { return read_failed_; }
  const std::string& source_name() const noexcept { return source_; }

 private:
  void record_error(const CandumpLineError& error);

  std::ifstream file_;
  std::istream* in_;
  std::string source_;
  CandumpReaderOptions options_;
  std::string line_;  // reused: no allocation once it holds the longest line
  std::size_t line_number_ = 0;
  bool done_ = false;
  bool stopped_ = false;
  bool read_failed_ = false;
  CandumpLineError last_error_;
  std::vector<CandumpLineError> errors_;
  CandumpReaderCounters counters_;
};

}  // namespace wheelload::hal::candump_log
