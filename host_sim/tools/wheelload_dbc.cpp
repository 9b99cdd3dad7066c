// wheelload-dbc: prints the CAN database (DBC) or the Markdown frame table generated from the
// protocol table (firmware/protocol/include/wheelload/protocol/protocol_table.hpp), the single
// source of truth. The committed firmware/protocol/wheelload.dbc and docs/protocol-frames.md are
// this tool's output; ctest (protocol_dbc_current, protocol_docs_current) checks they are current.
//
//   wheelload-dbc [--dbc | --markdown] [--out FILE | --check FILE]
//
// Without --dbc or --markdown the kind follows FILE (.dbc, .md, else what it holds), and a kind
// that contradicts FILE is refused: the DBC never lands in the Markdown doc, nor the reverse.
// Exit status as every tool's (wheelload/cli/tool.hpp): 1 --check found a difference.
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "wheelload/common/atomic_file.hpp"
#include "wheelload/common/text.hpp"
#include "wheelload/cli/files.hpp"
#include "wheelload/cli/tool.hpp"
#include "wheelload/protocol/bus_load.hpp"
#include "wheelload/protocol/bus_profiles.hpp"
#include "wheelload/protocol/j1939.hpp"
#include "wheelload/protocol/protocol_table.hpp"

namespace {

namespace fs = std::filesystem;
namespace wp = wheelload::protocol;
namespace cli = wheelload::cli;

// ---------------------------------------------------------------------------------------------
// Formatting helpers

/// The shortest fixed-point decimal that reads back as exactly `v` (1e-5 -> "0.00001",
/// 1/2048 -> "0.00048828125"). Fixed notation because not every DBC reader takes exponents.
std::string num(double v) {
  if (!std::isfinite(v)) throw std::runtime_error("non-finite number in the protocol table");
  if (v == 0.0) return "0";
  for (int precision = 0; precision <= 40; ++precision) {
    std::string s = fmt::format("{:.{}f}", v, precision);
    double back = 0.0;
    const auto res = std::from_chars(s.data(), s.data() + s.size(), back);
    if (res.ec == std::errc() && back == v) return s;
  }
  return fmt::format("{}", v);  // shortest round-trip form (may use an exponent)
}

/// A DBC string literal's contents: DBC strings cannot hold a double quote or a backslash
/// escape portably, and CANdb++ expects plain ASCII.
std::string dbc_text(const char* s) {
  std::string out;
  for (const char* p = s; *p != '\0'; ++p) {
    const auto c = static_cast<unsigned char>(*p);
    if (c == '"') {
      out += '\'';
    } else if (c == '\\') {
      out += '/';
    } else if (c < 0x20 || c >= 0x7F) {
      throw std::runtime_error(fmt::format("non-ASCII or control character in table text \"{}\"", s));
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

/// Markdown table cell text (pipes escaped).
std::string md_text(const char* s) {
  std::string out;
  for (const char* p = s; *p != '\0'; ++p) {
    if (*p == '|') out += '\\';
    out += *p;
  }
  return out;
}

/// A DBC (C) identifier, at most 32 characters (CANdb++ needs an extra attribute beyond that).
void check_identifier(const char* what, const char* s) {
  const std::size_t n = std::strlen(s);
  bool ok = n > 0 && n <= 32 && !(s[0] >= '0' && s[0] <= '9');
  for (std::size_t i = 0; ok && i < n; ++i) {
    const char c = s[i];
    ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  }
  if (!ok) throw std::runtime_error(fmt::format("{} name \"{}\" is not a DBC identifier of at most 32 characters", what, s));
}

// ---------------------------------------------------------------------------------------------
// Nodes

struct Node {
  const char* name;
  std::uint8_t address;
  const char* comment;
};

constexpr Node kNodes[] = {
    {"WHEELLOAD", wp::kSaWheelload, "wheel-load observer ECU (this project)"},
    {"SUSPENSION_SENSORS", wp::kSaSuspensionSensors, "suspension deflection and body motion sensors"},
    {"ENGINE", wp::kSaEngine, "engine controller: sends CCVS"},
    {"BRAKES", wp::kSaBrakes, "brake system controller: sends VDC2"},
    {"ROAD_SENSOR", wp::kSaRoadSensor, "road profile sensor or bench road source"},
    {"TRACTOR_IMU", wp::kSaTractorImu, "tractor inertial and slope sensor: sends ARI, ACCS, SSI"},
    {"SEMITRAILER_IMU", wp::kSaSemitrailerImu, "optional semitrailer inertial sensor"},
    {"DIAGNOSTIC_TOOL", wp::kSaDiagnosticTool, "a requester: any node may send RQST, this one stands for them"},
};

const char* node_of(std::uint8_t address) {
  for (const Node& n : kNodes) {
    if (n.address == address) return n.name;
  }
  throw std::runtime_error(fmt::format("no node for source address 0x{:02X}: add it to kNodes in wheelload_dbc.cpp", address));
}

constexpr const char* kNoReceiver = "Vector__XXX";

// ---------------------------------------------------------------------------------------------
// Table facts used by both outputs

/// DBC message id: the 29-bit J1939 identifier with the default source, bit 31 set (extended).
std::uint32_t dbc_id(const wp::MessageDef& m) {
  return wp::make_j1939_id(m.priority, m.pgn, m.default_source) | 0x80000000u;
}

/// The SPN a comment names ("SPN 1809, + = left" -> 1809), or -1.
long spn_of(const char* comment) {
  const char* p = std::strstr(comment, "SPN ");
  if (p == nullptr) return -1;
  p += 4;
  long spn = 0;
  const auto res = std::from_chars(p, p + std::strlen(p), spn);
  return res.ec == std::errc() && res.ptr != p ? spn : -1;
}

/// J1939 reserved codes of a field of this width, as the codec classifies them (10, 3 and 24
/// bits: the protocol's own carry-over of the 8-bit codes, j1939.hpp).
bool has_j1939_codes(std::uint8_t bits) {
  return bits == 2 || bits == 3 || bits == 8 || bits == 10 || bits == 16 || bits == 24;
}

void check_table() {
  for (std::uint8_t i = 0; i < wp::kMessageCount; ++i) {
    const wp::MessageDef& m = wp::kMessages[i];
    check_identifier("message", m.name);
    node_of(m.default_source);
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      check_identifier("signal", m.signals[k].name);
      if (m.signals[k].start_bit + m.signals[k].bits > 8 * m.dlc) {
        throw std::runtime_error(fmt::format("{}.{} does not fit the frame", m.name, m.signals[k].name));
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// DBC

std::string profile_attribute(int p);

std::string make_dbc() {
  std::string o;
  auto line = [&o](const std::string& s) {
    o += s;
    o += '\n';
  };
  line("VERSION \"\"");
  line("");
  line("");
  line("NS_ :");
  for (const char* ns : {"NS_DESC_", "CM_", "BA_DEF_", "BA_", "VAL_", "CAT_DEF_", "CAT_", "FILTER", "BA_DEF_DEF_",
                         "EV_DATA_", "ENVVAR_DATA_", "SGTYPE_", "SGTYPE_VAL_", "BA_DEF_SGTYPE_", "BA_SGTYPE_",
                         "SIG_TYPE_REF_", "VAL_TABLE_", "SIG_GROUP_", "SIG_VALTYPE_", "SIGTYPE_VALTYPE_", "BO_TX_BU_",
                         "BA_DEF_REL_", "BA_REL_", "BA_DEF_DEF_REL_", "BU_SG_REL_", "BU_EV_REL_", "BU_BO_REL_",
                         "SG_MUL_VAL_"}) {
    line(fmt::format("\t{}", ns));
  }
  line("");
  line("BS_:");
  line("");
  std::string nodes = "BU_:";
  for (const Node& n : kNodes) nodes += fmt::format(" {}", n.name);
  line(nodes);
  line("");
  line("");

  for (std::uint8_t i = 0; i < wp::kMessageCount; ++i) {
    const wp::MessageDef& m = wp::kMessages[i];
    line(fmt::format("BO_ {} {}: {} {}", dbc_id(m), m.name, m.dlc, node_of(m.default_source)));
    const char* rx = m.direction == wp::Direction::kToEcu ? "WHEELLOAD" : kNoReceiver;
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      const wp::SignalDef& s = m.signals[k];
      line(fmt::format(" SG_ {} : {}|{}@1+ ({},{}) [{}|{}] \"{}\" {}", s.name, s.start_bit, s.bits, num(s.scale),
                       num(s.offset), num(s.min), num(s.max), dbc_text(s.unit), rx));
    }
    line("");
  }
  line("");

  line("CM_ \"wheelload CAN database (SAE J1939). Generated by wheelload-dbc from "
       "firmware/protocol/include/wheelload/protocol/protocol_table.hpp; do not edit. Decode by PGN: "
       "the source address in the identifier is the default one.\";");
  for (const Node& n : kNodes) {
    line(fmt::format("CM_ BU_ {} \"{} (default source address 0x{:02X})\";", n.name, dbc_text(n.comment), n.address));
  }
  for (std::uint8_t i = 0; i < wp::kMessageCount; ++i) {
    const wp::MessageDef& m = wp::kMessages[i];
    line(fmt::format("CM_ BO_ {} \"{} (PGN 0x{:04X} = {})\";", dbc_id(m), dbc_text(m.comment), m.pgn, m.pgn));
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      line(fmt::format("CM_ SG_ {} {} \"{}\";", dbc_id(m), m.signals[k].name, dbc_text(m.signals[k].comment)));
    }
  }

  line("BA_DEF_  \"BusType\" STRING ;");
  line("BA_DEF_  \"ProtocolType\" STRING ;");
  line("BA_DEF_  \"DBName\" STRING ;");
  line("BA_DEF_ BU_  \"NmStationAddress\" INT 0 255;");
  // VFrameFormat as Vector's CANdb++ (and canmatrix) know it: 14 StandardCAN_FD, 15
  // ExtendedCAN_FD; CANFD_BRS the bit-rate switch of an FD frame.
  line("BA_DEF_ BO_  \"VFrameFormat\" ENUM  \"StandardCAN\",\"ExtendedCAN\",\"reserved\",\"J1939PG\",\"reserved\","
       "\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\","
       "\"reserved\",\"StandardCAN_FD\",\"ExtendedCAN_FD\";");
  line("BA_DEF_ BO_  \"CANFD_BRS\" ENUM  \"0\",\"1\";");
  line("BA_DEF_ BO_  \"GenMsgCycleTime\" INT 0 65535;");
  // Each bus profile's period of every message (protocol/bus_profiles.hpp; 0: not periodic in
  // it); GenMsgCycleTime is the table's, the default profile's for the outputs.
  for (int p = 0; p < wp::kBusProfileCount; ++p) {
    line(fmt::format("BA_DEF_ BO_  \"{}\" INT 0 65535;", profile_attribute(p)));
  }
  line("BA_DEF_ SG_  \"SPN\" INT 0 524287;");
  line("BA_DEF_DEF_  \"BusType\" \"CAN\";");
  line("BA_DEF_DEF_  \"ProtocolType\" \"J1939\";");
  line("BA_DEF_DEF_  \"DBName\" \"\";");
  line("BA_DEF_DEF_  \"NmStationAddress\" 254;");
  line("BA_DEF_DEF_  \"VFrameFormat\" \"J1939PG\";");
  line("BA_DEF_DEF_  \"CANFD_BRS\" \"0\";");
  line("BA_DEF_DEF_  \"GenMsgCycleTime\" 0;");
  for (int p = 0; p < wp::kBusProfileCount; ++p) line(fmt::format("BA_DEF_DEF_  \"{}\" 0;", profile_attribute(p)));
  line("BA_DEF_DEF_  \"SPN\" 0;");
  line("BA_ \"BusType\" \"CAN\";");
  line("BA_ \"ProtocolType\" \"J1939\";");
  line("BA_ \"DBName\" \"wheelload\";");
  for (const Node& n : kNodes) line(fmt::format("BA_ \"NmStationAddress\" BU_ {} {};", n.name, n.address));
  for (std::uint8_t i = 0; i < wp::kMessageCount; ++i) {
    const wp::MessageDef& m = wp::kMessages[i];
    // J1939 PGs in classic frames; the FD frames as ExtendedCAN_FD with bit-rate switch.
    line(fmt::format("BA_ \"VFrameFormat\" BO_ {} {};", dbc_id(m), m.fd ? 15 : 3));
    if (m.fd) line(fmt::format("BA_ \"CANFD_BRS\" BO_ {} 1;", dbc_id(m)));
    line(fmt::format("BA_ \"GenMsgCycleTime\" BO_ {} {};", dbc_id(m), m.period_ms));
    for (int p = 0; p < wp::kBusProfileCount; ++p) {
      line(fmt::format("BA_ \"{}\" BO_ {} {};", profile_attribute(p), dbc_id(m),
                       wp::bus_profile(static_cast<wp::BusProfileId>(p)).period_ms[i]));
    }
  }
  for (std::uint8_t i = 0; i < wp::kMessageCount; ++i) {
    const wp::MessageDef& m = wp::kMessages[i];
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      const long spn = spn_of(m.signals[k].comment);
      if (spn >= 0) line(fmt::format("BA_ \"SPN\" SG_ {} {} {};", dbc_id(m), m.signals[k].name, spn));
    }
  }
  // Two-bit J1939 states: name the reserved codes (the 0/1 meanings are in the comments).
  for (std::uint8_t i = 0; i < wp::kMessageCount; ++i) {
    const wp::MessageDef& m = wp::kMessages[i];
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      if (m.signals[k].bits == 2) {
        line(fmt::format("VAL_ {} {} 3 \"NotAvailable\" 2 \"Error\" ;", dbc_id(m), m.signals[k].name));
      } else if (m.signals[k].bits == 3) {
        line(fmt::format("VAL_ {} {} 7 \"NotAvailable\" 6 \"Error\" 5 \"Reserved\" ;", dbc_id(m), m.signals[k].name));
      }
    }
  }
  return o;
}

// ---------------------------------------------------------------------------------------------
// Markdown

std::string scale_text(double scale) {
  std::string s = num(scale);
  if (scale > 0.0 && scale < 1.0) {
    const double inv = 1.0 / scale;
    if (inv == std::round(inv) && inv <= 1e9) {
      const auto n = static_cast<long long>(inv);
      if (n >= 16 && (n & (n - 1)) == 0) s += fmt::format(" (1/{})", n);
    }
  }
  return s;
}

std::string placement(const wp::SignalDef& s) {
  const int first = s.start_bit;
  const int last = s.start_bit + s.bits - 1;
  const int b0 = first / 8;
  const int b1 = last / 8;
  std::string bytes = b0 == b1 ? fmt::format("{}", b0) : fmt::format("{}-{}", b0, b1);
  std::string bits = first == last ? fmt::format("{}", first) : fmt::format("{}-{}", first, last);
  return fmt::format("{} | {}", bytes, bits);
}

std::string codes_text(std::uint8_t bits) {
  if (!has_j1939_codes(bits)) return "none";
  if (bits == 24) return "n/a 0xFF0000-0xFFFFFF, error 0xFE0000-0xFEFFFF";
  if (bits == 16) return "n/a 0xFF00-0xFFFF, error 0xFE00-0xFEFF";
  if (bits == 10) return "n/a 0x3FF, error 0x3FE";
  if (bits == 8) return "n/a 0xFF, error 0xFE";
  if (bits == 3) return "n/a 7, error 6, reserved 5";
  return "n/a 3, error 2";
}

/// The raw values the physical range maps to (what the codec's encoder produces).
std::string raw_range_text(const wp::SignalDef& s) {
  const double lo = std::floor((s.min - s.offset) / s.scale + 0.5);
  const double hi = std::floor((s.max - s.offset) / s.scale + 0.5);
  const int digits = (s.bits + 3) / 4;
  return fmt::format("0x{:0{}X}-0x{:0{}X}", static_cast<long long>(lo), digits, static_cast<long long>(hi), digits);
}

std::string make_markdown() {
  std::string o;
  auto line = [&o](const std::string& s) {
    o += s;
    o += '\n';
  };
  line("# wheelload CAN frames");
  line("");
  line("<!-- Generated by wheelload-dbc --markdown from");
  line("     firmware/protocol/include/wheelload/protocol/protocol_table.hpp; do not edit.");
  line("     Regenerate: cmake --build <build> --target protocol-artefacts");
  line("     (or <build>/bin/wheelload-dbc --markdown --out docs/protocol-frames.md) -->");
  line("");
  line("SAE J1939 over CAN, 29-bit identifiers, 8 data bytes, every multi-byte signal little-endian");
  line("(Intel) and unsigned. Bytes and bits count from 0 (bit 0 is the least significant bit of");
  line("byte 0). Unused bits are sent as 1. Receivers match frames on the PGN, not on the whole");
  line("identifier: the source address is the default one and may be configured differently.");
  line("The same table is in firmware/protocol/wheelload.dbc.");
  line("");
  line("Raw values outside a signal's range decode as out of range. J1939 codes: 16-bit fields");
  line("0x0000-0xFAFF valid, 0xFB00-0xFDFF reserved, 0xFE00-0xFEFF error, 0xFF00-0xFFFF not");
  line("available; 8-bit 0xFB-0xFD reserved, 0xFE error, 0xFF not available; 2-bit 2 error,");
  line("3 not available. 10-bit fields (WL_LOAD_SIGMA) and 3-bit fields (WL_STATUS_B), this");
  line("protocol's own choice, as J1939 defines no codes for those widths: 10 bits 0x3FD reserved,");
  line("0x3FE error, 0x3FF not available; 3 bits 5 reserved, 6 error, 7 not available; the 24-bit");
  line("PGN fields of RQST and ACKM as J1939's 4-byte fields, by the top byte: 0xFB0000-0xFDFFFF");
  line("reserved, 0xFE0000-0xFEFFFF error, 0xFF0000-0xFFFFFF not available. \"On event\": no period,");
  line("RQST from any node, ACKM as the answer to a request. Every message WHEELLOAD sends is also");
  line("sent at once on request (RQST), VW as all six axle frames.");
  line("");
  line("## Messages");
  line("");
  line("| Message | PGN | Priority | Default SA | Id (default SA) | Period | Direction |");
  line("|---|---|---|---|---|---|---|");
  for (std::uint8_t i = 0; i < wp::kMessageCount; ++i) {
    const wp::MessageDef& m = wp::kMessages[i];
    line(fmt::format("| [{}](#{}) | 0x{:04X} ({}) | {} | 0x{:02X} {} | 0x{:08X} | {} | {} |", m.name,
                     [&] {
                       std::string a = m.name;
                       for (char& c : a) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
                       return a;
                     }(),
                     m.pgn, m.pgn, m.priority, m.default_source, node_of(m.default_source),
                     wp::make_j1939_id(m.priority, m.pgn, m.default_source),
                     m.period_ms == 0 ? std::string("on event") : fmt::format("{} ms", m.period_ms),
                     m.direction == wp::Direction::kToEcu ? "in (to WHEELLOAD)" : "out (from WHEELLOAD)"));
  }
  for (std::uint8_t i = 0; i < wp::kMessageCount; ++i) {
    const wp::MessageDef& m = wp::kMessages[i];
    line("");
    line(fmt::format("## {}", m.name));
    line("");
    const std::string when = m.period_ms == 0 ? std::string("on event") : fmt::format("every {} ms", m.period_ms);
    line(fmt::format("{}. PGN 0x{:04X} ({}), priority {}, sent by {} (default SA 0x{:02X}) {}, {}, DLC {}.",
                     md_text(m.comment), m.pgn, m.pgn, m.priority, node_of(m.default_source), m.default_source, when,
                     m.direction == wp::Direction::kToEcu ? "input to WHEELLOAD" : "output of WHEELLOAD", m.dlc));
    line("");
    line("| Signal | Bytes | Bits | Scale | Offset | Range | Unit | Raw range | Reserved codes | Comment |");
    line("|---|---|---|---|---|---|---|---|---|---|");
    for (std::uint8_t k = 0; k < m.signal_count; ++k) {
      const wp::SignalDef& s = m.signals[k];
      line(fmt::format("| {} | {} | {} | {} | {} .. {} | {} | {} | {} | {} |", s.name, placement(s), scale_text(s.scale),
                       num(s.offset), num(s.min), num(s.max), md_text(s.unit), raw_range_text(s), codes_text(s.bits),
                       md_text(s.comment)));
    }
  }
  return o;
}


/// The DBC attribute of bus profile `p`'s periods: "WlCycleTime_" and its name with '-' as '_'
/// (DBC attribute names are C identifiers): WlCycleTime_j1939_500k.
std::string profile_attribute(int p) {
  std::string name = wp::bus_profile(static_cast<wp::BusProfileId>(p)).name;
  for (char& c : name) c = c == '-' ? '_' : c;
  return "WlCycleTime_" + name;
}

// ---------------------------------------------------------------------------------------------
// Bus load (issue 16): each profile's periodic frames, from protocol/bus_load.hpp

std::string bus_load_text(int first, int last) {
  std::string out;
  for (int p = first; p <= last; ++p) {
    const wp::BusProfile& profile = wp::bus_profile(static_cast<wp::BusProfileId>(p));
    const wp::ProfileLoad load = wp::profile_load(profile);
    out += fmt::format("{}: {} ({} kbit/s{})\n", profile.name, profile.comment, profile.nominal_bitrate_bps / 1000,
                       profile.fd ? fmt::format(", data {} kbit/s", profile.data_bitrate_bps / 1000) : std::string());
    out += fmt::format("  {:<20} {:>9} {:>9} {:>11} {:>9} {:>7}\n", "message", "period ms", "frames/s",
                       "bits worst", "kbit/s", "% bus");
    for (int i = 0; i < load.message_count; ++i) {
      const wp::MessageLoad& m = load.messages[i];
      out += fmt::format("  {:<20} {:>9} {:>9.1f} {:>11} {:>9.1f} {:>7.2f}\n", wp::kMessages[m.id].name, m.period_ms,
                         m.frames_per_s, m.worst.total(), m.bits_per_s / 1000.0, m.bus_share_pct);
    }
    out += fmt::format("  {:<20} {:>9} {:>9.1f} {:>11} {:>9.1f} {:>7.2f}  (unstuffed {:.2f} %)\n", "total", "",
                       load.frames_per_s, "", load.bits_per_s / 1000.0, load.bus_share_pct, load.bus_share_unstuffed_pct);
    if (p != last) out += "\n";
  }
  return out;
}

std::string bus_load_json(int first, int last) {
  nlohmann::json profiles = nlohmann::json::array();
  for (int p = first; p <= last; ++p) {
    const wp::BusProfile& profile = wp::bus_profile(static_cast<wp::BusProfileId>(p));
    const wp::ProfileLoad load = wp::profile_load(profile);
    nlohmann::json messages = nlohmann::json::array();
    for (int i = 0; i < load.message_count; ++i) {
      const wp::MessageLoad& m = load.messages[i];
      const wp::MessageDef& def = wp::kMessages[m.id];
      messages.push_back({{"name", def.name},
                          {"pgn", def.pgn},
                          {"fd", def.fd},
                          {"dlc", def.dlc},
                          {"period_ms", m.period_ms},
                          {"frames_per_period", m.frames_per_period},
                          {"frames_per_s", m.frames_per_s},
                          {"bits_unstuffed", m.unstuffed.total()},
                          {"bits_worst", m.worst.total()},
                          {"bits_worst_nominal", m.worst.nominal_bits},
                          {"bits_worst_data", m.worst.data_bits},
                          {"bits_per_s", m.bits_per_s},
                          {"bus_pct", m.bus_share_pct},
                          {"bus_pct_unstuffed", m.bus_share_unstuffed_pct}});
    }
    profiles.push_back({{"name", profile.name},
                        {"nominal_bitrate_bps", profile.nominal_bitrate_bps},
                        {"data_bitrate_bps", profile.data_bitrate_bps},
                        {"fd", profile.fd},
                        {"messages", messages},
                        {"frames_per_s", load.frames_per_s},
                        {"bits_per_s", load.bits_per_s},
                        {"bus_pct", load.bus_share_pct},
                        {"bus_pct_unstuffed", load.bus_share_unstuffed_pct}});
  }
  return nlohmann::json{{"profiles", profiles}}.dump(2) + "\n";
}

// ---------------------------------------------------------------------------------------------
// Output

enum class Kind { kDbc, kMarkdown, kUnknown };

const char* kind_flag(Kind k) { return k == Kind::kMarkdown ? "--markdown" : "--dbc"; }
const char* kind_name(Kind k) { return k == Kind::kMarkdown ? "the Markdown frame table" : "the DBC"; }

/// What `path` is meant to hold, by its extension, else by the start of what it holds now: a DBC
/// starts with VERSION (or NS_/BU_/BO_), the Markdown table with a "#" heading.
Kind kind_of_file(const fs::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".dbc") return Kind::kDbc;
  if (ext == ".md" || ext == ".markdown") return Kind::kMarkdown;
  std::ifstream f(path, std::ios::binary);
  std::string first;
  if (!f || !std::getline(f, first)) return Kind::kUnknown;
  for (const char* key : {"VERSION", "NS_", "BU_", "BO_"}) {
    if (first.rfind(key, 0) == 0) return Kind::kDbc;
  }
  if (first.rfind("#", 0) == 0) return Kind::kMarkdown;
  return Kind::kUnknown;
}

/// The kind to generate for `path` given with `option`: the one asked for, else the file's own.
/// A request that contradicts the file is refused, so that neither --out nor the command --check
/// advises ever puts DBC text into the Markdown doc or the other way round.
Kind resolve_kind(Kind asked, const std::string& option, const fs::path& path) {
  const Kind file = path.empty() ? Kind::kUnknown : kind_of_file(path);
  if (asked == Kind::kUnknown) return file == Kind::kUnknown ? Kind::kDbc : file;
  if (file != Kind::kUnknown && file != asked) {
    throw cli::UsageError(fmt::format("{} {} holds {} (by its name or content), but {} asks for {}: give {}, or "
                                      "another file",
                                      option, path.string(), kind_name(file), kind_flag(asked), kind_name(asked),
                                      kind_flag(file)));
  }
  return asked;
}

/// Replaces `path` by `text` without ever leaving it half-written (wheelload/common/atomic_file.hpp),
/// after refusing a folder or a path whose folder does not exist.
void write_atomically(const fs::path& path, const std::string& text) {
  // A path ending in '/' names a folder even when it does not exist (yet).
  const std::string spelled = path.string();
  if (!spelled.empty() && spelled.back() == '/') throw cli::UsageError(fmt::format("--out {}: is a folder, not a file", spelled));
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw cli::IoError(fmt::format("cannot create {}: no folder {}", spelled, dir.string()));
  try {
    wheelload::common::write_file_atomically(spelled, text);  // the one atomic writer of the tools
  } catch (const std::runtime_error& e) {
    throw cli::IoError(e.what());
  }
}

/// 0 when `path` holds exactly `text`; otherwise prints where they differ and how to regenerate.
int check_current(const fs::path& path, const std::string& text, const std::string& regenerate) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    std::cerr << fmt::format("wheelload-dbc: {} is missing.\nRegenerate it with:\n  {}\n", path.string(), regenerate);
    return 1;
  }
  cli::require_input_file({"--check", path.string()});
  std::ifstream f(path, std::ios::binary);
  if (!f) throw cli::IoError(fmt::format("--check {}: cannot be read: {}", path.string(), std::strerror(errno)));
  std::ostringstream buf;
  buf << f.rdbuf();
  const std::string have = buf.str();
  if (have == text) return 0;
  std::istringstream a(have);
  std::istringstream b(text);
  std::string la;
  std::string lb;
  int n = 0;
  for (;;) {
    ++n;
    const bool ga = static_cast<bool>(std::getline(a, la));
    const bool gb = static_cast<bool>(std::getline(b, lb));
    if (!ga && !gb) break;
    if (!ga) la = "<end of file>";
    if (!gb) lb = "<end of file>";
    if (!ga || !gb || la != lb) break;
  }
  std::cerr << fmt::format(
      "wheelload-dbc: {} is out of date with protocol_table.hpp (first difference at line {}):\n"
      "  committed: {}\n  generated: {}\n"
      "Regenerate it with:\n  {}\n"
      "(or, in a build tree, cmake --build <build> --target protocol-artefacts for both artefacts)\n"
      "and commit the result together with the table change.\n",
      path.string(), n, la, lb, regenerate);
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  constexpr const char* kTool = "wheelload-dbc";
  CLI::App app{"wheelload-dbc: the CAN database (DBC) or the Markdown frame table, generated from the protocol table"};
  bool want_dbc = false;
  bool want_markdown = false;
  std::string out_path;
  std::string check_path;
  bool want_bus_load = false;
  bool want_json = false;
  std::string profile_name;
  auto* bus_load_flag =
      app.add_flag("--bus-load", want_bus_load, "print each bus profile's bus load from the table (worst-case stuffing)");
  app.add_option("--profile", profile_name, "with --bus-load: only the profile NAME (j1939-500k, j1939-250k, j1939-fd)")
      ->needs(bus_load_flag);
  app.add_flag("--json", want_json, "with --bus-load: as JSON (keys in docs/tools.md)")->needs(bus_load_flag);
  auto* dbc_flag = app.add_flag("--dbc", want_dbc, "the DBC file (the default, unless FILE is a .md file)");
  app.add_flag("--markdown", want_markdown, "the Markdown frame table for the docs (the default for a .md FILE)")
      ->excludes(dbc_flag);
  auto* out_opt = app.add_option("--out", out_path, "write to FILE (atomically: a temporary file beside it, then rename)");
  app.add_option("--check", check_path, "do not write: exit 1 unless FILE holds exactly what would be generated")
      ->excludes(out_opt);
  cli::add_standard_options(app, kTool);
  if (auto rc = cli::parse(app, kTool, argc, argv)) return *rc;

  try {
    if (want_bus_load) {
      if (want_dbc || want_markdown || !out_path.empty() || !check_path.empty())
        throw cli::UsageError("--bus-load prints to standard output: not with --dbc, --markdown, --out or --check");
      int first = 0, last = wp::kBusProfileCount - 1;
      if (!profile_name.empty()) {
        wp::BusProfileId id{};
        if (!wp::find_bus_profile(profile_name.c_str(), id))
          throw cli::UsageError(fmt::format("--profile {}: no such bus profile (j1939-500k, j1939-250k, j1939-fd)",
                                            wheelload::common::printable_excerpt(profile_name)));
        first = last = static_cast<int>(id);
      }
      std::cout << (want_json ? bus_load_json(first, last) : bus_load_text(first, last));
      std::cout.flush();
      return std::cout ? 0 : cli::fail(kTool, cli::Exit::kIo, "cannot write to standard output");
    }
    if (!out_path.empty()) cli::check_distinct_files({}, {{"--out", out_path}});
    const Kind asked = want_markdown ? Kind::kMarkdown : want_dbc ? Kind::kDbc : Kind::kUnknown;
    const Kind kind = !check_path.empty() ? resolve_kind(asked, "--check", check_path)
                      : !out_path.empty() ? resolve_kind(asked, "--out", out_path)
                                          : (asked == Kind::kMarkdown ? Kind::kMarkdown : Kind::kDbc);
    check_table();
    const std::string text = kind == Kind::kMarkdown ? make_markdown() : make_dbc();
    if (!check_path.empty()) {
      const std::string self = fs::absolute(argv[0]).lexically_normal().string();
      const std::string regenerate =
          fmt::format("{} {} --out {}", self, kind_flag(kind), fs::absolute(check_path).lexically_normal().string());
      return check_current(check_path, text, regenerate);
    }
    if (out_path.empty()) {
      std::cout << text;
      std::cout.flush();
      return std::cout ? 0 : cli::fail(kTool, cli::Exit::kIo, "cannot write to standard output");
    }
    write_atomically(out_path, text);
    return 0;
  } catch (const cli::UsageError& e) {
    return cli::fail(kTool, cli::Exit::kUsage, e.what());
  } catch (const cli::IoError& e) {
    return cli::fail(kTool, cli::Exit::kIo, e.what());
  } catch (const std::exception& e) {
    return cli::fail(kTool, cli::Exit::kRuntime, e.what());
  }
}
