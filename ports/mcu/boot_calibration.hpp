#pragma once
/// The MCU's vehicle at boot (issue 15): the calibration record in the .wl_calibration flash
/// section (boards/mps2/mps2.ld, calibration_section.cpp), checked by parse_record(). kOk: the
/// firmware runs on it. Anything else: it runs on observer::reference_description() with its
/// loads never valid (EcuApp::refuse_loads), never on a wrong vehicle.
#include <cstddef>
#include <cstdint>

#include "wheelload/app/calibration_record.hpp"
#include "wheelload/observer/vehicle_description.hpp"

extern "C" const std::uint8_t __wl_calibration_start[];  // linker script
extern "C" const std::uint8_t __wl_calibration_end[];

namespace wheelload::ports::mcu {

struct BootCalibration {
  observer::VehicleDescription desc;
  app::CalibrationStatus status;
};

inline BootCalibration read_boot_calibration() {
  BootCalibration b{observer::reference_description(), app::CalibrationStatus::kMissing};
  const auto size = static_cast<std::size_t>(__wl_calibration_end - __wl_calibration_start);
  b.status = app::parse_record(__wl_calibration_start, size, b.desc);
  if (b.status != app::CalibrationStatus::kOk) b.desc = observer::reference_description();
  return b;
}

}  // namespace wheelload::ports::mcu
