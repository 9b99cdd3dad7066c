// The calibration record this image ships with, in the .wl_calibration flash section
// (boards/mps2/mps2.ld): vehicles/reference.json as `wheelload-vehicle c-array` writes it
// (reference_calibration.inc, kept current by ctest cli_vehicle_mcu-record-current). A
// production line writes the vehicle's own record over this section.
#include <cstdint>

extern "C" {
// `used`: nothing refers to it by name (boot_calibration.hpp reads the section's bounds).
__attribute__((section(".wl_calibration"), used)) const std::uint8_t wheelload_calibration_record[] = {
#include "reference_calibration.inc"
};
}
