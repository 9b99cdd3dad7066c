// The truck plant's own physics tests. Nothing here uses the plant's formulas: the checks are
// the balances any truck obeys (its tyres carry its weight, on a grade too; in a steady turn
// and in steady braking the moments of the tyre loads balance those of the masses' d'Alembert
// forces about the road), energy conservation when nothing dissipates, the symmetry of a
// symmetric drive, and agreement with the independent 10-dof plant in the limit where the
// two describe the same vehicle (pitch locked, axle groups lumped, springs at the track).
//
// The same tests are built against two mutants of the plant (a sign and a parameter broken,
// host_sim/plant/CMakeLists.txt) and must fail there: tests/CMakeLists.txt runs them with
// WILL_FAIL.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>
#include <utility>
#include <vector>

#include "wheelload/plant/plant.hpp"
#include "wheelload/plant/truck_plant.hpp"

namespace wp = wheelload::plant;
namespace wo = wheelload::observer;
namespace ti = wheelload::plant::truck_index;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;

wp::TruckDescription reference() { return wp::describe_truck(wo::reference_vehicle()); }

double sum(const std::array<double, wp::kStationCount>& a) { return std::accumulate(a.begin(), a.end(), 0.0); }

double total_mass_kg(const wp::TruckDescription& d) {
  double m = d.tractor.mass_kg + d.semitrailer.mass_kg;
  for (const auto& a : d.axle) m += 2.0 * a.unsprung_mass_kg;
  return m;
}

// Every mass of the truck as a point (x, y, height) where it is now, with its mass: the two
// bodies' CGs and the axles' two wheel-station masses. Positions from the plant's state
// through the geometry a reader can check by hand: the body rolls about its roll axis (so its
// CG moves sideways by e sin(roll) and heaves with its coordinate), the axles at their centres.
struct Mass {
  double m, x, y, h;
};
std::vector<Mass> masses(const wp::TruckPlant& p) {
  const wp::TruckDescription& d = p.description();
  const auto& q = p.q();
  std::vector<Mass> out;
  for (int b = 0; b < 2; ++b) {
    const wp::TruckBody& body = b == 0 ? d.tractor : d.semitrailer;
    const double e = body.cg_height_m - d.roll_axis_height_m;
    out.push_back({body.mass_kg, body.cg_x_m, -e * std::sin(q[ti::roll(b)]), body.cg_height_m + q[ti::heave(b)]});
  }
  for (int j = 0; j < wp::kRealAxleCount; ++j) {
    const auto& a = d.axle[j];
    out.push_back({2.0 * a.unsprung_mass_kg, a.x_m, 0.0, d.wheel_centre_height_m + q[ti::axle_heave(j)]});
  }
  return out;
}

// Tyre contact positions (x, y) of each station.
double station_x(const wp::TruckDescription& d, int st) { return d.axle[st / 2].x_m; }
double station_y(const wp::TruckDescription& d, int st) {
  const auto& a = d.axle[st / 2];
  return (st % 2 == 0 ? 1.0 : -1.0) * a.half_track_m;
}

// The d'Alembert force per unit mass in the road's frame: gravity minus the path acceleration.
struct F3 {
  double x, y, z;
};
F3 specific(const wp::TruckInputs& in) {
  return {-kG * std::sin(in.grade_rad) - in.longitudinal_accel_mps2,
          -kG * std::cos(in.grade_rad) * std::sin(in.cross_slope_rad) - in.lateral_accel_mps2,
          -kG * std::cos(in.grade_rad) * std::cos(in.cross_slope_rad)};
}

wp::TruckInputs level() { return {}; }

}  // namespace

TEST(TruckPlant, DesignStateIsAtRestAndItsTyresCarryTheWeight) {
  const wp::TruckDescription d = reference();
  wp::TruckPlant p(d);
  const wp::TruckVector a = p.accelerations(level());
  EXPECT_LT(a.cwiseAbs().maxCoeff(), 1e-9);
  const wp::TruckOutputs o = p.outputs(level());
  EXPECT_NEAR(sum(o.tyre_load_N), total_mass_kg(d) * kG, 1e-6 * total_mass_kg(d) * kG);
  // Left and right carry the same; the kingpin carries the semitrailer's front share.
  for (int j = 0; j < wp::kRealAxleCount; ++j) EXPECT_DOUBLE_EQ(o.tyre_load_N[2 * j], o.tyre_load_N[2 * j + 1]);
  EXPECT_GT(o.kingpin_load_N, 0.0);
  EXPECT_LT(o.kingpin_load_N, d.semitrailer.mass_kg * kG);
  // A truck at rest reads +g on its accelerometer's z axis and nothing else.
  EXPECT_NEAR(o.tractor_imu.accel_z_mps2, kG, 1e-9);
  EXPECT_NEAR(o.tractor_imu.accel_x_mps2, 0.0, 1e-9);
}

TEST(TruckPlant, OnAGradeAndCrossSlopeTheTyresCarryTheNormalWeightAndTheMomentsBalance) {
  const wp::TruckDescription d = reference();
  wp::TruckPlant p(d);
  wp::TruckInputs in;
  in.grade_rad = std::atan(0.08);        // 8 % uphill
  in.cross_slope_rad = std::atan(0.03);  // 3 % crossfall, left side higher
  p.start_at_rest(in);
  const wp::TruckOutputs o = p.outputs(in);
  const double W = total_mass_kg(d) * kG;
  EXPECT_NEAR(sum(o.tyre_load_N), W * std::cos(in.grade_rad) * std::cos(in.cross_slope_rad), 1e-6 * W);
  // Moments about the road point under the front axle's centre (lateral and longitudinal axes).
  const F3 f = specific(in);
  double tyre_my = 0.0, tyre_mx = 0.0, mass_my = 0.0, mass_mx = 0.0;
  for (int st = 0; st < wp::kStationCount; ++st) {
    tyre_my += station_x(d, st) * o.tyre_load_N[st];
    tyre_mx += station_y(d, st) * o.tyre_load_N[st];
  }
  for (const Mass& m : masses(p)) {
    mass_my += m.m * (m.h * f.x - m.x * f.z);
    mass_mx += m.m * (m.h * f.y - m.y * f.z);
  }
  EXPECT_NEAR(tyre_my, mass_my, 1e-4 * W);  // N m
  EXPECT_NEAR(tyre_mx, mass_mx, 1e-4 * W);
  // Uphill the load moves back: the steer axle carries less than on the level.
  EXPECT_LT(o.tyre_load_N[0] + o.tyre_load_N[1], p.static_tyre_load_N()[0] + p.static_tyre_load_N()[1]);
  // Crossfall with the left side higher: the right side carries more.
  EXPECT_GT(o.tyre_load_N[1], o.tyre_load_N[0]);
  // The slope sensor sees the grade (nose up: ISO pitch negative) and the crossfall.
  EXPECT_NEAR(o.tractor_imu.pitch_rad, -in.grade_rad, 0.01);
  EXPECT_NEAR(o.tractor_imu.roll_rad, in.cross_slope_rad, 0.01);
}

TEST(TruckPlant, SteadyTurnRollMomentBalanceIncludesTheBodiesSidewaysShift) {
  const wp::TruckDescription d = reference();
  wp::TruckPlant p(d);
  wp::TruckInputs in;
  in.lateral_accel_mps2 = 3.0;  // a left turn
  p.start_at_rest(in);
  const wp::TruckOutputs o = p.outputs(in);
  const F3 f = specific(in);
  double tyre_mx = 0.0, mass_mx = 0.0, right = 0.0, left = 0.0;
  for (int st = 0; st < wp::kStationCount; ++st) {
    tyre_mx += station_y(d, st) * o.tyre_load_N[st];
    (st % 2 == 0 ? left : right) += o.tyre_load_N[st];
  }
  for (const Mass& m : masses(p)) mass_mx += m.m * (m.h * f.y - m.y * f.z);
  // To 0.1 % of the moment: the heights at which the horizontal forces act move with the
  // suspension by millimetres, which the hand count above leaves out (a second-order term).
  EXPECT_NEAR(tyre_mx, mass_mx, 1e-3 * std::abs(mass_mx));
  const double W = total_mass_kg(d) * kG;
  // The outer (right) wheels carry more; the bodies lean out (right side down, left side up:
  // ISO roll > 0).
  EXPECT_GT(right, left);
  EXPECT_GT(o.body_roll_rad[0], 0.0);
  EXPECT_GT(o.body_roll_rad[1], 0.0);
  // The CG's sideways shift matters: without it the moment is smaller by m g e sin(roll).
  double shift_moment = 0.0;
  for (const Mass& m : masses(p)) shift_moment += -m.m * m.y * f.z;
  EXPECT_GT(std::abs(shift_moment), 20.0 * 1e-4 * W);
  // An accelerometer on the frame reads the lateral specific force, tilted by the roll.
  EXPECT_NEAR(o.tractor_imu.accel_y_mps2, in.lateral_accel_mps2 * std::cos(o.body_roll_rad[0]) +
                                              kG * std::sin(o.body_roll_rad[0]), 0.02);
}

TEST(TruckPlant, SteadyBrakingPitchMomentBalanceMovesLoadForward) {
  const wp::TruckDescription d = reference();
  wp::TruckPlant p(d);
  wp::TruckInputs in;
  in.longitudinal_accel_mps2 = -3.0;
  p.start_at_rest(in);
  const wp::TruckOutputs o = p.outputs(in);
  const F3 f = specific(in);
  double tyre_my = 0.0, mass_my = 0.0;
  for (int st = 0; st < wp::kStationCount; ++st) tyre_my += station_x(d, st) * o.tyre_load_N[st];
  for (const Mass& m : masses(p)) mass_my += m.m * (m.h * f.x - m.x * f.z);
  const double W = total_mass_kg(d) * kG;
  EXPECT_NEAR(tyre_my, mass_my, 1e-4 * W);
  EXPECT_NEAR(sum(o.tyre_load_N), W, 1e-6 * W);
  // Braking loads the steer axle, unloads the rearmost semitrailer axle, pitches nose down.
  EXPECT_GT(o.tyre_load_N[0], p.static_tyre_load_N()[0] * 1.05);
  EXPECT_LT(o.tyre_load_N[10], p.static_tyre_load_N()[10]);
  EXPECT_GT(o.body_pitch_rad[0], 0.0);
  EXPECT_GT(o.body_pitch_rad[1], 0.0);
  // The accelerometer reads the deceleration (specific force backward: -3 along x).
  EXPECT_NEAR(o.tractor_imu.accel_x_mps2, -3.0, 0.1);
}

TEST(TruckPlant, WithoutDampingEnergyIsConserved) {
  wp::TruckDescription d = reference();
  for (auto& a : d.axle) a.damper_compression_Ns_per_m = a.damper_rebound_Ns_per_m = a.tyre_damping_Ns_per_m = 0.0;
  d.fifth_wheel_vertical_damping_Ns_per_m = d.fifth_wheel_roll_damping_Nms_per_rad = 0.0;
  // (tractor, semitrailer) lateral accelerations; NaN: the semitrailer shares the tractor's.
  const double same = std::nan("");
  for (const auto& [ay, ay2] : {std::pair{0.0, same}, std::pair{2.0, same}, std::pair{1.0, 3.0}}) {
    wp::TruckPlant p(d);
    wp::TruckInputs in;
    in.lateral_accel_mps2 = ay;  // a constant input keeps the system conservative
    in.semitrailer_lateral_accel_mps2 = ay2;
    p.start_at_rest(in);
    wp::TruckVector q = p.q(), qd = wp::TruckVector::Zero();
    q[ti::heave(0)] += 0.03;
    q[ti::roll(1)] += 0.02;
    q[ti::pitch(0)] += 0.004;
    q[ti::pitch(1)] -= 0.003;
    q[ti::axle_roll(3)] += 0.01;
    qd[ti::heave(1)] = 0.1;
    p.set_state(q, qd);
    const double E0 = p.energy_J(in);
    ASSERT_GT(E0, 100.0);
    double worst = 0.0;
    for (int k = 0; k < 10000; ++k) {  // 2 s at 5 kHz
      p.step_rk4(2e-4, in, in, in);
      worst = std::max(worst, std::abs(p.energy_J(in) - E0));
    }
    EXPECT_LT(worst, 1e-5 * E0) << "lateral accel " << ay << ", semitrailer " << ay2;
    // And something moved: the energy passed between the bodies and the axles.
    EXPECT_GT(std::abs(p.q()[ti::heave(0)] - q[ti::heave(0)]), 1e-3);
  }
}

TEST(TruckPlant, SymmetricDriveStaysSymmetric) {
  wp::TruckPlant p(reference());
  double worst_roll = 0.0, worst_lr_N = 0.0;
  for (int k = 0; k < 10000; ++k) {  // 2 s over a bump under both wheel paths, braking
    const auto inputs = [&](double t) {
      wp::TruckInputs in;
      for (int st = 0; st < wp::kStationCount; ++st) {
        const double delay = -p.description().axle[st / 2].x_m / 20.0;  // 20 m/s
        const double tt = t - 0.2 - delay;
        const bool on = tt > 0.0 && tt < 0.05;
        in.road_m[st] = on ? 0.03 * std::sin(kPi * tt / 0.05) : 0.0;
        in.road_rate_mps[st] = on ? 0.03 * kPi / 0.05 * std::cos(kPi * tt / 0.05) : 0.0;
      }
      in.longitudinal_accel_mps2 = t > 1.0 ? -2.0 : 0.0;
      return in;
    };
    const double t = k * 2e-4;
    p.step_rk4(2e-4, inputs(t), inputs(t + 1e-4), inputs(t + 2e-4));
    const wp::TruckOutputs o = p.outputs(inputs(t + 2e-4));
    for (int b = 0; b < 2; ++b) worst_roll = std::max(worst_roll, std::abs(p.q()[ti::roll(b)]));
    for (int j = 0; j < wp::kRealAxleCount; ++j) {
      worst_roll = std::max(worst_roll, std::abs(p.q()[ti::axle_roll(j)]));
      worst_lr_N = std::max(worst_lr_N, std::abs(o.tyre_load_N[2 * j] - o.tyre_load_N[2 * j + 1]));
    }
  }
  EXPECT_LT(worst_roll, 1e-12);
  EXPECT_LT(worst_lr_N, 1e-6);
  EXPECT_GT(std::abs(p.q()[ti::pitch(0)]), 1e-4);  // the braking did pitch it
}

TEST(TruckPlant, AgreesWithTheTenDofPlantWhenPitchIsLockedAndAxlesLumped) {
  // The limit in which both describe one vehicle: one axle per group at the group centre,
  // springs at the track (so no anti-roll bar), pitch locked by huge pitch inertias, the
  // fifth wheel at the roll axis's height (the 10-dof model's lateral coupling acts there).
  const wo::VehicleParams v = wo::reference_vehicle();
  wp::TruckDetails det = wp::reference_truck_details();
  for (int g = 0; g < 3; ++g) det.spring_half_spacing_m[g] = v.axle[g].half_track_m;
  det.tractor_pitch_inertia_kgm2 = det.semitrailer_pitch_inertia_kgm2 = 1e12;
  det.fifth_wheel_height_m = v.roll_axis_height_m;
  // The plant has six axles; two identical axles at one place, each with half the group's
  // rates and masses, are exactly the lumped group.
  det.axles_in_group = {2, 2, 2};
  const auto lumped_offsets = std::array<double, 3>{0.0, 0.0, 0.0};
  det.axle_offsets_m = {lumped_offsets, lumped_offsets, lumped_offsets};
  wp::TruckDescription d = wp::describe_truck(v, det);
  wp::TruckPlant truck(d);
  auto ten = wp::make_plant(wp::PlantKind::kTenDof, v);
  // The road fades in from flat over the first 0.5 s: both start at their design state (a
  // pitch-locked body started on an uneven road would keep whatever pitch it started with).
  const auto road_at = [](double t, int group, int side) {
    const double x = 20.0 * t - (group == 0 ? 0.0 : group == 1 ? 4.78 : 7.63);
    const double fade = std::clamp(t / 0.5, 0.0, 1.0);
    return fade * (0.008 * std::sin(2 * kPi * x / 7.0 + side) + 0.004 * std::sin(2 * kPi * x / 2.3 + 2 * side));
  };
  const auto ay_at = [](double t) { return t > 1.0 ? 2.0 * std::sin(2 * kPi * (t - 1.0) / 3.0) : 0.0; };
  const auto truck_in = [&](double t) {
    wp::TruckInputs in;
    for (int st = 0; st < wp::kStationCount; ++st) {
      const int g = d.axle[st / 2].group;
      in.road_m[st] = road_at(t, g, st % 2);
      in.road_rate_mps[st] = (road_at(t + 1e-6, g, st % 2) - road_at(t - 1e-6, g, st % 2)) / 2e-6;
    }
    in.lateral_accel_mps2 = ay_at(t);
    return in;
  };
  const auto ten_in = [&](double t) {
    wp::Plant::Inputs in;
    for (int i = 0; i < wo::kWheelCount; ++i) {
      in.road_m[i] = road_at(t, i / 2, i % 2);
      in.road_rate_mps[i] = (road_at(t + 1e-6, i / 2, i % 2) - road_at(t - 1e-6, i / 2, i % 2)) / 2e-6;
    }
    in.lateral_accel_mps2 = ay_at(t);
    return in;
  };
  truck.start_at_rest(truck_in(0.0));
  ten->start_at_rest(ten_in(0.0));
  const double dt = 2e-4;
  std::array<double, 6> sq{};
  int n = 0;
  const auto st = wo::static_loads(v);
  for (int k = 0; k < 25000; ++k) {  // 5 s
    const double t = k * dt;
    truck.step_rk4(dt, truck_in(t), truck_in(t + 0.5 * dt), truck_in(t + dt));
    ten->advance(t, dt, ten_in);
    if (k % 10 == 0) {
      const auto a = truck.outputs(truck_in(t + dt));
      const auto b = ten->outputs(ten_in(t + dt));
      for (int i = 0; i < 6; ++i) sq[i] += std::pow((a.seed_wheel_load_N[i] - b.load_N[i]) / st.wheel_N[i], 2);
      ++n;
    }
  }
  for (int i = 0; i < 6; ++i) {
    const double rms_pct = 100.0 * std::sqrt(sq[i] / n);
    // Stated tolerance: 0.05 % of static load RMS over a drive whose dynamic loads are 5-15 %
    // (measured: 0.001 % or less; the two formulations differ only in rounding).
    EXPECT_LT(rms_pct, 0.05) << "wheel " << i;
    std::printf("wheel %d: truck plant vs 10-dof plant %.3f %% of static RMS\n", i, rms_pct);
  }
}

TEST(TruckPlant, RejectsADescriptionItCannotSimulate) {
  wp::TruckDetails det = wp::reference_truck_details();
  det.spring_half_spacing_m[1] = 2.0;
  EXPECT_THROW(wp::describe_truck(wo::reference_vehicle(), det), std::invalid_argument);
  wp::TruckDescription d = reference();
  d.axle[2].tyre_rate_N_per_m = std::nan("");
  EXPECT_THROW(wp::TruckPlant{d}, std::invalid_argument);
  // Past the rollover threshold there is no equilibrium to start from.
  wp::TruckPlant p(reference());
  wp::TruckInputs in;
  in.lateral_accel_mps2 = 9.0;
  EXPECT_THROW(p.start_at_rest(in), std::runtime_error);
}

// Each body with its own lateral acceleration (a yaw-plane model's tractor and semitrailer):
// at rest in the steady state the tyres carry the weight, and the roll moments about the road
// balance with each mass's d'Alembert force at its own body's acceleration (the internal
// forces, the fifth wheel's included, cancel in the sum; the tyres' lateral forces act at the
// road). The balance with one common acceleration must not hold: the test tells them apart.
TEST(TruckPlant, SteadyTurnWithEachBodysOwnLateralAccelerationBalancesPerBody) {
  const wp::TruckDescription d = reference();
  wp::TruckPlant p(d);
  wp::TruckInputs in;
  in.lateral_accel_mps2 = 1.0;
  in.semitrailer_lateral_accel_mps2 = 2.5;
  p.start_at_rest(in);
  const wp::TruckOutputs o = p.outputs(in);
  const double W = total_mass_kg(d) * kG;
  EXPECT_NEAR(sum(o.tyre_load_N), W, 1e-6 * W);
  const auto roll_moment_residual = [&](double a_tractor, double a_trailer) {
    double tyre_mx = 0.0, mass_mx = 0.0;
    for (int st = 0; st < wp::kStationCount; ++st) tyre_mx += station_y(d, st) * o.tyre_load_N[st];
    const std::vector<Mass> ms = masses(p);
    for (std::size_t i = 0; i < ms.size(); ++i) {
      // masses(): tractor, semitrailer, then the axles in order.
      const int body = i < 2 ? static_cast<int>(i) : d.axle[i - 2].body;
      const double fy = -(body == 0 ? a_tractor : a_trailer), fz = -kG;
      mass_mx += ms[i].m * (ms[i].h * fy - ms[i].y * fz);
    }
    return tyre_mx - mass_mx;
  };
  double moment_scale = 0.0;
  for (const Mass& m : masses(p)) moment_scale += m.m * m.h * 2.5;
  EXPECT_NEAR(roll_moment_residual(1.0, 2.5), 0.0, 1e-3 * moment_scale);
  EXPECT_GT(std::abs(roll_moment_residual(1.0, 1.0)), 0.1 * moment_scale);
  EXPECT_GT(std::abs(roll_moment_residual(2.5, 2.5)), 0.02 * moment_scale);
  // The semitrailer leans more than the tractor, and its axles take the larger load transfer.
  EXPECT_GT(o.body_roll_rad[1], o.body_roll_rad[0]);
  const auto ltr = [&](int j) {
    return (o.tyre_load_N[2 * j + 1] - o.tyre_load_N[2 * j]) / (o.tyre_load_N[2 * j + 1] + o.tyre_load_N[2 * j]);
  };
  EXPECT_GT(ltr(4), ltr(0));
  // Each IMU reads its own body's lateral specific force, tilted by its roll.
  for (int b = 0; b < 2; ++b) {
    const double a = b == 0 ? 1.0 : 2.5;
    const wp::ImuTruth& imu = b == 0 ? o.tractor_imu : o.semitrailer_imu;
    EXPECT_NEAR(imu.accel_y_mps2, a * std::cos(o.body_roll_rad[b]) + kG * std::sin(o.body_roll_rad[b]), 0.02) << "body " << b;
  }
  // The same a_y given twice is the one-a_y plant, bit for bit.
  wp::TruckPlant one(d), twice(d);
  wp::TruckInputs a, b;
  a.lateral_accel_mps2 = b.lateral_accel_mps2 = 2.0;
  b.semitrailer_lateral_accel_mps2 = 2.0;
  one.start_at_rest(a);
  twice.start_at_rest(b);
  EXPECT_EQ(one.q(), twice.q());
  EXPECT_EQ(one.accelerations(a), twice.accelerations(b));
}

// Past one axle's lift-off in a steady turn: the lifted tyres carry 0, the lifting axle's
// outer side its whole load, and the tyres still carry the whole weight with the roll moments
// in balance (the plant stays valid a little past wheel lift).
TEST(TruckPlant, SteadyTurnPastAnAxlesLiftOffTheOuterSideCarriesTheAxle) {
  const wp::TruckDescription d = reference();
  const double W = total_mass_kg(d) * kG;
  // Raise the lateral acceleration in steps of 0.05 m/s^2 until a station lifts: the first
  // equilibrium with one lifted is at most one step past its lift-off.
  double lifted_ay = 0.0;
  wp::TruckOutputs lifted{};
  std::vector<Mass> lifted_masses;
  for (double ay = 2.0; ay < 6.0; ay += 0.05) {
    wp::TruckPlant p(d);
    wp::TruckInputs in;
    in.lateral_accel_mps2 = ay;
    try {
      p.start_at_rest(in);
    } catch (const std::runtime_error&) {
      break;  // past the rollover threshold
    }
    const wp::TruckOutputs o = p.outputs(in);
    if (*std::min_element(o.tyre_load_N.begin(), o.tyre_load_N.end()) <= 0.0) {
      lifted_ay = ay;
      lifted = o;
      lifted_masses = masses(p);
      break;
    }
  }
  ASSERT_GT(lifted_ay, 0.0) << "no steady turn with a wheel lifted";
  int lifted_stations = 0;
  for (int st = 0; st < wp::kStationCount; ++st) {
    EXPECT_GE(lifted.tyre_load_N[st], 0.0);
    if (lifted.tyre_load_N[st] > 0.0) continue;
    ++lifted_stations;
    EXPECT_EQ(st % 2, 0) << "a left turn lifts the inner (left) side, station " << st;
    EXPECT_GT(lifted.tyre_load_N[st + 1], 0.0);
  }
  EXPECT_GE(lifted_stations, 1);
  EXPECT_NEAR(sum(lifted.tyre_load_N), W, 1e-6 * W);
  double tyre_mx = 0.0, mass_mx = 0.0;
  for (int st = 0; st < wp::kStationCount; ++st) tyre_mx += station_y(d, st) * lifted.tyre_load_N[st];
  for (const Mass& m : lifted_masses) mass_mx += m.m * (m.h * -lifted_ay - m.y * -kG);
  EXPECT_NEAR(tyre_mx, mass_mx, 1e-3 * std::abs(mass_mx));
  std::printf("first steady lift: a_y %.2f m/s^2, %d station(s) lifted\n", lifted_ay, lifted_stations);
}

