#include "wheelload/hal/candump_log/candump_log_reader.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace wheelload::hal::candump_log {
namespace {

std::string excerpt(const std::string& line) {
  constexpr std::size_t kMax = 60;
  std::string s = line;
  while (!s.empty() && s.back() == '\r') s.pop_back();
  if (s.size() > kMax) s = s.substr(0, kMax) + "...";
  return "'" + s + "'";
}

}  // namespace

CandumpLogReader::CandumpLogReader(const std::string& path, const CandumpReaderOptions& options)
    : file_(path), in_(&file_), source_(path), options_(options) {
  if (!file_.is_open()) {
    throw std::runtime_error("cannot open candump log '" + path + "': " + std::strerror(errno));
  }
}

CandumpLogReader::CandumpLogReader(std::istream& in, std::string source_name,
                                   const CandumpReaderOptions& options)
    : in_(&in), source_(std::move(source_name)), options_(options) {}

void CandumpLogReader::record_error(const CandumpLineError& error) {
  ++counters_.malformed;
  last_error_ = error;
  if (errors_.size() < options_.max_kept_errors) errors_.push_back(error);
}

CandumpLogReader::Next CandumpLogReader::next(CandumpRecord& out) {
  while (!done_) {
    if (!std::getline(*in_, line_)) {
      read_failed_ = in_->bad();
      done_ = true;
      break;
    }
    // getline sets eofbit only when the input ended before a '\n': the line was not finished.
    const bool terminated = !in_->eof();
    ++line_number_;
    ++counters_.lines;

    CandumpLineError error;
    CandumpRecord record;
    CandumpLineKind kind = parse_candump_line(line_, record, error, {source_, line_number_});
    if (!terminated && (kind == CandumpLineKind::kMalformed ||
                        (kind == CandumpLineKind::kFrame && !options_.accept_unterminated_last_line))) {
      const std::string prefix = source_ + ":" + std::to_string(line_number_) + ": ";
      std::string why = kind == CandumpLineKind::kMalformed ? error.message.substr(prefix.size())
                                                             : excerpt(line_);
      error.kind = CandumpError::kTruncated;
      error.line_number = line_number_;
      error.message = prefix + "truncated last line (no newline at the end of the input): " + why;
      kind = CandumpLineKind::kMalformed;
    }

    switch (kind) {
      case CandumpLineKind::kBlank:
        ++counters_.blank_lines;
        break;
      case CandumpLineKind::kComment:
        ++counters_.comments;
        break;
      case CandumpLineKind::kMalformed:
        record_error(error);
        if (options_.strict) {
          stopped_ = true;
          done_ = true;
        }
        return Next::kMalformed;
      case CandumpLineKind::kFrame:
        ++counters_.frames;
        if (record.fd) ++counters_.fd_frames;
        if (record.frame.remote) ++counters_.remote_frames;
        if (record.frame.error) ++counters_.error_frames;
        out = record;
        return Next::kFrame;
    }
  }
  return Next::kEnd;
}

}  // namespace wheelload::hal::candump_log
