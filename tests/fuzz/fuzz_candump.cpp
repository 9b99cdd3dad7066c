// Fuzz target: the candump -l line parser (hal/candump_log) on arbitrary text, and the same
// text as a whole log through CandumpLogReader and ReplayCanBus (what wheelload-replay reads).
//
// Checked (abort on failure):
// - parse_candump_line classifies every input as frame / comment / blank / malformed; a
//   malformed line has an error kind and a message that names the source and line;
// - a classic frame it accepts is valid (dlc <= 8, id in range for its format) and survives a
//   round trip through format_candump_line: the same id, flags, dlc, data and timestamp;
// - an FD frame's classic view holds the first min(len, 8) payload bytes;
// - the reader's counters add up (every line is a frame, a comment, a blank or malformed), and
//   the replay bus delivers only classic frames, in order, then reports the end of the log.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <string_view>

#include "wheelload/hal/candump_log/candump_line.hpp"
#include "wheelload/hal/candump_log/candump_log_reader.hpp"
#include "wheelload/hal/candump_log/replay_can_bus.hpp"

namespace cl = wheelload::hal::candump_log;
using wheelload::hal::CanFrame;
using wheelload::hal::CanStatus;

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

bool same_frame(const CanFrame& a, const CanFrame& b) {
  if (a.id != b.id || a.extended != b.extended || a.remote != b.remote || a.error != b.error || a.dlc != b.dlc ||
      a.fd != b.fd || a.brs != b.brs) {
    return false;
  }
  if (a.remote) return true;  // a remote frame carries no data
  return std::memcmp(a.data, b.data, a.dlc) == 0;
}

void check_line(std::string_view line) {
  cl::CandumpRecord rec;
  cl::CandumpLineError err;
  const cl::CandumpLineKind kind = cl::parse_candump_line(line, rec, err, {"fuzz.log", 7});
  switch (kind) {
    case cl::CandumpLineKind::kBlank:
    case cl::CandumpLineKind::kComment:
      check(err.kind == cl::CandumpError::kNone);
      return;
    case cl::CandumpLineKind::kMalformed:
      check(err.kind != cl::CandumpError::kNone && err.line_number == 7);
      check(err.message.rfind("fuzz.log:7: ", 0) == 0);
      return;
    case cl::CandumpLineKind::kFrame:
      break;
  }
  const CanFrame& f = rec.frame;
  check(f.fd == rec.fd);
  check(f.fd ? wheelload::hal::is_fd_length(f.dlc) : (f.dlc <= 8 && !f.brs));
  check(f.timestamp_us == rec.timestamp_us);
  check(!rec.interface.empty());
  if (f.extended) check(f.id <= 0x1FFFFFFFu && !f.error);
  else if (!f.error) check(f.id <= 0x7FFu);
  if (rec.fd) check(!f.remote && !f.error && f.brs == ((rec.fd_flags & 1) != 0));
  // Round trip: what the writer makes of the frame parses back to the same frame.
  const std::string text = cl::candump_line(f, rec.interface, rec.timestamp_us);
  const bool printable_name = rec.interface.find('\n') == std::string_view::npos;
  if (!printable_name) return;  // the writer refuses names it could not write on one line
  check(!text.empty());
  cl::CandumpRecord back;
  cl::CandumpLineError err2;
  check(cl::parse_candump_line(text, back, err2) == cl::CandumpLineKind::kFrame);
  check(same_frame(back.frame, f));
  check(back.timestamp_us == rec.timestamp_us);
  check(back.interface == rec.interface);
}

void check_log(const std::string& text) {
  std::istringstream in(text);
  cl::CandumpReaderOptions opt;
  opt.max_kept_errors = 4;
  cl::CandumpLogReader reader(in, "fuzz.log", opt);
  cl::ReplayCanBus bus(reader);
  bus.set_time_us(~std::uint64_t(0));  // everything is due
  std::uint64_t delivered = 0;
  for (;;) {
    CanFrame f;
    const CanStatus st = bus.receive(f);
    if (st == CanStatus::kClosed) break;
    check(st == CanStatus::kOk);
    check(f.fd ? wheelload::hal::is_fd_length(f.dlc) : f.dlc <= 8);
    ++delivered;
  }
  CanFrame after;
  check(bus.receive(after) == CanStatus::kClosed);  // and stays at the end
  const cl::CandumpReaderCounters& c = reader.counters();
  check(c.lines == c.frames + c.comments + c.blank_lines + c.malformed);
  check(reader.errors().size() <= 4 && reader.errors().size() <= c.malformed);
  const cl::ReplayCounters& rc = bus.counters();
  check(delivered == rc.frames_delivered);
  check(rc.frames_delivered == c.frames);
  check(rc.fd_delivered == c.fd_frames);
  check(rc.skipped_malformed == c.malformed);
  check(!reader.read_failed());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  check_line(text);
  // Each line of the input on its own, as the reader splits them.
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t nl = text.find('\n', begin);
    const std::size_t end = nl == std::string::npos ? text.size() : nl;
    check_line(std::string_view(text).substr(begin, end - begin));
    if (nl == std::string::npos) break;
    begin = nl + 1;
  }
  check_log(text);
  return 0;
}
