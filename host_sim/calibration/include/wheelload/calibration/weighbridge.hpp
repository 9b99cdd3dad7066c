#pragma once
/// The weighbridge file (schema "wheelload-weighbridge/1", docs/calibration.md) and the
/// standstill logs it lists: what wheelload-calibrate reads before it fits.
#include <stdexcept>
#include <string>
#include <vector>

#include "wheelload/calibration/fit.hpp"

namespace wheelload::calibration {

inline constexpr const char* kWeighbridgeSchema = "wheelload-weighbridge/1";

/// A weighbridge file or log that cannot be used; `io` true when it could not be opened or
/// read (exit 4), false for its content (exit 3). One line naming the file and field or line.
struct WeighbridgeError : std::runtime_error {
  WeighbridgeError(const std::string& what, bool io_error) : std::runtime_error(what), io(io_error) {}
  bool io;
};

/// One weighing as the file lists it.
struct WeighingEntry {
  std::string log;       ///< as written in the file
  std::string log_path;  ///< resolved: relative to the weighbridge file's folder
  double axle_weight_kg[kRealAxleCount] = {};
  bool has_side_weights = false;
  double side_weight_kg[kSensorCount] = {};
};

/// Parses the weighbridge file at `path`: {"schema", "records": [{"log", "axle_weights_kg"
/// (6 numbers), optional "side_weights_kg" (12), optional "note"}], optional "note"}. Unknown
/// keys, a wrong count of weights, a weight not in 100 .. 50000 kg (side: 50 .. 25000) and an
/// empty list are refused naming the field as a JSON pointer.
std::vector<WeighingEntry> read_weighbridge_file(const std::string& path);

/// Standstill tests on a log (see standstill_readings).
inline constexpr double kMaxStandstillSpeed_mps = 0.5;
inline constexpr double kMaxReadingSpread_m = 0.002;  ///< standard deviation of one sensor's readings
inline constexpr int kMinReadingSamples = 50;          ///< per sensor (0.5 s at 100 Hz)

/// What a standstill log says.
struct StandstillReadings {
  double ride_height_m[kSensorCount] = {};  ///< mean of each sensor's valid readings
  double spread_m[kSensorCount] = {};       ///< their standard deviation
  int samples[kSensorCount] = {};
  bool has_speed = false;                   ///< CCVS frames seen
  double max_speed_mps = 0.0;
};

/// Reads a candump -l / -L log (the project's reader), decodes WL_RIDE_HEIGHT_A/_B/_C and CCVS
/// with the protocol codec, and averages each sensor. Throws WeighbridgeError naming the log:
/// it cannot be opened (io); a malformed line; fewer than kMinReadingSamples valid readings of
/// a sensor; a speed above kMaxStandstillSpeed_mps; a sensor spread above kMaxReadingSpread_m
/// (the truck was not standing still).
StandstillReadings standstill_readings(const std::string& log_path);

}  // namespace wheelload::calibration
