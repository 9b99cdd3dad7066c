// candump -l logs: the line parser (every frame kind and every malformed-line kind with its
// line-numbered message), the reader (comments, blank lines, CRLF, truncated last line,
// counters, strict mode), the writer (candump's exact bytes, atomic and streaming files) and
// ReplayCanBus (frames released by log time, kClosed at the end).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "wheelload/hal/candump_log/candump_line.hpp"
#include "wheelload/hal/candump_log/candump_log_reader.hpp"
#include "wheelload/hal/candump_log/candump_log_writer.hpp"
#include "wheelload/hal/candump_log/replay_can_bus.hpp"

namespace hal = wheelload::hal;
namespace cl = wheelload::hal::candump_log;

namespace {

// `line` must outlive the record: its interface field points into the line.
cl::CandumpRecord parse_ok(std::string_view line) {
  cl::CandumpRecord rec;
  cl::CandumpLineError err;
  const cl::CandumpLineKind kind = cl::parse_candump_line(line, rec, err, {"t.log", 1});
  EXPECT_EQ(kind, cl::CandumpLineKind::kFrame) << line << ": " << err.message;
  return rec;
}

cl::CandumpLineError parse_bad(std::string_view line, std::size_t line_number = 17) {
  cl::CandumpRecord rec;
  cl::CandumpLineError err;
  const cl::CandumpLineKind kind = cl::parse_candump_line(line, rec, err, {"bus.log", line_number});
  EXPECT_EQ(kind, cl::CandumpLineKind::kMalformed) << line;
  EXPECT_EQ(err.line_number, line_number);
  return err;
}

hal::CanFrame make(std::uint32_t id, bool extended, std::uint8_t dlc, std::uint8_t first = 0,
                   bool remote = false) {
  hal::CanFrame f;
  f.id = id;
  f.extended = extended;
  f.remote = remote;
  f.dlc = dlc;
  if (!remote) {
    for (std::uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(first + 0x11 * i);
  }
  return f;
}

void expect_same(const hal::CanFrame& a, const hal::CanFrame& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.extended, b.extended);
  EXPECT_EQ(a.remote, b.remote);
  EXPECT_EQ(a.error, b.error);
  EXPECT_EQ(a.dlc, b.dlc);
  for (int i = 0; i < a.dlc && !a.remote; ++i) EXPECT_EQ(a.data[i], b.data[i]) << "byte " << i;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "wheelload_hal_candump_" + name;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The line parser

TEST(CandumpLine, ParsesAnExtendedJ1939Frame) {
  const cl::CandumpRecord r = parse_ok("(1436509052.249713) vcan0 18FEEA17#0102030405060708");
  EXPECT_EQ(r.timestamp_us, 1436509052249713u);
  EXPECT_EQ(r.frame.timestamp_us, 1436509052249713u);
  EXPECT_EQ(r.interface, "vcan0");
  EXPECT_TRUE(r.frame.extended);
  EXPECT_EQ(r.frame.id, 0x18FEEA17u);
  EXPECT_EQ(r.frame.dlc, 8);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(r.frame.data[i], i + 1);
  EXPECT_FALSE(r.fd || r.frame.remote || r.frame.error);
}

TEST(CandumpLine, ThreeDigitsAreStandardAndMoreAreExtended) {
  // python-can's rule: more than 3 hex digits make an extended id, whatever its value
  const cl::CandumpRecord std3 = parse_ok("(1.000000) can0 123#DEADBEEF");
  EXPECT_FALSE(std3.frame.extended);
  EXPECT_EQ(std3.frame.id, 0x123u);
  EXPECT_EQ(std3.frame.dlc, 4);
  const cl::CandumpRecord ext = parse_ok("(1.000000) can0 00000042#");
  EXPECT_TRUE(ext.frame.extended);
  EXPECT_EQ(ext.frame.id, 0x42u);
  EXPECT_EQ(ext.frame.dlc, 0);
  const cl::CandumpRecord ext4 = parse_ok("(1.000000) can0 0123#");
  EXPECT_TRUE(ext4.frame.extended);
  const cl::CandumpRecord short_id = parse_ok("(1.000000) can0 7#00");
  EXPECT_FALSE(short_id.frame.extended);
  EXPECT_EQ(short_id.frame.id, 7u);
}

TEST(CandumpLine, RemoteFramesWithAndWithoutDlc) {
  const cl::CandumpRecord r = parse_ok("(1.000000) can0 7FF#R");
  EXPECT_TRUE(r.frame.remote);
  EXPECT_EQ(r.frame.dlc, 0);
  const cl::CandumpRecord r3 = parse_ok("(1.000000) can0 18EAFF00#R3");
  EXPECT_TRUE(r3.frame.remote);
  EXPECT_TRUE(r3.frame.extended);
  EXPECT_EQ(r3.frame.dlc, 3);
  EXPECT_TRUE(parse_ok("(1.000000) can0 123#r").frame.remote);  // canplayer takes 'r' too
}

TEST(CandumpLine, ErrorFramesAreFlaggedWithTheirClass) {
  // candump prints an error frame's id with CAN_ERR_FLAG (0x20000000) as 8 digits
  const cl::CandumpRecord r = parse_ok("(1.000000) can0 20000080#0000000000000000");
  EXPECT_TRUE(r.frame.error);
  EXPECT_FALSE(r.frame.extended);
  EXPECT_EQ(r.frame.id, 0x80u);  // CAN_ERR_BUSERROR
  EXPECT_EQ(r.frame.dlc, 8);
}

TEST(CandumpLine, FdFramesCarryTheirWholePayloadAndFlags) {
  const cl::CandumpRecord r = parse_ok("(1.000000) can0 123##1112233445566778899AABBCC");
  EXPECT_TRUE(r.fd);
  EXPECT_TRUE(r.frame.fd);
  EXPECT_TRUE(r.frame.brs);  // flags 1: CANFD_BRS
  EXPECT_EQ(r.fd_flags, 1);
  EXPECT_EQ(r.frame.dlc, 12);
  EXPECT_FALSE(r.frame.extended);
  EXPECT_EQ(r.frame.data[0], 0x11);
  EXPECT_EQ(r.frame.data[11], 0xCC);
  // Flags 5 (BRS with the FDF bit kernels from 6.0 log), 2 (ESI only: no BRS)
  const cl::CandumpRecord empty = parse_ok("(1.000000) can0 18FEEA17##5");
  EXPECT_TRUE(empty.frame.fd);
  EXPECT_TRUE(empty.frame.brs);
  EXPECT_TRUE(empty.frame.extended);
  EXPECT_EQ(empty.frame.dlc, 0);
  const cl::CandumpRecord esi = parse_ok("(1.000000) can0 18FEEA17##20102");
  EXPECT_TRUE(esi.frame.fd);
  EXPECT_FALSE(esi.frame.brs);
  EXPECT_EQ(esi.fd_flags, 2);
  std::string sixty_four = "(1.000000) can0 123##0";
  for (int i = 0; i < 64; ++i) sixty_four += "A" + std::string(1, "0123456789ABCDEF"[i % 16]);
  const cl::CandumpRecord big = parse_ok(sixty_four);
  EXPECT_EQ(big.frame.dlc, 64);
  EXPECT_FALSE(big.frame.brs);
  EXPECT_EQ(big.frame.data[63], 0xAF);
  EXPECT_EQ(big.frame.data[40], 0xA8);
}

TEST(CandumpLine, FdLengthsThatNoDlcCodeHasAreMalformed) {
  // 9 bytes: CAN FD's DLC codes give 8, then 12
  std::string nine = "(1.000000) can0 123##1";
  for (int i = 0; i < 9; ++i) nine += "00";
  const cl::CandumpLineError e9 = parse_bad(nine);
  EXPECT_EQ(e9.kind, cl::CandumpError::kBadData);
  EXPECT_EQ(e9.message,
            "bus.log:17: bad data '000000000000000000': 9 bytes is not a CAN FD length (0-8, 12, 16, "
            "20, 24, 32, 48 or 64)");
  std::string sixty_five = "(1.000000) can0 123##1";
  for (int i = 0; i < 65; ++i) sixty_five += "00";
  cl::CandumpRecord rec;
  cl::CandumpLineError err;
  EXPECT_EQ(cl::parse_candump_line(sixty_five, rec, err, {"bus.log", 3}), cl::CandumpLineKind::kMalformed);
  EXPECT_NE(err.message.find("bus.log:3: bad data"), std::string::npos) << err.message;
  EXPECT_NE(err.message.find("65 bytes, a CAN FD frame holds at most 64"), std::string::npos) << err.message;
}

TEST(CandumpWriter, WritesFdFramesAsDoubleHashLinesThatReadBack) {
  hal::CanFrame f;
  f.id = 0x18FF1903u;
  f.extended = true;
  f.fd = true;
  f.brs = true;
  f.dlc = 12;
  for (int i = 0; i < 12; ++i) f.data[i] = static_cast<std::uint8_t>(0x10 + i);
  EXPECT_EQ(cl::candump_line(f, "vcan0", 1436509052249713u),
            "(1436509052.249713) vcan0 18FF1903##1101112131415161718191A1B\n");
  f.brs = false;
  f.extended = false;
  f.id = 0x123;
  f.dlc = 0;
  EXPECT_EQ(cl::candump_line(f, "can0", 1000000u), "(0000000001.000000) can0 123##0\n");
  // The longest line: 64 bytes on an extended id, in the documented buffer
  f.extended = true;
  f.id = 0x1FFFFFFFu;
  f.dlc = 64;
  for (int i = 0; i < 64; ++i) f.data[i] = static_cast<std::uint8_t>(255 - i);
  const std::string line = cl::candump_line(f, "vcan0", 9999999999999999u);
  ASSERT_FALSE(line.empty());
  EXPECT_LE(line.size(), cl::kCandumpLineMax + 5);
  const cl::CandumpRecord back = parse_ok(line.substr(0, line.size() - 1));
  EXPECT_TRUE(back.frame.fd);
  EXPECT_FALSE(back.frame.brs);
  EXPECT_EQ(back.frame.dlc, 64);
  EXPECT_EQ(back.frame.data[63], 192);
  // Invalid FD frames are refused, not cut: a length no DLC code has, a remote or error frame,
  // brs on a classic frame
  f.dlc = 13;
  EXPECT_EQ(cl::candump_line(f, "can0", 1), "");
  f.dlc = 8;
  f.remote = true;
  EXPECT_EQ(cl::candump_line(f, "can0", 1), "");
  f.remote = false;
  f.error = true;
  EXPECT_EQ(cl::candump_line(f, "can0", 1), "");
  hal::CanFrame classic;
  classic.brs = true;
  EXPECT_EQ(cl::candump_line(classic, "can0", 1), "");
}

TEST(CandumpLine, AcceptsWhatCanplayerAndCandumpVariantsWrite) {
  // lower-case hex, '.' between bytes, a raw DLC after 8 bytes, candump -x's direction marker,
  // padded interface names, leading blanks, CRLF, fewer fraction digits
  const cl::CandumpRecord lower = parse_ok("(1.000000) can0 18feea17#0a0b");
  EXPECT_EQ(lower.frame.id, 0x18FEEA17u);
  EXPECT_EQ(lower.frame.data[0], 0x0A);
  const cl::CandumpRecord dots = parse_ok("(1.000000) can0 123#11.22.33");
  EXPECT_EQ(dots.frame.dlc, 3);
  EXPECT_EQ(dots.frame.data[2], 0x33);
  EXPECT_EQ(parse_ok("(1.000000) can0 123#1122334455667788_E").frame.dlc, 8);
  EXPECT_EQ(parse_ok("(1797131343.541766) vcan0 123#R3 T").frame.dlc, 3);
  EXPECT_EQ(parse_ok("(1.000000)  can0\t123#01  R").interface, "can0");
  EXPECT_EQ(parse_ok("   (1.000000) can0 123#01\r").frame.dlc, 1);
  EXPECT_EQ(parse_ok("(12.5) can0 123#").timestamp_us, 12500000u);
  EXPECT_EQ(parse_ok("(12.123456789) can0 123#").timestamp_us, 12123456u);
}

TEST(CandumpLine, CommentsAndBlankLines) {
  cl::CandumpRecord rec;
  cl::CandumpLineError err;
  EXPECT_EQ(cl::parse_candump_line("# recorded on the test truck", rec, err), cl::CandumpLineKind::kComment);
  EXPECT_EQ(cl::parse_candump_line("  vcan0 123#01", rec, err), cl::CandumpLineKind::kComment);
  EXPECT_EQ(cl::parse_candump_line("", rec, err), cl::CandumpLineKind::kBlank);
  EXPECT_EQ(cl::parse_candump_line(" \t \r", rec, err), cl::CandumpLineKind::kBlank);
  EXPECT_EQ(err.kind, cl::CandumpError::kNone);
}

TEST(CandumpLine, EveryMalformedKindNamesTheLineAndTheProblem) {
  struct Case {
    const char* line;
    cl::CandumpError kind;
    const char* message;
  };
  const Case cases[] = {
      {"(1436509052.249713) vcan0 18FEEA17#0102G3", cl::CandumpError::kBadData,
       "bus.log:17: bad data '0102G3': not a hex digit"},
      {"(1436509052.249713) vcan0 18FEEA17#01023", cl::CandumpError::kBadData,
       "bus.log:17: bad data '01023': odd number of hex digits"},
      {"(1436509052.249713) vcan0 123#010203040506070809", cl::CandumpError::kBadData,
       "bus.log:17: bad data '010203040506070809': 9 bytes, a classic CAN frame holds at most 8"},
      {"(1436509052.249713) vcan0 123#0102_9", cl::CandumpError::kBadData,
       "bus.log:17: bad data '0102_9': a raw DLC _9.._F may only follow exactly 8 data bytes"},
      {"(1436509052.x) vcan0 123#01", cl::CandumpError::kBadTimestamp,
       "bus.log:17: bad timestamp '(1436509052.x)': expected (seconds.microseconds)"},
      {"(1436509052) vcan0 123#01", cl::CandumpError::kBadTimestamp,
       "bus.log:17: bad timestamp '(1436509052)': expected (seconds.microseconds)"},
      {"(1436509052.249713 vcan0 123#01", cl::CandumpError::kBadTimestamp,
       "bus.log:17: bad timestamp '(1436509052.249713': expected (seconds.microseconds)"},
      {"(99999999999999999999.000000) vcan0 123#01", cl::CandumpError::kBadTimestamp,
       "bus.log:17: bad timestamp '(99999999999999999999.000000)': out of range"},
      {"(1.0000000000) vcan0 123#01", cl::CandumpError::kBadTimestamp,
       "bus.log:17: bad timestamp '(1.0000000000)': more than 9 digits after the point"},
      {"(1436509052.249713)", cl::CandumpError::kMissingInterface,
       "bus.log:17: no interface name after the timestamp"},
      {"(1436509052.249713) vcan0  ", cl::CandumpError::kMissingFrame,
       "bus.log:17: no frame after interface 'vcan0'"},
      {"(1436509052.249713) vcan0 18FEEA17", cl::CandumpError::kBadFrame,
       "bus.log:17: bad frame '18FEEA17': no '#' after the id"},
      {"(1436509052.249713) vcan0 20000080#R", cl::CandumpError::kBadFrame,
       "bus.log:17: bad frame '20000080#R': an error frame cannot be a remote frame"},
      {"(1436509052.249713) vcan0 20000080##0", cl::CandumpError::kBadFrame,
       "bus.log:17: bad frame '20000080##0': an error frame cannot be a CAN FD frame"},
      {"(1436509052.249713) vcan0 #0102", cl::CandumpError::kBadId,
       "bus.log:17: bad id '' in '#0102': no hex digits"},
      {"(1436509052.249713) vcan0 18FEXA17#01", cl::CandumpError::kBadId,
       "bus.log:17: bad id '18FEXA17': not a hex digit"},
      {"(1436509052.249713) vcan0 118FEEA17#01", cl::CandumpError::kBadId,
       "bus.log:17: bad id '118FEEA17': more than 8 hex digits"},
      {"(1436509052.249713) vcan0 800#01", cl::CandumpError::kBadId,
       "bus.log:17: bad id '800': a standard (1-3 digit) id is at most 7FF"},
      {"(1436509052.249713) vcan0 98FEEA17#01", cl::CandumpError::kBadId,
       "bus.log:17: bad id '98FEEA17': an extended (4-8 digit) id is at most 1FFFFFFF (20000000 "
       "added marks an error frame)"},
      {"(1436509052.249713) vcan0 123#R9", cl::CandumpError::kBadRemote,
       "bus.log:17: bad remote frame '123#R9': R may only be followed by one DLC digit 0-8"},
      {"(1436509052.249713) vcan0 123#R12", cl::CandumpError::kBadRemote,
       "bus.log:17: bad remote frame '123#R12': R may only be followed by one DLC digit 0-8"},
      {"(1436509052.249713) vcan0 123##", cl::CandumpError::kBadFdFlags,
       "bus.log:17: bad CAN FD frame '123##': ## must be followed by one hex flags digit"},
      {"(1436509052.249713) vcan0 123##G11", cl::CandumpError::kBadFdFlags,
       "bus.log:17: bad CAN FD frame '123##G11': ## must be followed by one hex flags digit"},
      {"(1436509052.249713) vcan0 123##11122", cl::CandumpError::kNone, ""},  // valid: flags 1, 2 bytes
      {"(1436509052.249713) vcan0 123#01 extra", cl::CandumpError::kTrailingText,
       "bus.log:17: unexpected text 'extra' after the frame (only a direction marker R or T may "
       "follow it)"},
      {"(1436509052.249713) vcan0 123#01 T more", cl::CandumpError::kTrailingText,
       "bus.log:17: unexpected text 'T' after the frame (only a direction marker R or T may "
       "follow it)"},
  };
  for (const Case& c : cases) {
    if (c.kind == cl::CandumpError::kNone) {
      parse_ok(c.line);
      continue;
    }
    const cl::CandumpLineError err = parse_bad(c.line);
    EXPECT_EQ(err.kind, c.kind) << c.line;
    EXPECT_EQ(err.message, c.message);
  }
  std::string fd65 = "(1.000000) can0 123##0";
  for (int i = 0; i < 65; ++i) fd65 += "00";
  const cl::CandumpLineError fd_err = parse_bad(fd65, 3);
  EXPECT_EQ(fd_err.kind, cl::CandumpError::kBadData);
  EXPECT_NE(fd_err.message.find("bus.log:3: bad data '"), std::string::npos);
  EXPECT_NE(fd_err.message.find("': 65 bytes, a CAN FD frame holds at most 64"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// The writer's format

TEST(CandumpWriter, WritesCandumpsExactBytes) {
  // Lines captured from can-utils' candump -l (vcan0 in the project VM) for the same frames
  std::ostringstream out;
  cl::CandumpLogWriter writer(out, "vcan0");
  hal::CanFrame f = make(0x123, false, 0, 0, true);
  f.dlc = 3;
  f.timestamp_us = 1797131343541766u;
  EXPECT_EQ(writer.send(f), hal::CanStatus::kOk);
  f = make(0x123, false, 0, 0, true);
  f.timestamp_us = 1797131343576985u;
  writer.send(f);
  f = make(0x18FEEA17, true, 2);
  f.data[0] = 0x01;
  f.data[1] = 0x02;
  f.timestamp_us = 1797131343603291u;
  writer.send(f);
  f = make(0x7FF, false, 0);
  f.timestamp_us = 1797131343655380u;
  writer.send(f);
  EXPECT_EQ(out.str(),
            "(1797131343.541766) vcan0 123#R3\n"
            "(1797131343.576985) vcan0 123#R\n"
            "(1797131343.603291) vcan0 18FEEA17#0102\n"
            "(1797131343.655380) vcan0 7FF#\n");
}

TEST(CandumpWriter, PadsTheSecondsAndUsesUppercaseHex) {
  hal::CanFrame f = make(0xAB, false, 2);
  f.data[0] = 0xDE;
  f.data[1] = 0xAD;
  EXPECT_EQ(cl::candump_line(f, "can0", 1000001u), "(0000000001.000001) can0 0AB#DEAD\n");
  f = make(0x42, true, 0);
  EXPECT_EQ(cl::candump_line(f, "can0", 0), "(0000000000.000000) can0 00000042#\n");
  hal::CanFrame err = make(0x80, false, 8);
  err.error = true;
  EXPECT_EQ(cl::candump_line(err, "can0", 5), "(0000000000.000005) can0 20000080#0011223344556677\n");
}

TEST(CandumpWriter, StampsFromTheFrameOrFromTheInjectedTime) {
  std::ostringstream out;
  cl::CandumpLogWriter writer(out, "can0");
  writer.set_time_us(2000000u);
  hal::CanFrame f = make(0x100, false, 1);
  writer.send(f);  // timestamp_us 0: the injected time
  f.timestamp_us = 3000000u;
  writer.send(f);
  EXPECT_EQ(out.str(), "(0000000002.000000) can0 100#00\n(0000000003.000000) can0 100#00\n");
}

TEST(CandumpWriter, RefusesInvalidFramesAndNames) {
  std::ostringstream out;
  cl::CandumpLogWriter writer(out, "can0");
  hal::CanFrame f = make(0x800, false, 1);
  EXPECT_EQ(writer.send(f), hal::CanStatus::kError);
  f = make(0x20000000, true, 1);
  EXPECT_EQ(writer.send(f), hal::CanStatus::kError);
  f = make(0x100, false, 1);
  f.dlc = 9;
  EXPECT_EQ(writer.send(f), hal::CanStatus::kError);
  EXPECT_EQ(writer.counters().invalid_frames, 3u);
  EXPECT_EQ(out.str(), "");
  EXPECT_THROW(cl::CandumpLogWriter(out, "can 0"), std::invalid_argument);
  EXPECT_THROW(cl::CandumpLogWriter(out, ""), std::invalid_argument);
  hal::CanFrame got;
  EXPECT_EQ(writer.receive(got), hal::CanStatus::kEmpty);
  EXPECT_TRUE(writer.close());
  EXPECT_EQ(writer.send(make(0x100, false, 1)), hal::CanStatus::kClosed);
}

TEST(CandumpWriter, RoundTripsThroughTheReader) {
  // GIVEN standard, extended and remote frames with 0-8 bytes and an error frame
  std::vector<hal::CanFrame> frames;
  std::uint64_t t = 1436509052249713u;
  for (std::uint8_t dlc = 0; dlc <= 8; ++dlc) {
    frames.push_back(make(0x7FF - dlc, false, dlc, 0x0F));
    frames.push_back(make(0x18FEEA00u + dlc, true, dlc, 0xF0));
    frames.push_back(make(0x1FFFFFFFu - dlc, true, dlc, 0, true));
    frames.push_back(make(dlc, false, dlc, 0, true));
  }
  hal::CanFrame err = make(0x004, false, 8, 0x01);
  err.error = true;
  frames.push_back(err);
  for (hal::CanFrame& f : frames) f.timestamp_us = (t += 997);
  // WHEN they are written and read back
  std::stringstream log;
  {
    cl::CandumpLogWriter writer(log, "can1");
    for (const hal::CanFrame& f : frames) ASSERT_EQ(writer.send(f), hal::CanStatus::kOk);
  }
  cl::CandumpLogReader reader(log, "roundtrip");
  // THEN every frame comes back the same, with its timestamp and interface
  cl::CandumpRecord rec;
  for (const hal::CanFrame& f : frames) {
    ASSERT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kFrame) << reader.last_error().message;
    expect_same(rec.frame, f);
    EXPECT_EQ(rec.frame.timestamp_us, f.timestamp_us);
    EXPECT_EQ(rec.interface, "can1");
  }
  EXPECT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kEnd);
  EXPECT_EQ(reader.counters().frames, frames.size());
  EXPECT_EQ(reader.counters().remote_frames, 18u);
  EXPECT_EQ(reader.counters().error_frames, 1u);
  EXPECT_EQ(reader.counters().malformed, 0u);
}

// ---------------------------------------------------------------------------------------------
// The reader

TEST(CandumpReader, SkipsCommentsAndBlanksCountsEverythingAndGoesOnAfterErrors) {
  // GIVEN a log with comments, blank lines, CRLF endings, FD, remote, error and bad lines,
  // and timestamps that go back and repeat
  std::istringstream in(
      "# header comment\r\n"
      "\r\n"
      "(1436509052.249713) vcan0 18FEEA17#0102030405060708\r\n"
      "(1436509052.100000) vcan0 123#R\r\n"
      "(1436509052.100000) vcan0 123##1AABB\n"
      "(1436509052.300000) vcan0 18FEEA17#0102G3\n"
      "   \n"
      "(1436509052.400000) vcan0 20000004#0004000000000000\n"
      "trailing comment\n");
  cl::CandumpLogReader reader(in, "bus.log");
  cl::CandumpRecord rec;
  // THEN the frames come in file order, timestamps as they are
  ASSERT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kFrame);
  EXPECT_EQ(rec.timestamp_us, 1436509052249713u);
  EXPECT_EQ(rec.frame.dlc, 8);
  ASSERT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kFrame);
  EXPECT_EQ(rec.timestamp_us, 1436509052100000u);
  EXPECT_TRUE(rec.frame.remote);
  ASSERT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kFrame);
  EXPECT_TRUE(rec.fd);
  EXPECT_EQ(rec.timestamp_us, 1436509052100000u);
  // AND a bad line is reported with its line number, then reading goes on
  ASSERT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kMalformed);
  EXPECT_EQ(reader.last_error().message, "bus.log:6: bad data '0102G3': not a hex digit");
  ASSERT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kFrame);
  EXPECT_TRUE(rec.frame.error);
  EXPECT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kEnd);
  EXPECT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kEnd);

  const cl::CandumpReaderCounters& c = reader.counters();
  EXPECT_EQ(c.lines, 9u);
  EXPECT_EQ(c.frames, 4u);
  EXPECT_EQ(c.comments, 2u);
  EXPECT_EQ(c.blank_lines, 2u);
  EXPECT_EQ(c.malformed, 1u);
  EXPECT_EQ(c.fd_frames, 1u);
  EXPECT_EQ(c.remote_frames, 1u);
  EXPECT_EQ(c.error_frames, 1u);
  ASSERT_EQ(reader.errors().size(), 1u);
  EXPECT_EQ(reader.errors()[0].line_number, 6u);
  EXPECT_FALSE(reader.stopped_on_error());
}

TEST(CandumpReader, StrictModeStopsAtTheFirstMalformedLine) {
  std::istringstream in("(1.000000) can0 123#01\n(2.000000) can0 123#0\n(3.000000) can0 123#03\n");
  cl::CandumpReaderOptions options;
  options.strict = true;
  cl::CandumpLogReader reader(in, "strict.log", options);
  cl::CandumpRecord rec;
  EXPECT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kFrame);
  EXPECT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kMalformed);
  EXPECT_EQ(reader.last_error().message, "strict.log:2: bad data '0': odd number of hex digits");
  EXPECT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kEnd);
  EXPECT_TRUE(reader.stopped_on_error());
  EXPECT_EQ(reader.counters().frames, 1u);
}

TEST(CandumpReader, ATruncatedLastLineIsMalformed) {
  // GIVEN logs cut off mid-write: inside the data (still parses as a shorter frame) and inside
  // the id (does not parse)
  for (const char* cut : {"(1436509052.300000) vcan0 18FEEA17#0102", "(1436509052.300000) vcan0 18F"}) {
    std::istringstream in(std::string("(1436509052.249713) vcan0 18FEEA17#0102030405060708\n") + cut);
    cl::CandumpLogReader reader(in, "cut.log");
    cl::CandumpRecord rec;
    ASSERT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kFrame);
    // THEN the last line is reported truncated, not read as a frame
    ASSERT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kMalformed) << cut;
    EXPECT_EQ(reader.last_error().kind, cl::CandumpError::kTruncated);
    EXPECT_EQ(reader.last_error().message.rfind(
                  "cut.log:2: truncated last line (no newline at the end of the input): ", 0),
              0u)
        << reader.last_error().message;
    EXPECT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kEnd);
    EXPECT_EQ(reader.counters().frames, 1u);
    EXPECT_EQ(reader.counters().malformed, 1u);
  }
  std::istringstream id_cut("(1.000000) vcan0 18F");
  cl::CandumpLogReader reader(id_cut, "cut.log");
  cl::CandumpRecord rec;
  reader.next(rec);
  EXPECT_EQ(reader.last_error().message,
            "cut.log:1: truncated last line (no newline at the end of the input): bad frame "
            "'18F': no '#' after the id");
}

TEST(CandumpReader, AnUnterminatedLastLineCanBeAccepted) {
  std::istringstream in("(1.000000) can0 123#01\n(2.000000) can0 123#0203");
  cl::CandumpReaderOptions options;
  options.accept_unterminated_last_line = true;
  cl::CandumpLogReader reader(in, "hand.log", options);
  cl::CandumpRecord rec;
  EXPECT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kFrame);
  ASSERT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kFrame);
  EXPECT_EQ(rec.frame.dlc, 2);
  EXPECT_EQ(reader.next(rec), cl::CandumpLogReader::Next::kEnd);
}

TEST(CandumpReader, AMissingFileThrowsWithItsName) {
  try {
    cl::CandumpLogReader reader("/nonexistent/wheelload/bus.log");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot open candump log '/nonexistent/wheelload/bus.log': No such file or directory");
  }
}

// ---------------------------------------------------------------------------------------------
// Files: atomic and streaming

TEST(CandumpWriter, AtomicFileAppearsOnlyWhenClosed) {
  const std::string path = temp_path("atomic.log");
  std::remove(path.c_str());
  {
    cl::CandumpLogWriter writer(path, "vcan0", cl::CandumpFileMode::kAtomic);
    EXPECT_EQ(writer.writing_path(), path + ".partial");
    hal::CanFrame f = make(0x123, false, 1, 0x42);
    f.timestamp_us = 1000000u;
    writer.send(f);
    // WHILE writing: only the .partial file exists
    EXPECT_FALSE(std::ifstream(path).good());
    EXPECT_TRUE(std::ifstream(path + ".partial").good());
    EXPECT_TRUE(writer.close());
  }
  // THEN after close the log is complete under its name and the .partial is gone
  EXPECT_EQ(read_file(path), "(0000000001.000000) vcan0 123#42\n");
  EXPECT_FALSE(std::ifstream(path + ".partial").good());
  // AND the destructor closes too
  {
    cl::CandumpLogWriter writer(path, "vcan0", cl::CandumpFileMode::kAtomic);
    writer.set_time_us(2000000u);
    writer.send(make(0x124, false, 0));
  }
  EXPECT_EQ(read_file(path), "(0000000002.000000) vcan0 124#\n");
  std::remove(path.c_str());
}

TEST(CandumpWriter, StreamingFileIsReadableWhileWriting) {
  const std::string path = temp_path("stream.log");
  cl::CandumpLogWriter writer(path, "can0", cl::CandumpFileMode::kStreaming, 1);
  EXPECT_EQ(writer.writing_path(), path);
  writer.set_time_us(1u);
  writer.send(make(0x001, false, 1));
  // flushed after every line: a reader sees it before close
  EXPECT_EQ(read_file(path), "(0000000000.000001) can0 001#00\n");
  EXPECT_TRUE(writer.close());
  std::remove(path.c_str());
}

TEST(CandumpWriter, UncreatableFileThrows) {
  EXPECT_THROW(cl::CandumpLogWriter("/nonexistent/wheelload/out.log", "can0", cl::CandumpFileMode::kAtomic),
               std::runtime_error);
}

// ---------------------------------------------------------------------------------------------
// Replay

TEST(ReplayCanBus, ReleasesFramesByLogTimeAndClosesAtTheEnd) {
  // GIVEN a log of three classic frames, an FD frame and a comment
  std::istringstream in(
      "(100.000000) can0 100#01\n"
      "(100.000500) can0 101#02\n"
      "# comment\n"
      "(100.000700) can0 102##0AA\n"
      "(100.001000) can0 103#03\n");
  cl::CandumpLogReader reader(in, "replay.log");
  cl::ReplayCanBus bus(reader);
  hal::CanFrame f;
  // WHEN the replay time is before the first frame THEN nothing comes out
  bus.set_time_us(99999999u);
  EXPECT_EQ(bus.receive(f), hal::CanStatus::kEmpty);
  EXPECT_EQ(bus.next_frame_time_us(), 100000000u);
  // WHEN time reaches the first frame exactly THEN it (only) is released, its stamp kept
  bus.set_time_us(100000000u);
  ASSERT_EQ(bus.receive(f), hal::CanStatus::kOk);
  EXPECT_EQ(f.id, 0x100u);
  EXPECT_EQ(f.timestamp_us, 100000000u);
  EXPECT_EQ(bus.receive(f), hal::CanStatus::kEmpty);
  // WHEN time jumps past the rest THEN they come in order, the FD frame with them
  bus.set_time_us(100002000u);
  ASSERT_EQ(bus.receive(f), hal::CanStatus::kOk);
  EXPECT_EQ(f.id, 0x101u);
  ASSERT_EQ(bus.receive(f), hal::CanStatus::kOk);
  EXPECT_EQ(f.id, 0x102u);
  EXPECT_TRUE(f.fd);
  EXPECT_FALSE(f.brs);
  EXPECT_EQ(f.dlc, 1);
  EXPECT_EQ(f.data[0], 0xAA);
  EXPECT_EQ(f.timestamp_us, 100000700u);
  ASSERT_EQ(bus.receive(f), hal::CanStatus::kOk);
  EXPECT_EQ(f.id, 0x103u);
  EXPECT_EQ(f.timestamp_us, 100001000u);
  // AND the end of the log is kClosed, for good
  EXPECT_EQ(bus.receive(f), hal::CanStatus::kClosed);
  EXPECT_EQ(bus.receive(f), hal::CanStatus::kClosed);
  EXPECT_EQ(bus.next_frame_time_us(), std::nullopt);
  EXPECT_EQ(bus.counters().frames_delivered, 4u);
  EXPECT_EQ(bus.counters().fd_delivered, 1u);
}

TEST(ReplayCanBus, PassesOutOfOrderTimestampsThroughInFileOrder) {
  std::istringstream in("(5.000000) can0 100#\n(4.000000) can0 101#\n(4.000000) can0 102#\n");
  cl::CandumpLogReader reader(in);
  cl::ReplayCanBus bus(reader);
  bus.set_time_us(5000000u);
  hal::CanFrame f;
  std::vector<std::uint64_t> stamps;
  while (bus.receive(f) == hal::CanStatus::kOk) stamps.push_back(f.timestamp_us);
  EXPECT_EQ(stamps, (std::vector<std::uint64_t>{5000000u, 4000000u, 4000000u}));
}

TEST(ReplayCanBus, FiltersByInterfaceAndSkipsMalformedLines) {
  std::istringstream in(
      "(1.000000) can0 100#\n"
      "(1.000001) can1 200#\n"
      "(1.000002) can1 20G#\n"
      "(1.000003) can1 201#\n");
  cl::CandumpLogReader reader(in);
  cl::ReplayOptions options;
  options.interface_filter = "can1";
  cl::ReplayCanBus bus(reader, options);
  bus.set_time_us(2000000u);
  hal::CanFrame f;
  std::vector<std::uint32_t> ids;
  hal::CanStatus s;
  while ((s = bus.receive(f)) == hal::CanStatus::kOk) ids.push_back(f.id);
  EXPECT_EQ(s, hal::CanStatus::kClosed);
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x200, 0x201}));
  EXPECT_EQ(bus.counters().skipped_interface, 1u);
  EXPECT_EQ(bus.counters().skipped_malformed, 1u);
  EXPECT_EQ(bus.reader().counters().malformed, 1u);
}

TEST(ReplayCanBus, StrictReadingEndsWithKError) {
  std::istringstream in("(1.000000) can0 100#\n(1.000001) can0 1#0\n(1.000002) can0 102#\n");
  cl::CandumpReaderOptions options;
  options.strict = true;
  cl::CandumpLogReader reader(in, "strict.log", options);
  cl::ReplayCanBus bus(reader);
  bus.set_time_us(2000000u);
  hal::CanFrame f;
  EXPECT_EQ(bus.receive(f), hal::CanStatus::kOk);
  EXPECT_EQ(bus.receive(f), hal::CanStatus::kError);
  EXPECT_EQ(bus.receive(f), hal::CanStatus::kError);
  EXPECT_EQ(bus.reader().last_error().message, "strict.log:2: bad data '0': odd number of hex digits");
}

TEST(ReplayCanBus, SendForwardsToTheOutputSink) {
  std::istringstream in("");
  cl::CandumpLogReader reader(in);
  std::ostringstream out;
  cl::CandumpLogWriter writer(out, "vcan0");
  cl::ReplayCanBus bus(reader, {}, &writer);
  hal::CanFrame answer = make(0x18FEEA00, true, 2, 0x10);
  answer.timestamp_us = 7000000u;
  EXPECT_EQ(bus.send(answer), hal::CanStatus::kOk);
  EXPECT_EQ(out.str(), "(0000000007.000000) vcan0 18FEEA00#1021\n");
  cl::ReplayCanBus no_sink(reader);
  EXPECT_EQ(no_sink.send(answer), hal::CanStatus::kOk);
  EXPECT_EQ(no_sink.counters().frames_sent, 1u);
  hal::CanFrame f;
  EXPECT_EQ(bus.receive(f), hal::CanStatus::kClosed);
}
