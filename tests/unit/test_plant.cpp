// The plant simulator: its two models agree in the rigid-coupling limit (the seed's 8-dof model
// is the two-body model with a rigid fifth wheel), RK4 conserves energy when nothing dissipates,
// and a plant started off equilibrium settles back to it.
#include <gtest/gtest.h>

#include <cmath>

#include "wheelload/plant/plant.hpp"

namespace wp = wheelload::plant;
namespace wo = wheelload::observer;

namespace {
constexpr double kPi = 3.14159265358979323846;

wp::Plant::Inputs road(double t) {
  wp::Plant::Inputs in;
  for (int i = 0; i < wo::kWheelCount; ++i) {
    const double d = 0.3 * wo::axle_of(i);
    in.road_m[i] = 0.01 * std::sin(2 * kPi * 1.2 * (t - d)) * (i % 2 ? 1.0 : 0.6);
    in.road_rate_mps[i] = 0.01 * 2 * kPi * 1.2 * std::cos(2 * kPi * 1.2 * (t - d)) * (i % 2 ? 1.0 : 0.6);
  }
  in.lateral_accel_mps2 = t > 1.0 ? 1.5 : 0.0;
  return in;
}
}  // namespace

TEST(Plant, TenDofPlantWithARigidFifthWheelBehavesLikeTheEightDofPlant) {
  // GIVEN the 10-dof plant with a fifth wheel 1000x stiffer than the reference, and the 8-dof plant
  wo::VehicleParams stiff = wo::reference_vehicle();
  stiff.fifth_wheel.vertical_rate_N_per_m *= 1000.0;
  stiff.fifth_wheel.roll_rate_Nm_per_rad *= 1000.0;
  stiff.fifth_wheel.vertical_damping_Ns_per_m *= 30.0;
  stiff.fifth_wheel.roll_damping_Nms_per_rad *= 30.0;
  auto ten = wp::make_plant(wp::PlantKind::kTenDof, stiff);
  auto eight = wp::make_plant(wp::PlantKind::kEightDof, stiff);
  ASSERT_EQ(ten->dof(), 10);
  ASSERT_EQ(eight->dof(), 8);
  // WHEN both drive 3 s over an uneven road into a turn (RK4 at 20 kHz: the stiff coupling is fast)
  double worst_pct = 0.0;
  const double dt = 5e-5;
  for (int k = 0; k < 60000; ++k) {
    ten->advance(k * dt, dt, road);
    eight->advance(k * dt, dt, road);
    if (k % 100 == 0) {
      const auto a = ten->outputs(road((k + 1) * dt)), b = eight->outputs(road((k + 1) * dt));
      for (int i = 0; i < wo::kWheelCount; ++i) worst_pct = std::max(worst_pct, 100.0 * std::abs(a.load_N[i] - b.load_N[i]) / b.load_N[i]);
    }
  }
  // THEN every wheel load agrees within 0.5 % and the semitrailer follows the tractor
  EXPECT_LT(worst_pct, 0.5);
  const auto a = ten->outputs(road(3.0));
  EXPECT_NEAR(a.semitrailer_roll_rad, a.measured_q[7], 2e-5);
}

TEST(Plant, ReferenceFifthWheelLetsTheSemitrailerRollOnItsOwn) {
  // GIVEN the reference (compliant) fifth wheel WHEN the vehicle settles in a steady turn THEN the
  // semitrailer, with its higher centre of gravity, rolls more than the tractor: the motion the
  // seed's 8-dof model cannot represent.
  auto ten = wp::make_plant(wp::PlantKind::kTenDof, wo::reference_vehicle());
  const auto turn = [](double) {
    wp::Plant::Inputs in;
    in.lateral_accel_mps2 = 2.0;
    return in;
  };
  for (int k = 0; k < 40000; ++k) ten->advance(k * 1e-4, 1e-4, turn);
  const auto o = ten->outputs(turn(4.0));
  EXPECT_GT(o.semitrailer_roll_rad, 1.02 * o.measured_q[7]);
  EXPECT_GT(o.measured_q[7], 0.0);
}

TEST(Plant, EnergyDecaysMonotonicallyToEquilibriumWithDamping) {
  // GIVEN a plant released from a rolled and raised body on a flat road WHEN it moves freely
  // THEN its energy never increases (the dampers only dissipate) and it returns to rest.
  for (auto kind : {wp::PlantKind::kEightDof, wp::PlantKind::kTenDof}) {
    auto p = wp::make_plant(kind, wo::reference_vehicle());
    p->reset(0.01, 0.01);
    const auto flat = [](double) { return wp::Plant::Inputs{}; };
    double e = p->energy_J();
    const double e0 = e;
    ASSERT_GT(e, 10.0);
    for (int k = 0; k < 100000; ++k) {
      p->advance(k * 1e-4, 1e-4, flat);
      const double e_next = p->energy_J();
      ASSERT_LE(e_next, e + 1e-9 * std::max(1.0, e)) << wp::plant_kind_name(kind) << " at step " << k;
      e = e_next;
    }
    EXPECT_LT(e, 1e-4 * e0);
  }
}
