#pragma once
/// The truck plant: the project's reference truth, written independently of the observer's
/// model code (it includes only the parameter set). Its own formulation: Lagrange's equations
/// for 18 coordinates, with every force element (spring, damper, tyre, anti-roll bar, fifth
/// wheel) written as a force between two points whose positions are exact functions of the
/// coordinates, so each element's generalized force is its force times the point's Jacobian
/// (virtual work) and the potential energy is the sum of the elements' stored energies.
///
/// Coordinates (docs/plant.md):
///   tractor:     z (CG heave, m), roll (rad, + left side up), pitch (rad, + nose down)
///   semitrailer: the same
///   each of the 6 real axles: heave of its centre (m) and roll (rad)
/// The bodies roll about their roll axis (the suspension links hold them laterally there, and
/// the suspension forces act on the bodies at that height) and pitch about their CG; the
/// longitudinal tyre forces reach the bodies at the road (no anti-dive geometry). The
/// semitrailer hangs on the fifth wheel at its height: compliant vertically and in roll, free
/// in pitch (the kingpin is a hinge), carrying the horizontal forces between the bodies.
/// Springs are progressive, dampers asymmetric, tyres lift off; the kinematics are exact in
/// roll and pitch (no small-angle step) so the plant stays valid up to wheel lift.
///
/// Inputs: the road under each wheel station, the vehicle's lateral and longitudinal
/// acceleration along its path, road grade and cross-slope. The horizontal tyre forces that
/// produce those accelerations are shared by the axles in proportion to their static load.
///
/// Each body may have its own lateral acceleration (TruckInputs::semitrailer_lateral_accel_mps2,
/// from a yaw-plane model): each body and its axles then feel their own body's inertial load.
/// The force split (docs/plant.md, "Lateral forces per body"): the semitrailer's axles carry
/// -a_y2 times the semitrailer-side mass times their static load share (the same rule as one
/// common a_y), the fifth wheel carries what the semitrailer's load leaves (its d'Alembert force
/// minus its axles' tyre forces), and the tractor's axles carry the tractor's own load plus that
/// fifth-wheel force, shared among them by their static loads. With one common a_y this is
/// exactly the one-a_y rule; with semitrailer_lateral_accel_mps2 NaN the plant runs the one-a_y
/// code itself (bit for bit what it did before the input existed).
#include <array>
#include <limits>
#include <memory>

#include <Eigen/Core>

#include "wheelload/plant/truck_description.hpp"

namespace wheelload::plant {

inline constexpr int kTruckDof = 6 + 2 * kRealAxleCount;
using TruckVector = Eigen::Matrix<double, kTruckDof, 1>;

/// Indices of the coordinates in the state.
namespace truck_index {
constexpr int heave(int body) { return 3 * body; }
constexpr int roll(int body) { return 3 * body + 1; }
constexpr int pitch(int body) { return 3 * body + 2; }
constexpr int axle_heave(int axle) { return 6 + 2 * axle; }
constexpr int axle_roll(int axle) { return 6 + 2 * axle + 1; }
}  // namespace truck_index

/// What drives the plant at one instant.
struct TruckInputs {
  std::array<double, kStationCount> road_m{};         ///< road elevation under each wheel station
  std::array<double, kStationCount> road_rate_mps{};  ///< its rate of change
  double lateral_accel_mps2 = 0.0;       ///< of the vehicle along its path, + = left (a left turn)
  /// The semitrailer's own lateral acceleration (at its CG, + = left); NaN: the same as the
  /// tractor's (lateral_accel_mps2), every body and axle feeling the one acceleration.
  double semitrailer_lateral_accel_mps2 = std::numeric_limits<double>::quiet_NaN();
  double longitudinal_accel_mps2 = 0.0;  ///< + = speeding up, - = braking
  double grade_rad = 0.0;                ///< road grade, + = uphill
  double cross_slope_rad = 0.0;          ///< road cross-slope, + = left side higher
};

/// What an inertial sensor fixed to a body would read if it were perfect.
struct ImuTruth {
  double roll_rate_radps = 0.0;
  double pitch_rate_radps = 0.0;
  /// Specific force (acceleration minus gravity) along the sensor's own axes, as an
  /// accelerometer reads it: at rest on a level road (0, 0, +g).
  double accel_x_mps2 = 0.0;
  double accel_y_mps2 = 0.0;
  double accel_z_mps2 = 0.0;
  /// The body's attitude against gravity (what a slope sensor reports): road grade and
  /// cross-slope included, ISO signs (roll + left side up, pitch + nose down).
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
};

/// The plant's truth at one instant.
struct TruckOutputs {
  std::array<double, kStationCount> tyre_load_N{};  ///< normal load of each wheel station's tyres
  /// Suspension extension at each spring against its unladen datum, + = rebound: what a
  /// calibrated ride-height sensor at the spring measures. 0 with the semitrailer empty at rest
  /// on a level road; otherwise minus the spring's compression from that position (so a
  /// payload shows in it; docs/sensors.md).
  std::array<double, kStationCount> ride_height_m{};
  /// Vertical displacement of each wheel station's tyre centre (the axle at the tyre track).
  std::array<double, kStationCount> wheel_displacement_m{};
  std::array<double, 2> body_heave_m{};   ///< CG heave of tractor, semitrailer
  std::array<double, 2> body_roll_rad{};
  std::array<double, 2> body_pitch_rad{};
  std::array<double, 2> body_roll_rate_radps{};
  std::array<double, 2> body_pitch_rate_radps{};
  double kingpin_load_N = 0.0;  ///< vertical force through the fifth wheel
  ImuTruth tractor_imu;         ///< at SensorLayout::tractor_imu
  ImuTruth semitrailer_imu;     ///< at SensorLayout::semitrailer_imu
  /// The legacy (seed) measurement of the tractor: frame heave at SensorLayout::legacy_heave_x_m
  /// and roll, and the seed's q1..q6: each lumped wheel's displacement, the mean over its
  /// group's axles.
  double legacy_heave_m = 0.0;
  double legacy_heave_rate_mps = 0.0;
  /// The semitrailer's roll-axis heave at its CG's position (the 10-dof remedy observer's
  /// measured semitrailer heave).
  double legacy_semitrailer_heave_m = 0.0;
  /// The seed's q1..q6: suspension extension at each lumped wheel station (the body at the
  /// tyre track minus the wheel centre), the mean over its group's axles, + = rebound.
  std::array<double, observer::kWheelCount> seed_extension_m{};
  std::array<double, observer::kWheelCount> seed_extension_rate_mps{};
  std::array<double, observer::kWheelCount> seed_wheel_displacement_m{};
  std::array<double, observer::kWheelCount> seed_wheel_rate_mps{};
  /// Each seed wheel's true load: the sum over its group's stations.
  std::array<double, observer::kWheelCount> seed_wheel_load_N{};
};

class TruckPlant {
 public:
  /// Builds the plant at q = 0: both bodies level, at the static equilibrium on a flat, level
  /// road of the semitrailer as loaded (TruckDescription::semitrailer) when its load is
  /// centred; a load off the centreline rolls the bodies from there (start_at_rest finds the
  /// equilibrium). Throws std::invalid_argument naming a field that cannot be simulated.
  explicit TruckPlant(const TruckDescription& d);

  const TruckDescription& description() const { return d_; }
  const TruckVector& q() const { return q_; }
  const TruckVector& qd() const { return qd_; }
  void set_state(const TruckVector& q, const TruckVector& qd) { q_ = q; qd_ = qd; }

  /// Settles at rest in static equilibrium under `in` (its road, slopes and accelerations held
  /// constant, road rates ignored) by Newton's method. Throws std::runtime_error naming the
  /// worst residual when there is none (past the rollover threshold).
  void start_at_rest(const TruckInputs& in);

  /// One classical RK4 step of dt_s with the inputs at the start, middle and end of the step.
  void step_rk4(double dt_s, const TruckInputs& start, const TruckInputs& mid, const TruckInputs& end);

  /// q'' of state (q, qd) under `in`.
  TruckVector accelerations(const TruckVector& q, const TruckVector& qd, const TruckInputs& in) const;
  TruckVector accelerations(const TruckInputs& in) const { return accelerations(q_, qd_, in); }

  TruckOutputs outputs(const TruckInputs& in) const;

  /// Kinetic plus potential energy (J) relative to q = 0, for inputs held constant
  /// with no longitudinal acceleration and no grade (the energy test's setting: the system is
  /// then conservative, a steady lateral acceleration included).
  double energy_J(const TruckInputs& in) const;

  /// Static tyre load of each station at q = 0 (the beam statics of the loading; with a centred
  /// load, what the tyres carry at rest).
  const std::array<double, kStationCount>& static_tyre_load_N() const { return static_tyre_N_; }

 private:
  struct Forces;
  TruckVector generalized_forces(const TruckVector& q, const TruckVector& qd, const TruckInputs& in,
                                 TruckOutputs* out) const;
  Eigen::Matrix<double, kTruckDof, 1> mass_diagonal(const TruckVector& q) const;
  /// The mass matrix's one off-diagonal entry per body, heave-roll: m y0 cos(roll) for a CG y0
  /// off the centreline (0 for a centred body).
  double heave_roll_coupling(const TruckVector& q, int body) const;

  TruckDescription d_;
  TruckVector q_ = TruckVector::Zero();
  TruckVector qd_ = TruckVector::Zero();
  std::array<double, kStationCount> static_spring_N_{};
  std::array<double, kStationCount> static_tyre_N_{};
  double static_kingpin_N_ = 0.0;
  /// Each spring's static point (q = 0) and datum (the semitrailer empty, at rest), as
  /// compressions from its design ride height (m, + = compressed).
  std::array<double, kStationCount> static_from_design_m_{};
  std::array<double, kStationCount> datum_from_design_m_{};
  std::array<double, kRealAxleCount> static_axle_share_{};  ///< static axle load / total weight
  double total_mass_kg_ = 0.0;
};

}  // namespace wheelload::plant
