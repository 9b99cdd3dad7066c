#pragma once
/// The truck as the truck plant sees it: every real axle, the bodies' pitch, the fifth wheel at
/// its height, and where the sensors sit. It is derived from the one parameter set
/// (observer::VehicleParams, whose three lumped axle groups the observer uses) plus the details
/// that lumping throws away (TruckDetails): each group is split into its real axles, equal in
/// rates and masses, at their own positions, with the springs at their real spacing. So the
/// plant and the observer share the vehicle's numbers but not one line of model code.
///
/// Axes: ISO 8855, x forward, y left, z up; the tractor's front axle at x = 0; heights above
/// the road. Wheel stations are numbered axle by axle, front to back, left before right.
#include <array>
#include <string>

#include "wheelload/observer/vehicle_params.hpp"

namespace wheelload::plant {

inline constexpr int kRealAxleCount = 6;       ///< steer, two drive, three semitrailer axles
inline constexpr int kStationCount = 2 * kRealAxleCount;  ///< wheel stations (one per axle side)

/// One real axle of the truck plant. Rates are per side.
struct RealAxle {
  double x_m;                          ///< longitudinal position
  double half_track_m;                 ///< tyre contact (wheel station) from the centreline
  double spring_half_spacing_m;        ///< spring from the centreline (narrower than the track)
  double damper_half_spacing_m;        ///< damper from the centreline
  double unsprung_mass_kg;             ///< per side (half the axle's unsprung mass)
  /// At the design ride height (the semitrailer at TruckDescription::semitrailer_design): a
  /// leaf or air spring is specified at its rated load. The rate rises by itself over
  /// spring_progression_m of compression from there (never below half of it in rebound).
  double spring_rate_N_per_m;
  double spring_progression_m;         ///< compression over which the rate doubles; 0 = linear
  double damper_compression_Ns_per_m;  ///< bump
  double damper_rebound_Ns_per_m;      ///< rebound
  double tyre_rate_N_per_m;            ///< all tyres of one side
  double tyre_damping_Ns_per_m;
  double anti_roll_Nm_per_rad;         ///< anti-roll bar between body and axle
  int body;                            ///< 0 tractor, 1 semitrailer
  int group;                           ///< the lumped group of observer::VehicleParams it belongs to
};

/// One sprung body with its pitch.
struct TruckBody {
  double mass_kg;
  double roll_inertia_kgm2;   ///< about the longitudinal axis through the CG
  double pitch_inertia_kgm2;  ///< about the lateral axis through the CG
  double cg_x_m;
  double cg_height_m;
  /// + left of the centreline (a load off-centre on the semitrailer); the body still rolls
  /// about its roll axis on the centreline.
  double cg_y_m = 0.0;
};

/// A point on a body (IMU, sensor); x and y as the axes, height above the road at design.
struct BodyPoint {
  double x_m = 0.0;
  double y_m = 0.0;
  double height_m = 0.0;
};

/// Where the sensors are (the positions an integrator fits them at; docs/sensors.md).
struct SensorLayout {
  BodyPoint tractor_imu{-1.0, 0.0, 1.2};      ///< on the tractor frame behind the cab
  BodyPoint semitrailer_imu{-6.0, 0.0, 1.4};  ///< on the semitrailer frame near its CG
  double preview_distance_m = 2.0;            ///< road-profile sensor ahead of the front axle
  /// Ride-height sensors sit at each spring (suspension extension measured there).
  /// Legacy feed for the seed's 8-dof observer, which needs the tractor's heave and roll: the
  /// frame's heave at this point (the tractor's CG position) and its roll.
  double legacy_heave_x_m = -1.80;
};

/// The details the lumped parameter set does not carry.
struct TruckDetails {
  /// Longitudinal offsets of each real axle from its group's centre, per group.
  std::array<std::array<double, 3>, observer::kAxleCount> axle_offsets_m{};
  std::array<int, observer::kAxleCount> axles_in_group{};
  std::array<double, observer::kAxleCount> spring_half_spacing_m{};
  double tractor_pitch_inertia_kgm2 = 0.0;
  double semitrailer_pitch_inertia_kgm2 = 0.0;
  double fifth_wheel_height_m = 0.0;
  /// Fraction of each axle's lumped suspension roll stiffness that an anti-roll bar supplies
  /// on top of the springs at their spacing: 1 keeps the lumped model's roll stiffness (springs
  /// at the track), 0 leaves only the springs.
  double anti_roll_share = 1.0;
  /// Longitudinal tyre forces in braking are shared by the axles in proportion to their static
  /// load (an ideal brake distribution); lateral forces the same way (a steady turn).
  SensorLayout sensors;
};

/// The reference truck's details: Project Chrono's Kraz 64431 axle positions (0; -4.08, -5.48;
/// -6.32, -7.63, -8.94 m), spring spacings (0.529, 0.429, 0.729 m), pitch inertias (28,485 and
/// 322,240 kg m^2) and fifth-wheel height (1.32 m); docs/plant.md.
TruckDetails reference_truck_details();


/// The whole description the truck plant runs on.
struct TruckDescription {
  TruckBody tractor;
  TruckBody semitrailer;  ///< as loaded now: the empty semitrailer plus its payload
  /// The semitrailer with its design payload: where the springs' rates are given (their
  /// static points at another payload follow from the statics through their characteristic).
  TruckBody semitrailer_design;
  /// The semitrailer empty: the ride-height sensors' datum (each reads 0 there, at rest on a
  /// level road) is where its statics put each spring.
  TruckBody semitrailer_empty;
  std::array<RealAxle, kRealAxleCount> axle;
  double roll_axis_height_m;     ///< the bodies roll about this line; the suspensions act on them here
  double wheel_centre_height_m;  ///< axle centre height
  double fifth_wheel_x_m;
  double fifth_wheel_height_m;
  double fifth_wheel_vertical_rate_N_per_m;
  double fifth_wheel_vertical_damping_Ns_per_m;
  double fifth_wheel_roll_rate_Nm_per_rad;
  double fifth_wheel_roll_damping_Nms_per_rad;
  double gravity_mps2;
  SensorLayout sensors;
};

/// Splits the lumped groups of `p` into real axles (rates and masses shared equally) with the
/// details' positions and spacings. Throws std::invalid_argument naming the field when a
/// detail does not fit `p` (no axles in a group, a spacing wider than the track).
/// The parameter set does not say which part of its semitrailer is payload: the semitrailer is
/// loaded as designed and its datum is that design state (the ride heights read 0 at rest).
/// describe_loaded_truck() (loaded_truck.hpp) takes a vehicle description and a payload.
TruckDescription describe_truck(const observer::VehicleParams& p, const TruckDetails& d = reference_truck_details());

/// The station index of an axle's side: side 0 left, 1 right.
constexpr int station(int axle, int side) { return 2 * axle + side; }
/// The seed's wheel index (0..5, observer::Wheel) a station belongs to, via its axle's group.
int seed_wheel_of_station(const TruckDescription& d, int station);

}  // namespace wheelload::plant
