#include "wheelload/plant/yaw_plane.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/LU>
#include <fmt/format.h>

namespace wheelload::plant {

YawPlaneParams yaw_plane_params(const TruckDescription& d, const std::array<double, kStationCount>& static_tyre_load_N) {
  YawPlaneParams p;
  for (int b = 0; b < 2; ++b) {
    const TruckBody& body = b == 0 ? d.tractor : d.semitrailer;
    double m = body.mass_kg, mx = body.mass_kg * body.cg_x_m;
    for (const RealAxle& a : d.axle) {
      if (a.body != b) continue;
      m += 2.0 * a.unsprung_mass_kg;
      mx += 2.0 * a.unsprung_mass_kg * a.x_m;
    }
    const double x = mx / m;
    // The sprung body's own yaw inertia: dynamic index 1 (its mass as if over its two supports,
    // k^2 = a b with a, b the CG's distances to them): the tractor on its steer axle and its
    // drive group's centre, the semitrailer on the kingpin and its axle group's centre
    // (docs/plant.md says why not the pitch inertia).
    double front = 0.0, rear = 0.0, n = 0.0;
    if (b == 0) {
      for (const RealAxle& a : d.axle) {
        if (a.body == 0 && a.group == 0) front = a.x_m;
        if (a.body == 0 && a.group != 0) { rear += a.x_m; n += 1.0; }
      }
    } else {
      front = d.fifth_wheel_x_m;
      for (const RealAxle& a : d.axle) {
        if (a.body == 1) { rear += a.x_m; n += 1.0; }
      }
    }
    rear /= n;
    const double k2 = std::max(0.0, (front - body.cg_x_m) * (body.cg_x_m - rear));
    // Parallel-axis rule about the combined CG; the axles as point masses.
    double I = body.mass_kg * k2 + body.mass_kg * (body.cg_x_m - x) * (body.cg_x_m - x);
    for (const RealAxle& a : d.axle) {
      if (a.body == b) I += 2.0 * a.unsprung_mass_kg * (a.x_m - x) * (a.x_m - x);
    }
    (b == 0 ? p.tractor_mass_kg : p.semitrailer_mass_kg) = m;
    (b == 0 ? p.tractor_yaw_inertia_kgm2 : p.semitrailer_yaw_inertia_kgm2) = I;
    (b == 0 ? p.tractor_cg_x_m : p.semitrailer_cg_x_m) = x;
  }
  p.hitch_x_m = d.fifth_wheel_x_m;
  for (int j = 0; j < kRealAxleCount; ++j) {
    const double load_N = static_tyre_load_N[station(j, 0)] + static_tyre_load_N[station(j, 1)];
    const bool steered = j == 0;
    p.axle[j].x_m = d.axle[j].x_m;
    p.axle[j].body = d.axle[j].body;
    p.axle[j].steered = steered;
    p.axle[j].cornering_stiffness_N_per_rad =
        (steered ? kSteerAxleCorneringPerLoad_per_rad : kDualAxleCorneringPerLoad_per_rad) * load_N;
  }
  p.axle_count = kRealAxleCount;
  return p;
}

YawPlaneModel::YawPlaneModel(const YawPlaneParams& p) : p_(p) {
  const auto positive = [](double v, const char* field) {
    if (!(std::isfinite(v) && v > 0.0)) {
      throw std::invalid_argument(fmt::format("yaw-plane model: {} must be positive and finite, is {}", field, v));
    }
  };
  positive(p.tractor_mass_kg, "tractor_mass_kg");
  positive(p.tractor_yaw_inertia_kgm2, "tractor_yaw_inertia_kgm2");
  positive(p.semitrailer_mass_kg, "semitrailer_mass_kg");
  positive(p.semitrailer_yaw_inertia_kgm2, "semitrailer_yaw_inertia_kgm2");
  positive(p.steering_ratio, "steering_ratio");
  if (p.axle_count < 3 || p.axle_count > kRealAxleCount) {
    throw std::invalid_argument(fmt::format("yaw-plane model: axle_count must be 3..{}, is {}", kRealAxleCount, p.axle_count));
  }
  int behind_hitch = 0;
  for (int j = 0; j < p.axle_count; ++j) {
    positive(p.axle[j].cornering_stiffness_N_per_rad, "axle.cornering_stiffness_N_per_rad");
    if (p.axle[j].body == 1 && p.axle[j].x_m < p.hitch_x_m) ++behind_hitch;
  }
  if (behind_hitch == 0) {
    throw std::invalid_argument("yaw-plane model: the semitrailer needs an axle behind the kingpin (hitch_x_m)");
  }
  c_m_ = p.tractor_cg_x_m - p.hitch_x_m;
  e_m_ = p.hitch_x_m - p.semitrailer_cg_x_m;
  // The unknowns z = [v', r1', gamma'', F] (F: the kingpin's lateral force on the tractor) in the
  // four balances: tractor lateral and yaw, semitrailer lateral and yaw. The semitrailer CG's
  // lateral acceleration follows from the hinge: a2 = v' - (c + e) r1' + e gamma'' + u r1, and its
  // yaw acceleration r2' = r1' - gamma''.
  const double m1 = p.tractor_mass_kg, I1 = p.tractor_yaw_inertia_kgm2;
  const double m2 = p.semitrailer_mass_kg, I2 = p.semitrailer_yaw_inertia_kgm2;
  const double c = c_m_, e = e_m_;
  Eigen::Matrix4d A;
  A << m1, 0.0, 0.0, -1.0,          // m1 a1 = sum F1 + F
      0.0, I1, 0.0, c,              // I1 r1' = sum x F1 - c F (the hitch at -c from the CG)
      m2, -m2 * (c + e), m2 * e, 1.0,  // m2 a2 = sum F2 - F
      0.0, I2, -I2, e;              // I2 r2' = sum x F2 - e F (the hitch at +e from its CG)
  lhs_inverse_ = A.inverse();
}

Eigen::Vector4d YawPlaneModel::solve(const State& x, double delta, double u) const {
  const double v = x[0], r1 = x[1], gamma = x[2], gammad = x[3];
  const double r2 = r1 - gammad;
  // The semitrailer CG's lateral velocity in its own axes: the kingpin's (the tractor's motion
  // there, plus the forward speed seen at the articulation angle), less its yaw about the kingpin.
  const double v2 = v - c_m_ * r1 + u * gamma - e_m_ * r2;
  double F1 = 0.0, M1 = 0.0, F2 = 0.0, M2 = 0.0;
  for (int j = 0; j < p_.axle_count; ++j) {
    const YawPlaneAxle& a = p_.axle[j];
    if (a.body == 0) {
      const double xr = a.x_m - p_.tractor_cg_x_m;
      const double alpha = (v + xr * r1) / u - (a.steered ? delta : 0.0);
      const double F = -a.cornering_stiffness_N_per_rad * alpha;
      F1 += F;
      M1 += xr * F;
    } else {
      const double xr = a.x_m - p_.semitrailer_cg_x_m;
      const double alpha = (v2 + xr * r2) / u - (a.steered ? delta : 0.0);
      const double F = -a.cornering_stiffness_N_per_rad * alpha;
      F2 += F;
      M2 += xr * F;
    }
  }
  const Eigen::Vector4d rhs(F1 - p_.tractor_mass_kg * u * r1, M1, F2 - p_.semitrailer_mass_kg * u * r1, M2);
  return lhs_inverse_ * rhs;
}

YawPlaneModel::State YawPlaneModel::derivative(const State& x, double sw, double speed) const {
  const double u = std::max(speed, kMinSpeed_mps);
  const Eigen::Vector4d z = solve(x, sw / p_.steering_ratio, u);
  return State(z[0], z[1], x[3], z[2]);
}

YawPlaneOutputs YawPlaneModel::outputs(const State& x, double sw, double speed) const {
  const double u = std::max(speed, kMinSpeed_mps);
  const Eigen::Vector4d z = solve(x, sw / p_.steering_ratio, u);
  YawPlaneOutputs o;
  o.road_wheel_angle_rad = sw / p_.steering_ratio;
  o.tractor_yaw_rate_radps = x[1];
  o.semitrailer_yaw_rate_radps = x[1] - x[3];
  o.articulation_rad = x[2];
  o.tractor_lateral_accel_mps2 = z[0] + u * x[1];
  o.semitrailer_lateral_accel_mps2 = z[0] - (c_m_ + e_m_) * z[1] + e_m_ * z[2] + u * x[1];
  return o;
}

void YawPlaneModel::step_rk4(double dt, const std::array<double, 3>& sw, const std::array<double, 3>& u) {
  const State k1 = derivative(x_, sw[0], u[0]);
  const State k2 = derivative(x_ + 0.5 * dt * k1, sw[1], u[1]);
  const State k3 = derivative(x_ + 0.5 * dt * k2, sw[1], u[1]);
  const State k4 = derivative(x_ + dt * k3, sw[2], u[2]);
  x_ += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace wheelload::plant
