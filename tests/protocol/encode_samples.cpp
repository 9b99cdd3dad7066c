// encode_samples: frames encoded with the C++ codec (codec.hpp) for the cross-implementation
// test protocol_dbc_agrees_with_codec, which decodes them with tests/protocol/dbc_decode.py and
// the committed DBC.
//
//   encode_samples OUT.log OUT.csv [UNKNOWN.log]
//
// For every message of the protocol table: frames with every signal at its minimum, at its
// maximum, not available, just inside the range ends (half a step of slack), deterministic
// pseudo-random values, and a mixed frame with NaN, infinite and out-of-range values (which the
// codec sends as the error code) and not-available signals. Several frames carry a source
// address or priority other than the default (a PGN-matching decoder must still decode them).
// OUT.log is in candump -l format; OUT.csv holds, per frame and signal, the requested physical
// value, the status a decoder must report, and the codec's own raw value and decode.
// UNKNOWN.log holds frames the DBC does not describe (for the --strict test).
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "wheelload/protocol/codec.hpp"
#include "wheelload/protocol/j1939.hpp"
#include "wheelload/common/rng.hpp"
#include "wheelload/protocol/protocol_table.hpp"

namespace {

namespace wp = wheelload::protocol;

/// Uniform in [lo, hi) from the host's deterministic generator (std::uniform_real_distribution
/// differs between standard libraries).
struct Rng {
  wheelload::common::Rng gen;
  double uniform(double lo, double hi) { return lo + (hi - lo) * gen.uniform(); }
};

const char* status_name(wp::SignalStatus s) {
  switch (s) {
    case wp::SignalStatus::kValid:
      return "valid";
    case wp::SignalStatus::kNotAvailable:
      return "not_available";
    case wp::SignalStatus::kError:
      return "error";
    case wp::SignalStatus::kOutOfRange:
      return "out_of_range";
  }
  return "?";
}

struct Sample {
  double value;
  bool available;
};

struct Writer {
  std::FILE* log;
  std::FILE* csv;
  unsigned frame = 0;
  unsigned long long t_us = 1700000000ull * 1000000ull;

  /// A candump -l line; an FD frame as ID##1DATA (flags 1: bit-rate switch, as the ECU sends it).
  void frame_line(std::FILE* f, std::uint32_t id, const std::uint8_t* data, int dlc, bool fd = false) {
    char hex[2 * 64 + 1] = {0};
    for (int b = 0; b < dlc && b < 64; ++b) std::snprintf(hex + 2 * b, 3, "%02X", data[b]);
    std::fprintf(f, "(%010llu.%06llu) vcan0 %08X#%s%s\n", t_us / 1000000ull, t_us % 1000000ull, id, fd ? "#1" : "", hex);
    t_us += 1000;
  }

  void write(const wp::MessageDef& m, const char* kind, const std::vector<Sample>& s, std::uint8_t source,
             std::uint8_t priority) {
    std::vector<double> values(m.signal_count);
    bool available[64];  // a signal has at least one of the frame's 64 bits (unit tests check)
    if (m.signal_count > 64) std::abort();
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      values[k] = s[k].value;
      available[k] = s[k].available;
    }
    std::uint8_t data[64];  // up to a CAN FD frame's 64 bytes (WL_SENSOR_FD, WL_OUTPUT_FD: 32)
    wp::encode_message(m, values.data(), available, data);
    const std::uint32_t id = wp::make_j1939_id(priority, m.pgn, source);
    frame_line(log, id, data, m.dlc, m.fd);
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      const wp::SignalDef& sig = m.signals[k];
      const double v = s[k].value;
      const char* expected = "valid";
      if (!s[k].available) {
        expected = "not_available";
      } else if (!std::isfinite(v) || v < sig.min - 0.5 * sig.scale || v > sig.max + 0.5 * sig.scale) {
        expected = "error";
      }
      const std::uint32_t raw = wp::extract_raw(data, sig.start_bit, sig.bits);
      const wp::Decoded<double> d = wp::decode_signal<double>(sig, data);
      std::fprintf(csv, "%u,%08X,%s,%s,%s,%.17g,%s,%" PRIu32 ",%.17g,%s,%.17g\n", frame, id, m.name, sig.name, kind,
                   v, expected, raw, d.value, status_name(d.status), sig.scale);
    }
    ++frame;
  }
};

// The widths with J1939 error / not-available codes (j1939.hpp).
bool has_codes(const wp::SignalDef& g) { return wp::has_special_codes(g.bits); }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: encode_samples OUT.log OUT.csv [UNKNOWN.log]\n");
    return 2;
  }
  Writer w{std::fopen(argv[1], "w"), std::fopen(argv[2], "w")};
  if (w.log == nullptr || w.csv == nullptr) {
    std::fprintf(stderr, "encode_samples: cannot create %s or %s\n", argv[1], argv[2]);
    return 1;
  }
  std::fprintf(w.csv, "frame,id,message,signal,kind,requested,expected_status,codec_raw,codec_value,codec_status,scale\n");

  Rng rng{wheelload::common::Rng(0x5EED0F'1939ull)};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (std::uint8_t i = 0; i < wp::kMessageCount; ++i) {
    const wp::MessageDef& m = wp::kMessages[i];
    const std::uint8_t sa = m.default_source;
    const std::uint8_t other_sa = static_cast<std::uint8_t>(0x80u + 3u * i);  // none of the defaults
    std::vector<Sample> s(m.signal_count);
    auto each = [&](auto f) {
      for (std::uint8_t k = 0; k < m.signal_count; ++k) s[k] = f(m.signals[k], k);
    };

    each([](const wp::SignalDef& g, int) { return Sample{g.min, true}; });
    w.write(m, "min", s, sa, m.priority);
    each([](const wp::SignalDef& g, int) { return Sample{g.max, true}; });
    w.write(m, "max", s, other_sa, m.priority);
    // J1939-73's DTC bit fields (DM1/DM2: 1-, 5- and 7-bit) have no error or not-available
    // codes: they stay valid in the not-available and mixed frames.
    each([](const wp::SignalDef& g, int) { return Sample{g.min, !has_codes(g)}; });
    w.write(m, "not_available", s, sa, m.priority);
    // Just inside the half-step slack at either end: valid, rounded onto the range's raw ends.
    each([](const wp::SignalDef& g, int k) {
      return Sample{k % 2 == 0 ? g.min - 0.49 * g.scale : g.max + 0.49 * g.scale, true};
    });
    w.write(m, "edge", s, sa, m.priority);
    for (int r = 0; r < 8; ++r) {
      each([&](const wp::SignalDef& g, int) { return Sample{rng.uniform(g.min, g.max), true}; });
      const std::uint8_t source = r % 2 == 0 ? sa : static_cast<std::uint8_t>(other_sa + r);
      const std::uint8_t priority = r == 3 ? 7 : m.priority;
      w.write(m, "random", s, source, priority);
    }
    // Mixed: the codec must send errors for these, and the decoder must report them as such.
    for (int shift = 0; shift < 2; ++shift) {
      each([&](const wp::SignalDef& g, int k) {
        if (!has_codes(g)) return Sample{g.min, true};
        switch ((k + 3 * shift) % 6) {
          case 0:
            return Sample{nan, true};
          case 1:
            return Sample{g.max + 2.0 * g.scale + 1.0, true};
          case 2:
            return Sample{g.min, false};
          case 3:
            return Sample{g.min - 2.0 * g.scale - 1.0, true};
          case 4:
            return Sample{(k % 2 == 0 ? 1.0 : -1.0) * inf, true};
          default:
            return Sample{rng.uniform(g.min, g.max), true};
        }
      });
      w.write(m, "mixed", s, shift == 0 ? sa : other_sa, m.priority);
    }
  }
  const bool ok = std::fclose(w.log) == 0 && std::fclose(w.csv) == 0;

  if (argc == 4) {
    std::FILE* u = std::fopen(argv[3], "w");
    if (u == nullptr) {
      std::fprintf(stderr, "encode_samples: cannot create %s\n", argv[3]);
      return 1;
    }
    Writer uw{u, nullptr};
    std::uint8_t data[8] = {0xFF, 0x00, 0x50, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
    uw.frame_line(u, wp::make_j1939_id(6, 0xFEF1, 0x17), data, 8);  // CCVS from another address: decodes
    uw.frame_line(u, wp::make_j1939_id(6, 0xFF99, 0x3A), data, 8);  // a PGN the DBC does not have
    // A PDU1 frame the DBC does not have (Address Claimed, PGN 60928; RQST, ACKM and, issue 17,
    // TP.CM / TP.DT are in the DBC now).
    uw.frame_line(u, wp::make_j1939_id(6, 0xEE00, 0x3A, 0xFF), data, 8);
    std::fprintf(u, "(%010llu.%06llu) vcan0 123#%s\n", uw.t_us / 1000000ull, uw.t_us % 1000000ull, "0011");
    if (std::fclose(u) != 0) return 1;
  }
  if (!ok) {
    std::fprintf(stderr, "encode_samples: write error\n");
    return 1;
  }
  return 0;
}
