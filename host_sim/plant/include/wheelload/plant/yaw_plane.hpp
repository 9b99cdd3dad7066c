#pragma once
/// The yaw-plane model of the tractor-semitrailer: a linear single-track (bicycle) model of the
/// articulated vehicle at a given forward speed, its own formulation (docs/plant.md, "The
/// yaw-plane model"). It turns the steering into the lateral accelerations and yaw rates that
/// drive the truck plant (TruckInputs::lateral_accel_mps2 and semitrailer_lateral_accel_mps2),
/// so a steering-driven manoeuvre has the steering's real lead over a_y.
///
/// Axes ISO 8855 (x forward, y left, yaw + to the left); positions x as in TruckDescription
/// (the front axle at x = 0), the semitrailer's at zero articulation. Each body is a rigid mass
/// with its yaw inertia; the kingpin is a hinge; each real axle has one lateral force
/// F = -C alpha, with C its cornering stiffness and alpha its slip angle (small angles, constant
/// speed over a step, no longitudinal forces, no roll steer, no load transfer).
///
/// States: x = [v (tractor CG lateral velocity, m/s), r1 (tractor yaw rate, rad/s),
///              gamma (articulation = tractor yaw - semitrailer yaw, rad; + in a left turn),
///              gamma' (rad/s)].
#include <array>

#include <Eigen/Core>

#include "wheelload/plant/truck_description.hpp"

namespace wheelload::plant {

/// One axle as the yaw-plane model sees it.
struct YawPlaneAxle {
  double x_m = 0.0;                             ///< longitudinal position (at zero articulation)
  double cornering_stiffness_N_per_rad = 0.0;  ///< the whole axle (all its tyres)
  int body = 0;                                 ///< 0 tractor, 1 semitrailer
  bool steered = false;                         ///< turned by the road-wheel steer angle
};

struct YawPlaneParams {
  double tractor_mass_kg = 0.0;          ///< tractor with its axles
  double tractor_yaw_inertia_kgm2 = 0.0;  ///< about its CG
  double tractor_cg_x_m = 0.0;
  double semitrailer_mass_kg = 0.0;      ///< semitrailer with its axles
  double semitrailer_yaw_inertia_kgm2 = 0.0;
  double semitrailer_cg_x_m = 0.0;
  double hitch_x_m = 0.0;                ///< the kingpin
  std::array<YawPlaneAxle, kRealAxleCount> axle{};
  int axle_count = kRealAxleCount;       ///< the first axle_count entries of `axle` are used
  /// Steering-wheel angle / road-wheel angle (the harness's truck_kinematics uses 20).
  double steering_ratio = 20.0;
};

/// Cornering stiffness per unit static axle load (1/rad) of the default set-up, docs/plant.md:
/// the steer axle's single tyres at their rated load, with the steering system's compliance;
/// the dual-tyred drive and semitrailer axles, whose tyres each carry less than their rating.
inline constexpr double kSteerAxleCorneringPerLoad_per_rad = 5.5;
inline constexpr double kDualAxleCorneringPerLoad_per_rad = 6.5;

/// The yaw-plane parameters of a truck plant's description: each body with its axles' masses
/// (their CG and yaw inertia by the parallel-axis rule; the sprung body's own yaw inertia that of
/// dynamic index 1: k^2 = a b, its CG's distances a and b to its two supports, the tractor's steer
/// axle and drive group centre, the semitrailer's kingpin and axle group centre), each axle's cornering
/// stiffness the coefficient above times its static load `static_tyre_load_N` (summed over the
/// axle's two stations; TruckPlant::static_tyre_load_N()), axle 0 steered.
YawPlaneParams yaw_plane_params(const TruckDescription& d, const std::array<double, kStationCount>& static_tyre_load_N);

/// What the model gives at one instant.
struct YawPlaneOutputs {
  double tractor_lateral_accel_mps2 = 0.0;      ///< at the tractor's CG (with its axles)
  double tractor_yaw_rate_radps = 0.0;
  double semitrailer_lateral_accel_mps2 = 0.0;  ///< at the semitrailer's CG (with its axles)
  double semitrailer_yaw_rate_radps = 0.0;
  double articulation_rad = 0.0;
  double road_wheel_angle_rad = 0.0;
};

class YawPlaneModel {
 public:
  using State = Eigen::Vector4d;
  /// Speeds below this are taken as this one (the slip angles divide by the speed).
  static constexpr double kMinSpeed_mps = 1.0;

  /// Throws std::invalid_argument naming a field that cannot be simulated (a non-positive mass,
  /// inertia, stiffness or ratio; a semitrailer without an axle behind the kingpin).
  explicit YawPlaneModel(const YawPlaneParams& p);
  const YawPlaneParams& params() const { return p_; }

  /// x' at state x, steering-wheel angle sw (rad, + left) and forward speed (m/s).
  State derivative(const State& x, double steering_wheel_rad, double speed_mps) const;
  YawPlaneOutputs outputs(const State& x, double steering_wheel_rad, double speed_mps) const;

  const State& state() const { return x_; }
  void reset(const State& x = State::Zero()) { x_ = x; }
  /// One RK4 step of dt_s with the steering and speed at the step's start, middle and end.
  void step_rk4(double dt_s, const std::array<double, 3>& steering_wheel_rad, const std::array<double, 3>& speed_mps);

 private:
  /// [v', r1', gamma'', F_hitch] and the slip-angle forces' sums at (x, delta, u).
  Eigen::Vector4d solve(const State& x, double delta_rad, double u_mps) const;

  YawPlaneParams p_;
  double c_m_ = 0.0;  ///< tractor CG to the hitch (+ = hitch behind the CG)
  double e_m_ = 0.0;  ///< hitch to the semitrailer's CG (+ = CG behind the hitch)
  Eigen::Matrix4d lhs_inverse_;
  State x_ = State::Zero();
};

}  // namespace wheelload::plant
