// wheelload-calibrate: the ride-height sensors' offsets and the axle groups' spring-rate scales
// fitted to standstill logs recorded on a weighbridge (docs/calibration.md), written into the
// vehicle description file.
//
//   wheelload-calibrate --vehicle FILE --weighbridge FILE [--out FILE] [--dry-run] [--date TEXT]
//
// Exit status as every tool's (wheelload/cli/tool.hpp): 2 usage, 3 a vehicle file, weighbridge
// file or log that cannot be used (or a fit the input does not determine), 4 a file that
// cannot be read or written. Nothing is written on any error.
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "wheelload/calibration/fit.hpp"
#include "wheelload/calibration/weighbridge.hpp"
#include "wheelload/cli/files.hpp"
#include "wheelload/cli/tool.hpp"
#include "wheelload/observer/vehicle_description.hpp"
#include "wheelload/vehicle/vehicle_file.hpp"

namespace {

namespace cli = wheelload::cli;
namespace cal = wheelload::calibration;
namespace ob = wheelload::observer;
constexpr const char* kTool = "wheelload-calibrate";
constexpr const char* kAxleName[cal::kRealAxleCount] = {"steer", "drive 1", "drive 2", "trailer 1", "trailer 2", "trailer 3"};
constexpr const char* kGroupName[ob::kAxleCount] = {"steer", "drive", "semitrailer"};

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  if (!in && !in.eof()) throw cli::IoError(fmt::format("--vehicle: {}: cannot read", path));
  return s.str();
}

/// `text` cut to fit a calibration text field (NUL included), non-printables replaced.
void set_text(char* field, std::size_t size, const std::string& text) {
  std::size_t n = 0;
  for (char c : text) {
    if (n + 1 >= size) break;
    field[n++] = (c >= 0x20 && c < 0x7f) ? c : '_';
  }
  field[n] = '\0';
}

std::string today_utc() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[16];
  std::strftime(buf, sizeof buf, "%Y-%m-%d", &tm);
  return buf;
}

void print_fit(const std::vector<cal::WeighingEntry>& entries, const cal::CalibrationFit& fit) {
  fmt::print("axle weights: measured, read back through the fitted calibration, residual\n");
  fmt::print("  {:<20} {:<10} {:>10} {:>10} {:>9} {:>8}\n", "record", "axle", "measured", "predicted", "kg", "%");
  double worst_pct = 0.0;
  for (std::size_t r = 0; r < entries.size(); ++r) {
    for (int a = 0; a < cal::kRealAxleCount; ++a) {
      const cal::AxleCheck& c = fit.checks[r][static_cast<std::size_t>(a)];
      fmt::print("  {:<20} {:<10} {:>10.1f} {:>10.1f} {:>+9.1f} {:>+8.2f}\n", entries[r].log, kAxleName[a], c.measured_kg,
                 c.predicted_kg, c.residual_kg(), c.residual_pct());
      worst_pct = std::max(worst_pct, std::abs(c.residual_pct()));
    }
  }
  fmt::print("largest residual {:.2f} %; readings against the model: {:.3f} mm RMS\n", worst_pct,
             1e3 * fit.rms_reading_residual_m);
  fmt::print("ride-height offsets (mm, reading at the unladen datum), axle by axle, left right:\n");
  for (int a = 0; a < cal::kRealAxleCount; ++a) {
    fmt::print("  {:<10} {:>+8.3f} {:>+8.3f}\n", kAxleName[a], 1e3 * fit.calibration.offset_m[2 * a],
               1e3 * fit.calibration.offset_m[2 * a + 1]);
  }
  fmt::print("spring-rate scales:");
  for (int j = 0; j < ob::kAxleCount; ++j) fmt::print(" {} {:.4f}", kGroupName[j], fit.calibration.spring_rate_scale[j]);
  fmt::print("\n");
  if (!fit.scale_fitted[0]) {
    fmt::print("one weighing: offsets only, the spring-rate scales kept at 1 (weigh empty and laden to fit them)\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"wheelload-calibrate: fits the ride-height sensor offsets and spring-rate scales to standstill logs on a "
               "weighbridge and writes them into the vehicle file (docs/calibration.md)"};
  std::string vehicle_path, weighbridge_path, out_path, date;
  bool dry_run = false;
  app.add_option("--vehicle", vehicle_path, "vehicle description file (docs/vehicles.md): the nominal, written back")
      ->required();
  app.add_option("--weighbridge", weighbridge_path, "weighbridge file (docs/calibration.md): the logs and their weights")
      ->required();
  app.add_option("--out", out_path, "write the calibrated vehicle file here instead of over --vehicle");
  app.add_flag("--dry-run", dry_run, "fit and print, write nothing");
  app.add_option("--date", date, "the calibration's date (default: today, UTC, YYYY-MM-DD)");
  cli::add_standard_options(app, kTool);
  if (const auto rc = cli::parse(app, kTool, argc, argv)) return *rc;
  try {
    cli::require_input_file({"--vehicle", vehicle_path});
    cli::require_input_file({"--weighbridge", weighbridge_path});
    const ob::VehicleDescription nominal = wheelload::vehicle::load_vehicle_file(vehicle_path);
    const std::string original = read_text(vehicle_path);
    const std::vector<cal::WeighingEntry> entries = cal::read_weighbridge_file(weighbridge_path);

    // Nothing may overwrite the weighbridge file or a log (the vehicle file is meant to be).
    std::vector<cli::NamedPath> inputs{{"--weighbridge", weighbridge_path}};
    for (const auto& e : entries) inputs.push_back({"--weighbridge log", e.log_path});
    if (!dry_run) cli::check_distinct_files(inputs, {{out_path.empty() ? "--vehicle" : "--out", out_path.empty() ? vehicle_path : out_path}});

    std::vector<cal::WeighbridgeRecord> records;
    for (const auto& e : entries) {
      const cal::StandstillReadings s = cal::standstill_readings(e.log_path);
      cal::WeighbridgeRecord r;
      r.name = e.log;
      std::memcpy(r.ride_height_m, s.ride_height_m, sizeof r.ride_height_m);
      std::memcpy(r.axle_weight_kg, e.axle_weight_kg, sizeof r.axle_weight_kg);
      r.has_side_weights = e.has_side_weights;
      std::memcpy(r.side_weight_kg, e.side_weight_kg, sizeof r.side_weight_kg);
      records.push_back(r);
      double worst = 0.0;
      int samples = s.samples[0];
      for (int i = 0; i < cal::kSensorCount; ++i) worst = std::max(worst, s.spread_m[i]), samples = std::min(samples, s.samples[i]);
      fmt::print("{}: {} readings per sensor, spread at most {:.2f} mm, {}\n", e.log, samples, 1e3 * worst,
                 s.has_speed ? fmt::format("speed at most {:.2f} m/s", s.max_speed_mps) : std::string("no speed frames"));
    }

    cal::CalibrationFit fit;
    try {
      fit = cal::fit_calibration(nominal, records);
    } catch (const cal::CalibrationError& e) {
      throw cli::DataError(fmt::format("--weighbridge: {}: {}", weighbridge_path, e.what()));
    }
    print_fit(entries, fit);

    ob::VehicleDescription calibrated = nominal;
    calibrated.calibration = fit.calibration;
    set_text(calibrated.calibration.source, sizeof calibrated.calibration.source,
             std::filesystem::path(weighbridge_path).filename().string());
    set_text(calibrated.calibration.date, sizeof calibrated.calibration.date, date.empty() ? today_utc() : date);
    if (dry_run) {
      fmt::print("--dry-run: nothing written\n");
      return 0;
    }
    const std::string target = out_path.empty() ? vehicle_path : out_path;
    wheelload::vehicle::write_vehicle_file(target, calibrated, original);
    fmt::print("calibration written to {}\n", target);
    return 0;
  } catch (const wheelload::vehicle::VehicleFileError& e) {
    return cli::fail(kTool, e.io ? cli::Exit::kIo : cli::Exit::kBadData, e.what());
  } catch (const cal::WeighbridgeError& e) {
    return cli::fail(kTool, e.io ? cli::Exit::kIo : cli::Exit::kBadData, std::string("--weighbridge: ") + e.what());
  } catch (const cli::UsageError& e) {
    return cli::fail(kTool, cli::Exit::kUsage, e.what());
  } catch (const cli::DataError& e) {
    return cli::fail(kTool, cli::Exit::kBadData, e.what());
  } catch (const cli::IoError& e) {
    return cli::fail(kTool, cli::Exit::kIo, e.what());
  }
}
