#include "wheelload/hal/candump_log/candump_log_writer.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace wheelload::hal::candump_log {
namespace {

constexpr std::size_t kMaxInterfaceName = 64;

std::string checked_interface(std::string name) {
  bool ok = !name.empty() && name.size() <= kMaxInterfaceName;
  for (char c : name) ok = ok && c != ' ' && c != '\t' && c != '\r' && c != '\n' && c != '\v' && c != '\f';
  if (!ok) {
    throw std::invalid_argument("CandumpLogWriter: interface name '" + name +
                                "' must be 1 to 64 characters without blanks");
  }
  return name;
}

}  // namespace

CandumpLogWriter::CandumpLogWriter(std::ostream& out, std::string interface)
    : out_(&out), interface_(checked_interface(std::move(interface))),
      line_buf_(kCandumpLineMax + interface_.size(), '\0') {}

CandumpLogWriter::CandumpLogWriter(const std::string& path, std::string interface,
                                   CandumpFileMode mode, std::size_t flush_every_lines)
    : out_(&file_), interface_(checked_interface(std::move(interface))),
      line_buf_(kCandumpLineMax + interface_.size(), '\0'), final_path_(path),
      writing_path_(mode == CandumpFileMode::kAtomic ? path + ".partial" : path), mode_(mode),
      flush_every_lines_(mode == CandumpFileMode::kStreaming ? flush_every_lines : 0) {
  file_.open(writing_path_, std::ios::out | std::ios::trunc | std::ios::binary);
  if (!file_.is_open()) {
    throw std::runtime_error("cannot create candump log '" + writing_path_ + "': " + std::strerror(errno));
  }
}

CandumpLogWriter::~CandumpLogWriter() { close(); }

void CandumpLogWriter::set_interface(std::string interface) {
  interface_ = checked_interface(std::move(interface));
  if (line_buf_.size() < kCandumpLineMax + interface_.size()) line_buf_.resize(kCandumpLineMax + interface_.size(), '\0');
}

CanStatus CandumpLogWriter::send(const CanFrame& frame) {
  if (closed_) return CanStatus::kClosed;
  const std::uint64_t stamp_us = frame.timestamp_us != 0 ? frame.timestamp_us : now_us_;
  const std::size_t n = format_candump_line(frame, interface_, stamp_us, line_buf_.data(), line_buf_.size());
  if (n == 0) {
    ++counters_.invalid_frames;
    return CanStatus::kError;
  }
  out_->write(line_buf_.data(), static_cast<std::streamsize>(n));
  if (flush_every_lines_ != 0 && ++since_flush_ >= flush_every_lines_) {
    since_flush_ = 0;
    out_->flush();
  }
  if (!*out_) {
    ++counters_.write_errors;
    return CanStatus::kError;
  }
  ++counters_.lines_written;
  return CanStatus::kOk;
}

CanStatus CandumpLogWriter::receive(CanFrame& /*out*/) { return CanStatus::kEmpty; }

bool CandumpLogWriter::close() {
  if (closed_) return close_ok_;
  closed_ = true;
  out_->flush();
  bool ok = static_cast<bool>(*out_) && counters_.write_errors == 0;
  if (file_.is_open()) {
    file_.close();
    ok = ok && !file_.fail();
  }
  if (!ok) {
    last_error_ = "writing candump log '" + (writing_path_.empty() ? std::string("<stream>") : writing_path_) +
                  "' failed";
    close_ok_ = false;
    return false;
  }
  if (mode_ == CandumpFileMode::kAtomic && !final_path_.empty()) {
    if (std::rename(writing_path_.c_str(), final_path_.c_str()) != 0) {
      last_error_ = "cannot rename '" + writing_path_ + "' to '" + final_path_ + "': " + std::strerror(errno);
      close_ok_ = false;
      return false;
    }
  }
  return true;
}

}  // namespace wheelload::hal::candump_log
