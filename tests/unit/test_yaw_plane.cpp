// The yaw-plane model's physics tests. The references are what any linear articulated vehicle
// obeys, worked out here from statics and kinematics, not from the model's equations: at low
// speed the kinematic yaw-rate gain v / L; in a steady turn the tractor's axles carry lateral
// forces in proportion to their static loads (the kingpin's included), which gives the
// understeer formula delta = L r / v + (W_f / C_f - W_r / C_r) a_y / g; a step steer settles;
// and a tractor-semitrailer amplifies a lane change's lateral acceleration rearward at the
// frequencies of the classic test (0.3-0.5 Hz).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "wheelload/plant/truck_plant.hpp"
#include "wheelload/plant/yaw_plane.hpp"

namespace wp = wheelload::plant;
namespace wo = wheelload::observer;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;

// A three-axle set-up: steer axle at 0, one drive axle at -xr, kingpin at xh, the semitrailer's
// one axle at xt; bodies' CGs at x1 and x2.
struct Simple {
  double m1 = 8000.0, I1 = 25000.0, x1 = -1.5;
  double m2 = 25000.0, I2 = 300000.0, x2 = -8.0;
  double xr = -3.8, xh = -3.4, xt = -13.0;
  double Cf = 0.0, Cr = 0.0, Ct = 0.0;
  // Static axle loads by the beam statics of each body (N).
  double kingpin_N() const { return m2 * kG * (x2 - xt) / (xh - xt); }
  double front_N() const { return (m1 * kG * (x1 - xr) + kingpin_N() * (xh - xr)) / (0.0 - xr); }
  double rear_N() const { return m1 * kG + kingpin_N() - front_N(); }
  double trailer_N() const { return m2 * kG - kingpin_N(); }
  wp::YawPlaneParams params() const {
    wp::YawPlaneParams p;
    p.tractor_mass_kg = m1;
    p.tractor_yaw_inertia_kgm2 = I1;
    p.tractor_cg_x_m = x1;
    p.semitrailer_mass_kg = m2;
    p.semitrailer_yaw_inertia_kgm2 = I2;
    p.semitrailer_cg_x_m = x2;
    p.hitch_x_m = xh;
    p.axle_count = 3;
    p.axle[0] = {0.0, Cf, 0, true};
    p.axle[1] = {xr, Cr, 0, false};
    p.axle[2] = {xt, Ct, 1, false};
    return p;
  }
};

// The steady state after a steering step, by running the model (RK4, 1 ms) until it settles.
wp::YawPlaneOutputs settle(const wp::YawPlaneModel& m0, double sw_rad, double u_mps, double seconds = 40.0) {
  wp::YawPlaneModel m = m0;
  m.reset();
  const double dt = 0.001;
  for (int k = 0; k < static_cast<int>(seconds / dt); ++k) m.step_rk4(dt, {sw_rad, sw_rad, sw_rad}, {u_mps, u_mps, u_mps});
  return m.outputs(m.state(), sw_rad, u_mps);
}

wp::YawPlaneParams reference_truck() {
  const wp::TruckDescription d = wp::describe_truck(wo::reference_vehicle());
  const wp::TruckPlant plant(d);
  return wp::yaw_plane_params(d, plant.static_tyre_load_N());
}

// The peak |a_y| of tractor and semitrailer over a single sine of the steering wheel at f_hz.
std::pair<double, double> lane_change_peaks(const wp::YawPlaneParams& p, double f_hz, double u_mps) {
  wp::YawPlaneModel m(p);
  const double dt = 0.001, amp = 0.5;
  const auto sw = [&](double t) { return t < 1.0 / f_hz ? amp * std::sin(2.0 * kPi * f_hz * t) : 0.0; };
  double a1 = 0.0, a2 = 0.0;
  for (int k = 0; k < static_cast<int>((1.0 / f_hz + 6.0) / dt); ++k) {
    const double t = k * dt;
    m.step_rk4(dt, {sw(t), sw(t + 0.5 * dt), sw(t + dt)}, {u_mps, u_mps, u_mps});
    const wp::YawPlaneOutputs o = m.outputs(m.state(), sw(t + dt), u_mps);
    a1 = std::max(a1, std::abs(o.tractor_lateral_accel_mps2));
    a2 = std::max(a2, std::abs(o.semitrailer_lateral_accel_mps2));
  }
  return {a1, a2};
}
}  // namespace

TEST(YawPlane, AtLowSpeedTheYawRateGainIsKinematic) {
  Simple s;
  s.Cf = 6.0 * s.front_N();
  s.Cr = 6.0 * s.rear_N();
  s.Ct = 6.0 * s.trailer_N();
  const wp::YawPlaneModel m(s.params());
  const double u = 2.0, sw = 2.0;  // 2 rad at the wheel: 0.1 rad at the road
  const wp::YawPlaneOutputs o = settle(m, sw, u, 120.0);  // the semitrailer follows over ~10 m / u
  const double L = 0.0 - s.xr;
  EXPECT_NEAR(o.tractor_yaw_rate_radps / o.road_wheel_angle_rad, u / L, 0.005 * u / L);
  // Steady: both bodies turn at one rate, each CG's lateral acceleration is v r.
  EXPECT_NEAR(o.semitrailer_yaw_rate_radps, o.tractor_yaw_rate_radps, 1e-6);
  EXPECT_NEAR(o.tractor_lateral_accel_mps2, u * o.tractor_yaw_rate_radps, 1e-6);
  // The kinematic articulation: the semitrailer's axle tracks inside, gamma = (xh - xt) r / u
  // plus the tractor's side-slip at the kingpin's offset from the rear axle.
  const double r = o.tractor_yaw_rate_radps;
  EXPECT_NEAR(o.articulation_rad, ((s.xh - s.xt) + (s.xr - s.xh)) * r / u, 0.01 * std::abs(o.articulation_rad));
}

TEST(YawPlane, SteadyTurnMatchesTheArticulatedUndersteerFormula) {
  // Front-heavy for its tyres (the steer axle's load per unit cornering stiffness the larger:
  // understeer), then rear-heavy (oversteer, below its critical speed of about 36 m/s).
  for (const bool front_heavy : {true, false}) {
    Simple s;
    s.Cf = (front_heavy ? 5.5 : 6.5) * s.front_N();
    s.Cr = (front_heavy ? 6.5 : 5.5) * s.rear_N();
    s.Ct = 6.0 * s.trailer_N();
    const wp::YawPlaneModel m(s.params());
    const double L = 0.0 - s.xr;
    const double K = (s.front_N() / s.Cf - s.rear_N() / s.Cr) / kG;  // rad per m/s^2
    for (const double u : {15.0, 25.0}) {
      const wp::YawPlaneOutputs o = settle(m, 0.4, u);
      const double gain = o.tractor_yaw_rate_radps / o.road_wheel_angle_rad;
      SCOPED_TRACE(testing::Message() << (front_heavy ? "front" : "rear") << "-heavy, u = " << u);
      EXPECT_NEAR(gain, 1.0 / (L / u + K * u), 0.002 * gain);
      if (front_heavy) {
        EXPECT_GT(K, 0.0);
        EXPECT_LT(gain, u / L);  // understeer
      } else {
        EXPECT_LT(K, 0.0);
        EXPECT_GT(gain, u / L);  // oversteer
      }
    }
  }
}

TEST(YawPlane, ReferenceTruckStepSteerSettlesAndUndersteers) {
  const wp::YawPlaneModel m(reference_truck());
  const double u = 80.0 / 3.6, sw = 0.5;
  wp::YawPlaneModel run = m;
  const double dt = 0.001;
  double a_prev = 0.0, a_max = 0.0;
  for (int k = 0; k < 20000; ++k) {
    run.step_rk4(dt, {sw, sw, sw}, {u, u, u});
    const double a = run.outputs(run.state(), sw, u).tractor_lateral_accel_mps2;
    ASSERT_TRUE(std::isfinite(a));
    a_max = std::max(a_max, a);
    if (k == 14999) a_prev = a;
  }
  const wp::YawPlaneOutputs o = run.outputs(run.state(), sw, u);
  EXPECT_NEAR(o.tractor_lateral_accel_mps2, a_prev, 1e-4 * std::abs(a_prev));  // settled over the last 5 s
  EXPECT_LT(run.derivative(run.state(), sw, u).norm(), 1e-6);
  EXPECT_GT(o.tractor_lateral_accel_mps2, 0.0);  // + steering is a left turn
  EXPECT_GT(o.articulation_rad, 0.0);
  EXPECT_LT(a_max, 1.3 * o.tractor_lateral_accel_mps2);  // a damped rise, no growing swing
  // Understeer: below the kinematic gain of the wheelbase to the drive tandem's centre.
  const wp::YawPlaneParams& p = m.params();
  const double L = p.axle[0].x_m - 0.5 * (p.axle[1].x_m + p.axle[2].x_m);
  EXPECT_LT(o.tractor_yaw_rate_radps / o.road_wheel_angle_rad, u / L);
}

TEST(YawPlane, ReferenceTruckLaneChangeAmplifiesRearward) {
  const wp::YawPlaneParams p = reference_truck();
  for (const double f : {0.3, 0.4, 0.5}) {
    const auto [a1, a2] = lane_change_peaks(p, f, 88.0 / 3.6);
    SCOPED_TRACE(testing::Message() << f << " Hz: tractor " << a1 << ", semitrailer " << a2);
    EXPECT_GT(a2 / a1, 1.0);
    EXPECT_LT(a2 / a1, 2.0);  // a tractor-semitrailer, not a multi-trailer train
  }
}

TEST(YawPlane, RejectsParametersItCannotSimulate) {
  Simple s;
  s.Cf = s.Cr = s.Ct = 1e6;
  wp::YawPlaneParams p = s.params();
  p.semitrailer_yaw_inertia_kgm2 = 0.0;
  EXPECT_THROW(wp::YawPlaneModel{p}, std::invalid_argument);
  p = s.params();
  p.axle[1].cornering_stiffness_N_per_rad = -1.0;
  EXPECT_THROW(wp::YawPlaneModel{p}, std::invalid_argument);
  p = s.params();
  p.axle[2].x_m = p.hitch_x_m + 1.0;  // the semitrailer's axle ahead of the kingpin
  EXPECT_THROW(wp::YawPlaneModel{p}, std::invalid_argument);
}
