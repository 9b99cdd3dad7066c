#include "wheelload/calibration/weighbridge.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "wheelload/hal/candump_log/candump_log_reader.hpp"
#include "wheelload/protocol/j1939.hpp"
#include "wheelload/protocol/messages.hpp"

namespace wheelload::calibration {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

[[noreturn]] void bad(const std::string& file, const std::string& pointer, const std::string& what) {
  throw WeighbridgeError(fmt::format("{}: {}: {}", file, pointer, what), false);
}

void numbers(const std::string& file, const json& j, const std::string& pointer, int count, double lo, double hi,
             double* out, const char* what) {
  if (!j.is_array() || static_cast<int>(j.size()) != count) {
    bad(file, pointer,
        fmt::format("must be {} numbers ({}), has {}", count, what, j.is_array() ? std::to_string(j.size()) : j.type_name()));
  }
  for (int k = 0; k < count; ++k) {
    const json& v = j[static_cast<std::size_t>(k)];
    const double x = v.is_number() ? v.get<double>() : std::nan("");
    if (!(std::isfinite(x) && x >= lo && x <= hi)) {
      bad(file, fmt::format("{}/{}", pointer, k), fmt::format("must be a weight in {} .. {} kg, is {}", lo, hi, v.dump()));
    }
    out[k] = x;
  }
}

}  // namespace

std::vector<WeighingEntry> read_weighbridge_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw WeighbridgeError(fmt::format("{}: is a folder, not a file", path), true);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw WeighbridgeError(fmt::format("{}: cannot open", path), true);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw WeighbridgeError(fmt::format("{}: cannot read", path), true);
  json doc;
  try {
    doc = json::parse(text.str());
  } catch (const json::parse_error& e) {
    throw WeighbridgeError(fmt::format("{}: not valid JSON: {}", path, e.what()), false);
  }
  if (!doc.is_object()) bad(path, "/", "must be an object");
  for (const auto& [key, value] : doc.items()) {
    if (key != "schema" && key != "records" && key != "note") bad(path, "/" + key, "unknown key");
  }
  if (!doc.contains("schema") || doc["schema"] != kWeighbridgeSchema) {
    bad(path, "/schema", fmt::format("must be \"{}\"", kWeighbridgeSchema));
  }
  if (!doc.contains("records") || !doc["records"].is_array() || doc["records"].empty()) {
    bad(path, "/records", "must be a list of at least one weighing");
  }
  const fs::path folder = fs::path(path).parent_path();
  std::vector<WeighingEntry> out;
  for (std::size_t r = 0; r < doc["records"].size(); ++r) {
    const json& rec = doc["records"][r];
    const std::string at = fmt::format("/records/{}", r);
    if (!rec.is_object()) bad(path, at, "must be an object");
    for (const auto& [key, value] : rec.items()) {
      if (key != "log" && key != "axle_weights_kg" && key != "side_weights_kg" && key != "note") bad(path, at + "/" + key, "unknown key");
    }
    WeighingEntry e;
    if (!rec.contains("log") || !rec["log"].is_string() || rec["log"].get<std::string>().empty()) {
      bad(path, at + "/log", "must be the path of a candump log (relative to this file)");
    }
    e.log = rec["log"].get<std::string>();
    e.log_path = fs::path(e.log).is_absolute() ? e.log : (folder / e.log).lexically_normal().string();
    if (!rec.contains("axle_weights_kg")) bad(path, at + "/axle_weights_kg", "missing");
    numbers(path, rec["axle_weights_kg"], at + "/axle_weights_kg", kRealAxleCount, 100.0, 50000.0, e.axle_weight_kg,
            "one per real axle, front to back: steer, two drive, three semitrailer");
    if (rec.contains("side_weights_kg")) {
      numbers(path, rec["side_weights_kg"], at + "/side_weights_kg", kSensorCount, 50.0, 25000.0, e.side_weight_kg,
              "axle by axle, left before right");
      e.has_side_weights = true;
      for (int a = 0; a < kRealAxleCount; ++a) {
        const double sum = e.side_weight_kg[2 * a] + e.side_weight_kg[2 * a + 1];
        if (std::abs(sum - e.axle_weight_kg[a]) > 0.02 * e.axle_weight_kg[a]) {
          bad(path, at + "/side_weights_kg",
              fmt::format("axle {}'s sides sum to {} kg, its axle weight is {} kg (more than 2 % apart)", a + 1, sum,
                          e.axle_weight_kg[a]));
        }
      }
    }
    out.push_back(e);
  }
  return out;
}

StandstillReadings standstill_readings(const std::string& log_path) {
  namespace pr = protocol;
  namespace cl = hal::candump_log;
  std::error_code ec;
  if (fs::is_directory(log_path, ec)) throw WeighbridgeError(fmt::format("{}: is a folder, not a log", log_path), true);
  std::ifstream probe(log_path);
  if (!probe) throw WeighbridgeError(fmt::format("{}: cannot open", log_path), true);
  probe.close();
  cl::CandumpLogReader reader(log_path, cl::CandumpReaderOptions{true});
  StandstillReadings out;
  double sum[kSensorCount] = {}, sum_sq[kSensorCount] = {};
  // Readings relative to the first one of each sensor: the variance stays exact.
  double first[kSensorCount] = {};
  const auto add = [&](int sensor, double value, bool valid) {
    if (!valid) return;
    if (out.samples[sensor] == 0) first[sensor] = value;
    const double d = value - first[sensor];
    sum[sensor] += d;
    sum_sq[sensor] += d * d;
    ++out.samples[sensor];
  };
  cl::CandumpRecord rec;
  for (;;) {
    const auto next = reader.next(rec);
    if (next == cl::CandumpLogReader::Next::kEnd) break;
    if (next == cl::CandumpLogReader::Next::kMalformed) throw WeighbridgeError(reader.last_error().message, false);
    const hal::CanFrame& f = rec.frame;
    if (!f.extended || f.remote || f.error || rec.fd || f.dlc < 8) continue;
    const pr::MessageId id = pr::find_message(pr::pgn_of(f.id));
    if (id == pr::kMsgRideHeightA) {
      pr::RideHeightA<double> v;
      const pr::FieldMask ok = pr::decode_view(f.data, v);
      for (int k = 0; k < 4; ++k) add(k, v.*pr::RideHeightA<double>::kFields[k], (ok >> k) & 1u);
    } else if (id == pr::kMsgRideHeightB) {
      pr::RideHeightB<double> v;
      const pr::FieldMask ok = pr::decode_view(f.data, v);
      for (int k = 0; k < 4; ++k) add(4 + k, v.*pr::RideHeightB<double>::kFields[k], (ok >> k) & 1u);
    } else if (id == pr::kMsgRideHeightC) {
      pr::RideHeightC<double> v;
      const pr::FieldMask ok = pr::decode_view(f.data, v);
      for (int k = 0; k < 4; ++k) add(8 + k, v.*pr::RideHeightC<double>::kFields[k], (ok >> k) & 1u);
    } else if (id == pr::kMsgCcvs) {
      pr::Ccvs<double> v;
      if (pr::decode_view(f.data, v) & 1u) {
        out.has_speed = true;
        out.max_speed_mps = std::max(out.max_speed_mps, std::abs(v.speed_kmh) / 3.6);
      }
    }
  }
  if (reader.read_failed()) throw WeighbridgeError(fmt::format("{}: read error", log_path), true);
  if (out.has_speed && out.max_speed_mps > kMaxStandstillSpeed_mps) {
    throw WeighbridgeError(fmt::format("{}: the truck moved: CCVS speed up to {:.2f} m/s (a weighing needs it below {} m/s)",
                                       log_path, out.max_speed_mps, kMaxStandstillSpeed_mps),
                           false);
  }
  for (int i = 0; i < kSensorCount; ++i) {
    const int n = out.samples[i];
    if (n < kMinReadingSamples) {
      throw WeighbridgeError(fmt::format("{}: ride-height sensor {} has {} valid readings (WL_RIDE_HEIGHT_A/B/C), at "
                                         "least {} needed",
                                         log_path, i, n, kMinReadingSamples),
                             false);
    }
    const double mean_d = sum[i] / n;
    out.ride_height_m[i] = first[i] + mean_d;
    out.spread_m[i] = std::sqrt(std::max(0.0, sum_sq[i] / n - mean_d * mean_d));
    if (out.spread_m[i] > kMaxReadingSpread_m) {
      throw WeighbridgeError(fmt::format("{}: ride-height sensor {} spreads by {:.1f} mm (standard deviation; at most "
                                         "{:.0f} mm at a standstill): the truck was not standing still",
                                         log_path, i, 1e3 * out.spread_m[i], 1e3 * kMaxReadingSpread_m),
                             false);
    }
  }
  return out;
}

}  // namespace wheelload::calibration
