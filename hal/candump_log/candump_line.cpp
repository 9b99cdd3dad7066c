#include "wheelload/hal/candump_log/candump_line.hpp"

#include <cstdio>
#include <cstring>
#include <limits>

#include "wheelload/common/text.hpp"

namespace wheelload::hal::candump_log {
namespace {

constexpr std::uint32_t kErrFlag = 0x20000000u;  // CAN_ERR_FLAG of <linux/can.h>
constexpr std::uint32_t kEffMask = 0x1FFFFFFFu;
constexpr std::uint32_t kSffMask = 0x7FFu;
constexpr std::uint8_t kFdBrs = 0x01;  // CANFD_BRS of <linux/can.h>

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f' || c == '\r'; }

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool all_hex(std::string_view s) {
  for (char c : s) {
    if (hex_value(c) < 0) return false;
  }
  return true;
}

// Cut and escaped: a field of a corrupt log may be megabytes of binary.
std::string quoted(std::string_view s) { return "'" + common::printable_excerpt(s) + "'"; }

// Splits off the next blank-separated field of `rest`.
std::string_view next_field(std::string_view& rest) {
  std::size_t i = 0;
  while (i < rest.size() && is_blank(rest[i])) ++i;
  std::size_t j = i;
  while (j < rest.size() && !is_blank(rest[j])) ++j;
  const std::string_view field = rest.substr(i, j - i);
  rest.remove_prefix(j);
  return field;
}

// Parses "(seconds.fraction)" into microseconds. Returns false with `why` set on failure.
bool parse_timestamp(std::string_view field, std::uint64_t& out_us, const char*& why) {
  why = "expected (seconds.microseconds)";
  if (field.size() < 4 || field.front() != '(' || field.back() != ')') return false;
  const std::string_view inner = field.substr(1, field.size() - 2);
  const std::size_t dot = inner.find('.');
  if (dot == std::string_view::npos || dot == 0 || dot + 1 == inner.size()) return false;
  const std::string_view secs = inner.substr(0, dot);
  const std::string_view frac = inner.substr(dot + 1);
  std::uint64_t s = 0;
  for (char c : secs) {
    if (c < '0' || c > '9') return false;
    if (s > (std::numeric_limits<std::uint64_t>::max() - 9) / 10) {
      why = "out of range";
      return false;
    }
    s = s * 10 + static_cast<std::uint64_t>(c - '0');
  }
  if (frac.size() > 9) {
    why = "more than 9 digits after the point";
    return false;
  }
  std::uint64_t f = 0;
  std::size_t digits = 0;
  for (char c : frac) {
    if (c < '0' || c > '9') return false;
    // Digits beyond the sixth are below a microsecond: cut, as the log's own resolution is.
    if (digits < 6) f = f * 10 + static_cast<std::uint64_t>(c - '0');
    ++digits;
  }
  for (; digits < 6; ++digits) f *= 10;
  const std::uint64_t max = std::numeric_limits<std::uint64_t>::max();
  if (s > (max - f) / 1000000u) {
    why = "out of range";
    return false;
  }
  out_us = s * 1000000u + f;
  return true;
}

// Parses hex byte pairs (with optional '.' between pairs) of at most `max_bytes` into `out`.
// Returns the byte count, or -1 with `why` set.
int parse_data(std::string_view s, std::uint8_t* out, std::size_t max_bytes, std::string& why,
               const char* frame_kind) {
  std::size_t nibbles = 0;
  std::size_t bytes = 0;
  for (char c : s) {
    if (c == '.' && nibbles % 2 == 0) continue;
    if (hex_value(c) < 0) {
      why = "not a hex digit";
      return -1;
    }
    ++nibbles;
  }
  if (nibbles % 2 != 0) {
    why = "odd number of hex digits";
    return -1;
  }
  if (nibbles / 2 > max_bytes) {
    why = std::to_string(nibbles / 2) + " bytes, a " + frame_kind + " holds at most " +
          std::to_string(max_bytes);
    return -1;
  }
  int hi = -1;
  for (char c : s) {
    if (c == '.') continue;
    const int v = hex_value(c);
    if (hi < 0) {
      hi = v;
    } else {
      out[bytes++] = static_cast<std::uint8_t>(hi * 16 + v);
      hi = -1;
    }
  }
  return static_cast<int>(bytes);
}

const char kHexUpper[] = "0123456789ABCDEF";

}  // namespace

CandumpLineKind parse_candump_line(std::string_view line, CandumpRecord& out,
                                   CandumpLineError& error, const CandumpLocation& where) {
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.remove_suffix(1);
  std::size_t first = 0;
  while (first < line.size() && is_blank(line[first])) ++first;
  if (first == line.size()) return CandumpLineKind::kBlank;
  if (line[first] != '(') return CandumpLineKind::kComment;

  auto fail = [&](CandumpError kind, const std::string& what) {
    error.kind = kind;
    error.line_number = where.line_number;
    error.message = std::string(where.source) + ":" + std::to_string(where.line_number) + ": " + what;
    return CandumpLineKind::kMalformed;
  };

  std::string_view rest = line.substr(first);
  const std::string_view ts_field = next_field(rest);
  CandumpRecord rec;
  const char* why = "";
  if (!parse_timestamp(ts_field, rec.timestamp_us, why)) {
    return fail(CandumpError::kBadTimestamp, "bad timestamp " + quoted(ts_field) + ": " + why);
  }
  rec.interface = next_field(rest);
  if (rec.interface.empty()) {
    return fail(CandumpError::kMissingInterface, "no interface name after the timestamp");
  }
  const std::string_view frame_field = next_field(rest);
  if (frame_field.empty()) {
    return fail(CandumpError::kMissingFrame, "no frame after interface " + quoted(rec.interface));
  }
  const std::string_view marker = next_field(rest);
  if (!marker.empty()) {
    const std::string_view more = next_field(rest);
    if ((marker != "R" && marker != "T") || !more.empty()) {
      return fail(CandumpError::kTrailingText,
                  "unexpected text " + quoted(marker) +
                      " after the frame (only a direction marker R or T may follow it)");
    }
  }

  const std::size_t hash = frame_field.find('#');
  if (hash == std::string_view::npos) {
    return fail(CandumpError::kBadFrame, "bad frame " + quoted(frame_field) + ": no '#' after the id");
  }
  const std::string_view id_text = frame_field.substr(0, hash);
  std::string_view body = frame_field.substr(hash + 1);
  if (id_text.empty()) return fail(CandumpError::kBadId, "bad id '' in " + quoted(frame_field) + ": no hex digits");
  if (!all_hex(id_text)) return fail(CandumpError::kBadId, "bad id " + quoted(id_text) + ": not a hex digit");
  if (id_text.size() > 8) {
    return fail(CandumpError::kBadId, "bad id " + quoted(id_text) + ": more than 8 hex digits");
  }
  std::uint32_t id = 0;
  for (char c : id_text) id = id * 16u + static_cast<std::uint32_t>(hex_value(c));

  CanFrame& f = rec.frame;
  f.timestamp_us = rec.timestamp_us;
  if (id_text.size() <= 3) {
    if (id > kSffMask) {
      return fail(CandumpError::kBadId,
                  "bad id " + quoted(id_text) + ": a standard (1-3 digit) id is at most 7FF");
    }
    f.extended = false;
    f.id = id;
  } else if ((id & ~(kEffMask | kErrFlag)) != 0) {
    return fail(CandumpError::kBadId,
                "bad id " + quoted(id_text) +
                    ": an extended (4-8 digit) id is at most 1FFFFFFF (20000000 added marks an "
                    "error frame)");
  } else if ((id & kErrFlag) != 0) {
    f.error = true;
    f.extended = false;
    f.id = id & kEffMask;
  } else {
    f.extended = true;
    f.id = id;
  }

  if (!body.empty() && (body[0] == 'R' || body[0] == 'r')) {
    if (f.error) {
      return fail(CandumpError::kBadFrame,
                  "bad frame " + quoted(frame_field) + ": an error frame cannot be a remote frame");
    }
    const std::string_view dlc_text = body.substr(1);
    if (dlc_text.size() > 1 || (dlc_text.size() == 1 && (dlc_text[0] < '0' || dlc_text[0] > '8'))) {
      return fail(CandumpError::kBadRemote,
                  "bad remote frame " + quoted(frame_field) + ": R may only be followed by one DLC digit 0-8");
    }
    f.remote = true;
    f.dlc = dlc_text.empty() ? 0 : static_cast<std::uint8_t>(dlc_text[0] - '0');
  } else if (!body.empty() && body[0] == '#') {
    if (f.error) {
      return fail(CandumpError::kBadFrame,
                  "bad frame " + quoted(frame_field) + ": an error frame cannot be a CAN FD frame");
    }
    if (body.size() < 2 || hex_value(body[1]) < 0) {
      return fail(CandumpError::kBadFdFlags,
                  "bad CAN FD frame " + quoted(frame_field) + ": ## must be followed by one hex flags digit");
    }
    rec.fd = true;
    rec.fd_flags = static_cast<std::uint8_t>(hex_value(body[1]));
    const std::string_view data_text = body.substr(2);
    std::string data_why;
    const int n = parse_data(data_text, f.data, kCanFdMaxLength, data_why, "CAN FD frame");
    if (n < 0) return fail(CandumpError::kBadData, "bad data " + quoted(data_text) + ": " + data_why);
    if (!is_fd_length(static_cast<std::uint8_t>(n))) {
      return fail(CandumpError::kBadData,
                  "bad data " + quoted(data_text) + ": " + std::to_string(n) +
                      " bytes is not a CAN FD length (0-8, 12, 16, 20, 24, 32, 48 or 64)");
    }
    f.fd = true;
    f.brs = (rec.fd_flags & kFdBrs) != 0;
    f.dlc = static_cast<std::uint8_t>(n);
  } else {
    std::string_view data_text = body;
    const std::size_t underscore = body.find('_');
    if (underscore != std::string_view::npos) {
      // can-utils' len8_dlc: 8 bytes on the wire with a DLC code of 9..15.
      const std::string_view raw_dlc = body.substr(underscore + 1);
      data_text = body.substr(0, underscore);
      std::size_t hex_digits = 0;
      for (char c : data_text) hex_digits += c == '.' ? 0u : 1u;
      if (raw_dlc.size() != 1 || hex_value(raw_dlc[0]) < 9 || hex_digits != 16 || !all_hex(raw_dlc)) {
        return fail(CandumpError::kBadData,
                    "bad data " + quoted(body) + ": a raw DLC _9.._F may only follow exactly 8 data bytes");
      }
    }
    std::string data_why;
    const int n = parse_data(data_text, f.data, 8, data_why, "classic CAN frame");
    if (n < 0) return fail(CandumpError::kBadData, "bad data " + quoted(data_text) + ": " + data_why);
    f.dlc = static_cast<std::uint8_t>(n);
  }
  out = rec;
  return CandumpLineKind::kFrame;
}

std::size_t format_candump_line(const CanFrame& frame, std::string_view interface,
                                std::uint64_t timestamp_us, char* buf, std::size_t size) noexcept {
  if (interface.empty()) return 0;
  if (frame.fd) {
    if (!is_fd_length(frame.dlc) || frame.remote || frame.error) return 0;
  } else if (frame.dlc > 8 || frame.brs) {
    return 0;
  }
  for (char c : interface) {
    if (is_blank(c) || c == '\n') return 0;
  }
  std::uint32_t printed_id;
  int id_digits;
  if (frame.error) {
    if (frame.id > kEffMask) return 0;
    printed_id = frame.id | kErrFlag;
    id_digits = 8;
  } else if (frame.extended) {
    if (frame.id > kEffMask) return 0;
    printed_id = frame.id;
    id_digits = 8;
  } else {
    if (frame.id > kSffMask) return 0;
    printed_id = frame.id;
    id_digits = 3;
  }
  char stamp[48];
  const int stamp_len = std::snprintf(stamp, sizeof stamp, "(%010llu.%06llu) ",
                                      static_cast<unsigned long long>(timestamp_us / 1000000u),
                                      static_cast<unsigned long long>(timestamp_us % 1000000u));
  const bool remote = frame.remote && !frame.error;
  const std::size_t body_len = remote ? (frame.dlc > 0 ? 2u : 1u) : 2u * frame.dlc + (frame.fd ? 2u : 0u);
  const std::size_t total = static_cast<std::size_t>(stamp_len) + interface.size() + 1 +
                            static_cast<std::size_t>(id_digits) + 1 + body_len + 1;
  if (stamp_len <= 0 || total > size) return 0;

  char* p = buf;
  std::memcpy(p, stamp, static_cast<std::size_t>(stamp_len));
  p += stamp_len;
  std::memcpy(p, interface.data(), interface.size());
  p += interface.size();
  *p++ = ' ';
  for (int d = id_digits - 1; d >= 0; --d) *p++ = kHexUpper[(printed_id >> (4 * d)) & 0xFu];
  *p++ = '#';
  if (frame.fd) {
    *p++ = '#';
    *p++ = frame.brs ? '1' : '0';
  }
  if (remote) {
    *p++ = 'R';
    if (frame.dlc > 0) *p++ = static_cast<char>('0' + frame.dlc);
  } else {
    for (std::uint8_t i = 0; i < frame.dlc; ++i) {
      *p++ = kHexUpper[frame.data[i] >> 4];
      *p++ = kHexUpper[frame.data[i] & 0xFu];
    }
  }
  *p++ = '\n';
  return static_cast<std::size_t>(p - buf);
}

std::string candump_line(const CanFrame& frame, std::string_view interface,
                         std::uint64_t timestamp_us) {
  std::string line(kCandumpLineMax + interface.size(), '\0');
  line.resize(format_candump_line(frame, interface, timestamp_us, line.data(), line.size()));
  return line;
}

}  // namespace wheelload::hal::candump_log
