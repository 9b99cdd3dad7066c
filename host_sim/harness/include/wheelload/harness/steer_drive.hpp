#pragma once
/// A steering-driven drive (scenario::steering_driven()): the scenario's steering-wheel angle
/// and speed run through the yaw-plane model (plant/yaw_plane.hpp) once, ahead of the plant,
/// and the harness reads each body's lateral acceleration and yaw rate from it at any instant
/// (the plant's RK4 asks between the observer's steps). The yaw plane does not feel the roll
/// plane (no load transfer, no roll steer), so running it first is exact for this model.
#include <vector>

#include "wheelload/plant/yaw_plane.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace wheelload::harness {

class SteerDrive {
 public:
  /// Integrates the model (RK4, step dt_s, from rest at t = 0) over [0, duration_s + 2 dt_s].
  /// Throws std::invalid_argument for parameters the model cannot simulate or a bad dt_s.
  SteerDrive(const scenario::Manoeuvre& m, const std::vector<scenario::SpeedPoint>& speed,
             const plant::YawPlaneParams& p, double duration_s, double dt_s);

  /// The model's outputs at t (linear between its steps; held before 0 and after the end). The
  /// steering-wheel angle is the manoeuvre's own at t (road_wheel_angle_rad that over the ratio).
  plant::YawPlaneOutputs at(double t_s) const;
  double steering_wheel_angle_rad(double t_s) const { return scenario::steering_wheel_angle_rad(m_, t_s); }

 private:
  scenario::Manoeuvre m_;
  double dt_s_;
  double steering_ratio_;
  std::vector<plant::YawPlaneOutputs> table_;
};

}  // namespace wheelload::harness
