#pragma once
/// Where the truck's own sensors sit, as the estimators need it (docs/sensors.md): the real axles
/// of each lumped axle group, the lateral position of each axle's ride-height sensor (at its
/// spring) and the IMUs' positions. One set: the host's truck plant takes its real axles and its
/// sensor positions from these defaults (plant::reference_truck_details, plant::SensorLayout),
/// so the estimator and the simulated truck cannot silently disagree about the layout.
/// Values of the reference truck (Project Chrono's Kraz 64431 and its semitrailer).
#include <cstdint>

#include "wheelload/observer/vehicle_params.hpp"

namespace wheelload::observer {

/// Real axles in all: steer, two drive, three semitrailer axles.
inline constexpr int kRealAxleCount = 6;
/// Ride-height sensors: one per real axle and side, front to back, left before right.
inline constexpr int kRideHeightCount = 2 * kRealAxleCount;

struct TruckSensorGeometry {
  /// Real axles in each lumped group (VehicleParams::axle), front to back; they sum to 6.
  std::uint8_t axles_in_group[kAxleCount] = {1, 2, 3};
  /// Each real axle's x from its group's centre (VehicleParams::axle[j].x_m), front to back.
  double axle_offset_m[kRealAxleCount] = {0.0, 0.70, -0.70, 1.31, 0.0, -1.31};
  /// Lateral distance of each group's springs (and so its ride-height sensors) from the
  /// centreline: narrower than the track.
  double spring_half_spacing_m[kAxleCount] = {0.529, 0.429, 0.729};
  /// The tractor IMU (ARI, ACCS) and the semitrailer IMU: x and height above the road.
  double tractor_imu_x_m = -1.0;
  double tractor_imu_height_m = 1.2;
  double semitrailer_imu_x_m = -6.0;
  double semitrailer_imu_height_m = 1.4;
};

/// The lumped group of each real axle (0 steer, 1 drive, 2 semitrailer).
inline int group_of_real_axle(const TruckSensorGeometry& g, int real_axle) {
  int first = 0;
  for (int j = 0; j < kAxleCount; ++j) {
    if (real_axle < first + g.axles_in_group[j]) return j;
    first += g.axles_in_group[j];
  }
  return kAxleCount - 1;
}

/// What is wrong with a geometry (nullptr: usable).
inline const char* geometry_problem(const TruckSensorGeometry& g) {
  int n = 0;
  for (int j = 0; j < kAxleCount; ++j) {
    if (g.axles_in_group[j] == 0) return "sensor geometry: an axle group without axles";
    n += g.axles_in_group[j];
    if (!(g.spring_half_spacing_m[j] > 0.05 && g.spring_half_spacing_m[j] < 2.0))
      return "sensor geometry: spring_half_spacing_m not in (0.05, 2) m";
  }
  if (n != kRealAxleCount) return "sensor geometry: axles_in_group must sum to 6";
  for (double o : g.axle_offset_m) {
    if (!(o > -5.0 && o < 5.0)) return "sensor geometry: axle_offset_m not in (-5, 5) m";
  }
  return nullptr;
}

}  // namespace wheelload::observer
