#pragma once
/// One line of a `candump -l` log (can-utils; `candump -L` prints the same to stdout):
///
///     (1436509052.249713) vcan0 18FEEA17#0102030405060708
///
/// - `(seconds.fraction)`: receive time since the Unix epoch. candump writes 6 fraction digits
///   (microseconds); 1 to 9 digits are read here as a decimal fraction, cut to microseconds.
/// - the interface name: any run of non-blank characters (candump pads names to a common width
///   with leading blanks when it logs several interfaces: any run of blanks separates fields).
/// - the frame: `ID#DATA`. ID is hex; 1-3 digits are a standard 11-bit id (at most 7FF), 4-8
///   digits an extended 29-bit one (python-can's rule; candump writes exactly 3 or 8). An 8-digit
///   ID with the CAN_ERR_FLAG bit 0x20000000 is an error frame (`20000080#...`); the bits
///   0xC0000000 never appear. DATA is 0-8 bytes as hex pairs, either case; a '.' between pairs
///   is allowed (canplayer accepts it). `#R` is a remote frame, optionally followed by its DLC
///   digit 0-8 (`#R3`). After exactly 8 data bytes, `_X` (X = 9..F) is a raw DLC above 8 as
///   newer can-utils write it: read, dlc stays 8. `##<flags><data>` is a CAN FD frame: one hex
///   flags digit (CANFD_BRS 1, CANFD_ESI 2; kernels from 6.0 also log CANFD_FDF 4) and a payload
///   of one of the FD lengths (hal::is_fd_length: 0-8, 12, 16, 20, 24, 32, 48, 64 bytes).
/// - an optional last field `R` or `T` (receive / transmit, written by candump -l -x) is
///   accepted and ignored.
/// A line whose first non-blank character is not '(' is a comment (canplayer ignores such
/// lines too); a line of only blanks is blank. A trailing '\r' (CRLF files) is ignored.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "wheelload/hal/can_bus.hpp"

namespace wheelload::hal::candump_log {

/// One frame line, parsed.
struct CandumpRecord {
  /// The line's time in microseconds since the Unix epoch (also in frame.timestamp_us).
  std::uint64_t timestamp_us = 0;
  /// The interface name; points into the parsed line (valid while that text lives).
  std::string_view interface;
  /// The frame. A CAN FD line gives fd=true, brs = flags & CANFD_BRS, dlc = its length (up to
  /// 64) and the whole payload. An error frame has error=true, extended=false and id = its error
  /// class bits (the id without CAN_ERR_FLAG, as <linux/can/error.h> defines them).
  CanFrame frame;
  bool fd = false;              ///< a CAN FD frame (`##`): the same as frame.fd
  std::uint8_t fd_flags = 0;    ///< FD only: the flags digit (CANFD_BRS 1, CANFD_ESI 2, CANFD_FDF 4)
};

/// What a line is.
enum class CandumpLineKind : std::uint8_t {
  kFrame,      ///< a frame line: the record is filled in
  kComment,    ///< first non-blank character is not '('
  kBlank,      ///< empty or only blanks
  kMalformed,  ///< starts with '(' but is not a valid frame line: the error is filled in
};

/// Why a frame line is malformed.
enum class CandumpError : std::uint8_t {
  kNone,
  kBadTimestamp,      ///< not `(digits.digits)`, or out of range
  kMissingInterface,  ///< nothing after the timestamp
  kMissingFrame,      ///< nothing after the interface name
  kBadFrame,          ///< no '#' in the frame field, or an error frame marked remote / FD
  kBadId,             ///< empty, not hex, too long, or out of range
  kBadData,           ///< not hex, odd digit count, more bytes than the frame type holds, or
                      ///< an FD payload length that is not a CAN FD length (9, 13, ...)
  kBadRemote,         ///< `#R` followed by something other than one DLC digit 0-8
  kBadFdFlags,        ///< `##` not followed by a hex flags digit
  kTrailingText,      ///< more fields after the frame than an `R` / `T` direction marker
  kTruncated,         ///< the file's last line has no newline: cut off mid-write (reader only)
};

/// A malformed line: the kind and a message naming the place, e.g.
/// "bus.log:17: bad data '0102G3': not a hex digit".
struct CandumpLineError {
  CandumpError kind = CandumpError::kNone;
  std::size_t line_number = 0;
  std::string message;
};

/// Where a line comes from, for error messages only.
struct CandumpLocation {
  std::string_view source = "<input>";  ///< file name or stream description
  std::size_t line_number = 0;          ///< 1-based
};

/// Parses one line (without its '\n'; a trailing '\r' is ignored). kFrame fills `out`;
/// kMalformed fills `error` (its message prefixed with "source:line: "); kComment and kBlank
/// touch neither. Does not allocate except for the error message.
CandumpLineKind parse_candump_line(std::string_view line, CandumpRecord& out,
                                   CandumpLineError& error, const CandumpLocation& where = {});

/// Room for any line format_candump_line() writes, apart from the interface name (add its
/// length): a 64-byte extended CAN FD frame with its 20-character timestamp, '\n' included.
constexpr std::size_t kCandumpLineMax = 176;

/// Writes `frame` as one candump -l line, `(%010llu.%06llu) IFNAME ID#DATA\n`, into `buf`: ID as
/// 3 (standard) or 8 (extended, and error frames with CAN_ERR_FLAG 0x20000000 set) uppercase hex
/// digits, data as uppercase hex pairs, a remote frame as `#R` followed by its DLC digit when
/// dlc > 0 (as can-utils' candump does), a CAN FD frame as `ID##<flags><DATA>` with flags 1
/// (CANFD_BRS) when brs, else 0; `timestamp_us` is microseconds since the Unix epoch.
/// Returns the number of characters written (no NUL added), or 0 when the frame is invalid
/// (a classic dlc > 8 or brs set, an FD length not is_fd_length(), an FD remote or error
/// frame, standard id > 0x7FF, extended id > 0x1FFFFFFF), the interface name is empty or holds
/// a blank, or `size` is too small. Does not allocate.
std::size_t format_candump_line(const CanFrame& frame, std::string_view interface,
                                std::uint64_t timestamp_us, char* buf, std::size_t size) noexcept;

/// The same as a string (empty when invalid). Allocates: for tests and tools.
std::string candump_line(const CanFrame& frame, std::string_view interface,
                         std::uint64_t timestamp_us);

}  // namespace wheelload::hal::candump_log
