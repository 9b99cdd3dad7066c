#pragma once
/// Physical parameters of the tractor-semitrailer, shared by the observer's model and the
/// plant simulator. Every value carries its unit in its name; docs/model.md gives the source
/// of each value. Plain aggregates in double: the model converts them to its scalar type once.
#include <cstdint>

namespace wheelload::observer {

/// Wheel stations, in the seed's order: left then right of each axle, front to back.
enum Wheel : std::uint8_t { kFrontLeft = 0, kFrontRight, kRearLeft, kRearRight, kTrailerLeft, kTrailerRight };
inline constexpr int kWheelCount = 6;
inline constexpr int kAxleCount = 3;

/// Axle of wheel station i (0 tractor front, 1 tractor rear, 2 semitrailer).
constexpr int axle_of(int wheel) { return wheel / 2; }
/// +1 for a left wheel station (y > 0, ISO 8855 axes: x forward, y left, z up), -1 for a right one.
constexpr int side_sign(int wheel) { return (wheel % 2 == 0) ? 1 : -1; }

/// One sprung body: the tractor or the loaded semitrailer.
struct BodyParams {
  double mass_kg;             ///< sprung mass
  double roll_inertia_kgm2;   ///< about the longitudinal axis through its own centre of gravity
  double cg_height_m;         ///< centre of gravity above ground at static equilibrium
  double cg_x_m;              ///< longitudinal position, x forward, tractor front axle at 0
};

/// One axle; the model has two identical wheel stations per axle at y = +-half_track_m.
/// Rates and damping are per wheel station (one side), referred to the wheel.
struct AxleParams {
  double x_m;                              ///< longitudinal position (front axle at 0, negative behind)
  double half_track_m;                     ///< lateral distance of each wheel station from the centreline
  double unsprung_mass_kg;                 ///< per wheel station (half of the axle's unsprung mass)
  double spring_rate_N_per_m;              ///< suspension rate at static ride height, per side
  double spring_progression_m;             ///< compression over which the rate doubles; 0 = linear
  double damper_compression_Ns_per_m;      ///< bump damping, per side
  double damper_rebound_Ns_per_m;          ///< rebound damping, per side
  double tyre_rate_N_per_m;                ///< vertical rate of all tyres of one wheel station
  double tyre_damping_Ns_per_m;            ///< vertical damping of all tyres of one wheel station
  int body;                                ///< 0 tractor, 1 semitrailer
};

/// The semitrailer's coupling to the tractor at the fifth wheel (used by the two-body plant;
/// the seed's 8-dof model is its rigid limit).
struct FifthWheelParams {
  double x_m;                         ///< kingpin longitudinal position
  double vertical_rate_N_per_m;       ///< vertical compliance of fifth wheel + frames
  double vertical_damping_Ns_per_m;
  double roll_rate_Nm_per_rad;        ///< roll coupling between the two bodies
  double roll_damping_Nms_per_rad;
};

struct VehicleParams {
  BodyParams tractor;
  BodyParams semitrailer;
  AxleParams axle[kAxleCount];
  FifthWheelParams fifth_wheel;
  double roll_axis_height_m;   ///< height of the bodies' roll axis (kinematic roll centres) above ground
  double wheel_centre_height_m;  ///< loaded wheel radius: height at which unsprung lateral inertia acts
  double gravity_mps2;
};

/// The project's reference vehicle: Project Chrono's Kraz 64431 6x4 tractor with its tri-axle
/// semitrailer, lumped onto the seed's three axles (tandem and tri-axle groups each become one
/// axle at the group centre with the summed rates and masses); tracks, tyre and damper values
/// from the sources listed in docs/model.md.
constexpr VehicleParams reference_vehicle() {
  VehicleParams p{};
  p.tractor = BodyParams{10000.0, 3441.0, 1.10, -1.80};
  p.semitrailer = BodyParams{20000.0, 23904.0, 2.10, -6.00};
  // Front steer axle: one 12.00R20-class tyre per side.
  p.axle[0] = AxleParams{0.0, 1.015, 285.0, 592.0e3, 0.080, 12.5e3, 37.5e3, 0.785e6, 2.0e3, 0};
  // Tandem drive group lumped: 2 axles x (twin tyres) per side.
  p.axle[1] = AxleParams{-4.78, 0.9315, 785.0, 2.0 * 1.026e6, 0.080, 25.0e3, 75.0e3, 4.0 * 0.785e6,
                         4.0 * 2.0e3, 0};
  // Semitrailer tri-axle group lumped: 3 axles x one wide-base single tyre per side (385/65R22.5,
  // usual on tri-axle semitrailers), giving a 23 mm static tyre deflection like the tractor's.
  p.axle[2] = AxleParams{-7.63, 0.9315, 750.0, 3.0 * 711.0e3, 0.080, 45.0e3, 135.0e3, 3.0 * 0.785e6,
                         3.0 * 2.0e3, 1};
  p.fifth_wheel = FifthWheelParams{-4.50, 20.0e6, 100.0e3, 15.0e6, 150.0e3};
  p.roll_axis_height_m = 0.80;
  p.wheel_centre_height_m = 0.52;
  p.gravity_mps2 = 9.81;
  return p;
}

/// Static vertical loads from the vehicle's longitudinal statics (each body a beam on its
/// supports: tractor on front axle, rear axle; semitrailer on kingpin and its axle).
struct StaticLoads {
  double wheel_N[kWheelCount];        ///< tyre load F_ci of each wheel station
  double spring_N[kWheelCount];       ///< suspension preload of each wheel station
  double kingpin_N;                   ///< vertical load through the fifth wheel
  double axle_equivalent_mass_kg[kAxleCount];  ///< axle load / g: the mass whose lateral inertia each axle carries
  double total_weight_N;
};

constexpr StaticLoads static_loads(const VehicleParams& p) {
  StaticLoads s{};
  const double g = p.gravity_mps2;
  const double xk = p.fifth_wheel.x_m;
  const double x1 = p.axle[0].x_m, x2 = p.axle[1].x_m, x3 = p.axle[2].x_m;
  // Semitrailer: moments about its axle give the kingpin share.
  const double trailer_W = p.semitrailer.mass_kg * g;
  s.kingpin_N = trailer_W * (p.semitrailer.cg_x_m - x3) / (xk - x3);
  const double trailer_axle_sprung_N = trailer_W - s.kingpin_N;
  // Tractor: its own weight and the kingpin load on the front and rear axles.
  const double tractor_W = p.tractor.mass_kg * g;
  const double front_sprung_N = (tractor_W * (p.tractor.cg_x_m - x2) + s.kingpin_N * (xk - x2)) / (x1 - x2);
  const double rear_sprung_N = tractor_W + s.kingpin_N - front_sprung_N;
  const double axle_sprung_N[kAxleCount] = {front_sprung_N, rear_sprung_N, trailer_axle_sprung_N};
  s.total_weight_N = 0.0;
  for (int i = 0; i < kWheelCount; ++i) {
    const AxleParams& a = p.axle[axle_of(i)];
    s.spring_N[i] = 0.5 * axle_sprung_N[axle_of(i)];
    s.wheel_N[i] = s.spring_N[i] + a.unsprung_mass_kg * g;
    s.total_weight_N += s.wheel_N[i];
  }
  for (int j = 0; j < kAxleCount; ++j) {
    s.axle_equivalent_mass_kg[j] = (s.wheel_N[2 * j] + s.wheel_N[2 * j + 1]) / g;
  }
  return s;
}

}  // namespace wheelload::observer
