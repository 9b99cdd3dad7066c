#pragma once
/// Vehicle description files (schema "wheelload-vehicle/1", docs/vehicles.md): one JSON file per
/// combination, read into observer::VehicleDescription and written back (by the calibration
/// tool) without losing the user's layout. Every error is one line naming the file and the
/// field as a JSON pointer: "vehicles/x.json: /axle_groups/1/spring_rate_N_per_m: must be a
/// number in 1e4..2e7, is 5".
#include <stdexcept>
#include <string>

#include "wheelload/observer/vehicle_description.hpp"

namespace wheelload::vehicle {

inline constexpr const char* kVehicleSchema = "wheelload-vehicle/1";

/// A vehicle file that cannot be used. `io` is true when the file could not be opened, read or
/// written (the tools' exit 4), false for bad content (exit 3).
struct VehicleFileError : std::runtime_error {
  VehicleFileError(const std::string& what, bool io_error) : std::runtime_error(what), io(io_error) {}
  bool io;
};

/// Parses the text of a vehicle file. `source_name` names it in messages. Refuses unknown keys
/// (typos), missing fields, values out of their range, axle groups other than the firmware's
/// 1 + 2 + 3 real axles, and a description observer::description_problem() refuses. Throws
/// VehicleFileError (io = false).
observer::VehicleDescription parse_vehicle_json(const std::string& text, const std::string& source_name);

/// Reads and parses `path` (messages name the path as given). Throws VehicleFileError
/// (io = true when it cannot be opened or is a folder).
observer::VehicleDescription load_vehicle_file(const std::string& path);

/// The description as vehicle-file JSON text (schema, every field; 2-space indent, arrays of
/// numbers on one line).
std::string vehicle_json(const observer::VehicleDescription& desc);

/// Writes `desc` to `path` atomically (a temporary beside it, renamed over it: a failed write
/// leaves the old file as it was). `original_json` is the file's text as read (may be empty):
/// its keys keep their order and the keys the description does not carry ("name", "notes")
/// are kept; every field of `desc` replaces its value there. The text written is parsed back
/// before it replaces anything, so a file the loader would refuse is never written. Throws
/// VehicleFileError (io = true for a write failure, false when `original_json` is not valid
/// JSON or `desc` is not a usable description).
void write_vehicle_file(const std::string& path, const observer::VehicleDescription& desc,
                        const std::string& original_json = "");

/// The `--vehicle FILE` option of the firmware-running tools: load_vehicle_file(path), or
/// observer::reference_description() when `path` is empty.
observer::VehicleDescription vehicle_or_reference(const std::string& path);

}  // namespace wheelload::vehicle
