#include "wheelload/harness/steer_drive.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace wheelload::harness {

SteerDrive::SteerDrive(const scenario::Manoeuvre& m, const std::vector<scenario::SpeedPoint>& speed,
                       const plant::YawPlaneParams& p, double duration_s, double dt_s)
    : m_(m), dt_s_(dt_s), steering_ratio_(p.steering_ratio) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0) || !(std::isfinite(duration_s) && duration_s >= 0.0)) {
    throw std::invalid_argument(fmt::format("steering drive: dt_s {} and duration_s {} must be positive and finite", dt_s, duration_s));
  }
  plant::YawPlaneModel model(p);
  const auto n = static_cast<std::size_t>(std::ceil(duration_s / dt_s)) + 3;
  table_.reserve(n);
  const auto sw = [&](double t) { return scenario::steering_wheel_angle_rad(m_, t); };
  const auto u = [&](double t) { return scenario::speed_mps(speed, t); };
  table_.push_back(model.outputs(model.state(), sw(0.0), u(0.0)));
  for (std::size_t k = 1; k < n; ++k) {
    const double t = static_cast<double>(k - 1) * dt_s;
    model.step_rk4(dt_s, {sw(t), sw(t + 0.5 * dt_s), sw(t + dt_s)}, {u(t), u(t + 0.5 * dt_s), u(t + dt_s)});
    table_.push_back(model.outputs(model.state(), sw(t + dt_s), u(t + dt_s)));
  }
}

plant::YawPlaneOutputs SteerDrive::at(double t_s) const {
  const double pos = std::clamp(t_s / dt_s_, 0.0, static_cast<double>(table_.size() - 1));
  const auto i = std::min(static_cast<std::size_t>(pos), table_.size() - 2);
  const double w = pos - static_cast<double>(i);
  const plant::YawPlaneOutputs& a = table_[i];
  const plant::YawPlaneOutputs& b = table_[i + 1];
  const auto mix = [w](double x, double y) { return x + w * (y - x); };
  plant::YawPlaneOutputs o;
  o.tractor_lateral_accel_mps2 = mix(a.tractor_lateral_accel_mps2, b.tractor_lateral_accel_mps2);
  o.tractor_yaw_rate_radps = mix(a.tractor_yaw_rate_radps, b.tractor_yaw_rate_radps);
  o.semitrailer_lateral_accel_mps2 = mix(a.semitrailer_lateral_accel_mps2, b.semitrailer_lateral_accel_mps2);
  o.semitrailer_yaw_rate_radps = mix(a.semitrailer_yaw_rate_radps, b.semitrailer_yaw_rate_radps);
  o.articulation_rad = mix(a.articulation_rad, b.articulation_rad);
  o.road_wheel_angle_rad = steering_wheel_angle_rad(t_s) / steering_ratio_;
  return o;
}

}  // namespace wheelload::harness
