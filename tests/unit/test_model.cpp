// Physics checks of the shared vehicle model: inertia, equilibrium, symmetry, energy and the
// quasi-static roll-moment balance. Nothing here restates the model's own formulas: each
// expectation comes from mechanics (or from an independent hand derivation, as noted).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "wheelload/observer/load_estimator.hpp"
#include "wheelload/observer/vehicle_model.hpp"

namespace wo = wheelload::observer;

namespace {

const wo::VehicleParams kParams = wo::reference_vehicle();

template <class Model>
typename Model::Vector grid_point(int a, int b, int c) {
  typename Model::Vector q = Model::Vector::Zero();
  for (int i = 0; i < wo::kWheelCount; ++i) q[i] = 0.03 * (a - 1) * ((i % 3) - 1);
  for (int body = 0; body < Model::kBodies; ++body) {
    q[Model::heave_index(body)] = 0.05 * (b - 1);
    q[Model::roll_index(body)] = 0.15 * (c - 1) + 0.02 * body;
  }
  return q;
}

// One classical RK4 step of q'' = accelerations(q, q') under constant inputs.
template <class Model>
void rk4_step(const Model& m, const typename Model::Inputs& in, double dt, typename Model::Vector& q,
              typename Model::Vector& v) {
  using V = typename Model::Vector;
  const V a1 = m.accelerations(q, v, in);
  const V a2 = m.accelerations(q + 0.5 * dt * v, v + 0.5 * dt * a1, in);
  const V a3 = m.accelerations(q + 0.5 * dt * (v + 0.5 * dt * a1), v + 0.5 * dt * a2, in);
  const V a4 = m.accelerations(q + dt * (v + 0.5 * dt * a2), v + dt * a3, in);
  q += dt * v + dt * dt / 6.0 * (a1 + a2 + a3);
  v += dt / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4);
}

// Integrates to rest under constant inputs: the model's own dampers bring it to its static
// equilibrium for those inputs.
template <class Model>
typename Model::Vector settle(const Model& m, const typename Model::Inputs& in, double seconds) {
  using V = typename Model::Vector;
  V q = V::Zero(), v = V::Zero();
  const double dt = 2e-4;
  for (int k = 0; k < static_cast<int>(seconds / dt); ++k) rk4_step(m, in, dt, q, v);
  return q;
}

}  // namespace

template <class Model>
class ModelTest : public ::testing::Test {};
using Models = ::testing::Types<wo::VehicleModel<double, 1>, wo::VehicleModel<double, 2>>;
TYPED_TEST_SUITE(ModelTest, Models);

TYPED_TEST(ModelTest, MassMatrixIsSymmetricPositiveDefiniteOverAGrid) {
  // GIVEN the model WHEN M(q) is evaluated over a grid of deflections, heaves and rolls
  // (roll up to +-0.15 rad, far beyond rollover) THEN it is symmetric and positive definite.
  const TypeParam m(kParams);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int c = 0; c < 3; ++c) {
        const auto q = grid_point<TypeParam>(a, b, c);
        const auto M = m.mass_matrix(q);
        EXPECT_LT((M - M.transpose()).norm(), 1e-9 * M.norm());
        Eigen::SelfAdjointEigenSolver<typename TypeParam::Matrix> eig(M);
        EXPECT_GT(eig.eigenvalues().minCoeff(), 1.0) << "at grid point " << a << b << c;
      }
}

TYPED_TEST(ModelTest, StructuredSolveMatchesADenseFactorisation) {
  // GIVEN a rolled state WHEN M a = r is solved by the structure-aware path THEN it agrees
  // with Eigen's LDLT of the dense M(q).
  const TypeParam m(kParams);
  const auto q = grid_point<TypeParam>(2, 0, 2);
  typename TypeParam::Vector r;
  for (int i = 0; i < TypeParam::kDof; ++i) r[i] = 1000.0 * std::sin(1.0 + i);
  const auto fast = m.solve_mass(q, r);
  const auto dense = m.mass_matrix(q).ldlt().solve(r).eval();
  EXPECT_LT((fast - dense).norm(), 1e-9 * dense.norm());
}

TYPED_TEST(ModelTest, StaticEquilibriumOnAFlatRoad) {
  // GIVEN static equilibrium on a flat road WHEN forces and loads are evaluated THEN nothing
  // accelerates, the loads sum to the vehicle's weight and every LTR is zero.
  const TypeParam m(kParams);
  const typename TypeParam::Vector zero = TypeParam::Vector::Zero();
  const typename TypeParam::Inputs flat;
  EXPECT_LT(m.accelerations(zero, zero, flat).norm(), 1e-9);
  const auto est = wo::estimate_loads(m, zero, zero, flat);
  const double mass_kg = kParams.tractor.mass_kg + kParams.semitrailer.mass_kg +
                         2.0 * (kParams.axle[0].unsprung_mass_kg + kParams.axle[1].unsprung_mass_kg +
                                kParams.axle[2].unsprung_mass_kg);
  EXPECT_NEAR(est.load_N.sum(), mass_kg * kParams.gravity_mps2, 1e-6 * mass_kg);
  EXPECT_DOUBLE_EQ(est.vehicle_ltr, 0.0);
  for (double ltr : est.axle_ltr) EXPECT_DOUBLE_EQ(ltr, 0.0);
}

TYPED_TEST(ModelTest, RaisedRoadUnderEveryWheelLiftsTheVehicleRigidly) {
  // GIVEN the road raised by 20 mm under every wheel WHEN the vehicle settles THEN every body
  // and wheel is 20 mm higher, suspensions are unchanged and the loads are the static ones.
  const TypeParam m(kParams);
  typename TypeParam::Inputs in;
  in.road_m.setConstant(0.02);
  const auto q = settle(m, in, 8.0);
  for (int b = 0; b < TypeParam::kBodies; ++b) {
    EXPECT_NEAR(q[TypeParam::heave_index(b)], 0.02, 1e-6);
    EXPECT_NEAR(q[TypeParam::roll_index(b)], 0.0, 1e-8);
  }
  for (int i = 0; i < wo::kWheelCount; ++i) {
    EXPECT_NEAR(q[i], 0.0, 1e-6);
    EXPECT_NEAR(m.tyre_load_N(q, TypeParam::Vector::Zero(), in, i), m.static_load_N(i), 1.0);
  }
}

TYPED_TEST(ModelTest, PureRollMovesLeftAndRightWheelsEqualAndOpposite) {
  // GIVEN a pure body roll (no heave, no suspension deflection) THEN the two wheels of each
  // axle move by equal and opposite amounts, the left one up for a positive roll.
  const TypeParam m(kParams);
  typename TypeParam::Vector q = TypeParam::Vector::Zero();
  for (int b = 0; b < TypeParam::kBodies; ++b) q[TypeParam::roll_index(b)] = 0.01;
  for (int axle = 0; axle < wo::kAxleCount; ++axle) {
    const double left = m.wheel_displacement_m(q, 2 * axle), right = m.wheel_displacement_m(q, 2 * axle + 1);
    EXPECT_GT(left, 0.0);
    EXPECT_NEAR(left, -right, 1e-15);
    EXPECT_NEAR(left, kParams.axle[axle].half_track_m * std::sin(0.01), 1e-12);
  }
}

TYPED_TEST(ModelTest, EnergyIsConservedWithoutDamping) {
  // GIVEN the model with every damper removed and a large initial roll and bounce WHEN it moves
  // freely (RK4, 0.1 ms) for 2 s THEN kinetic + potential energy stays constant: a wrong
  // Coriolis term, a wrong M(q) or forces that do not derive from the potential would break it.
  wo::VehicleParams p = kParams;
  for (auto& a : p.axle) a.damper_compression_Ns_per_m = a.damper_rebound_Ns_per_m = a.tyre_damping_Ns_per_m = 0.0;
  p.fifth_wheel.vertical_damping_Ns_per_m = p.fifth_wheel.roll_damping_Nms_per_rad = 0.0;
  const TypeParam m(p);
  using V = typename TypeParam::Vector;
  V q = V::Zero(), v = V::Zero();
  q[TypeParam::roll_index(0)] = 0.005;
  q[TypeParam::heave_index(0)] = 0.004;
  q[0] = 0.002;
  v[TypeParam::roll_index(0)] = 0.03;
  const typename TypeParam::Inputs flat;
  const double e0 = m.kinetic_energy_J(q, v) + m.potential_energy_J(q);
  ASSERT_GT(e0, 50.0);
  const double dt = 1e-4;
  double max_dev = 0.0;
  for (int k = 0; k < 20000; ++k) {
    rk4_step(m, flat, dt, q, v);
    const double e = m.kinetic_energy_J(q, v) + m.potential_energy_J(q);
    max_dev = std::max(max_dev, std::abs(e - e0));
    // Lift-off is dissipative by design; the motion is chosen small enough to stay in contact.
    for (int i = 0; i < wo::kWheelCount; ++i) ASSERT_GT(m.tyre_load_N(q, v, flat, i), 0.0);
  }
  EXPECT_LT(max_dev, 1e-6 * e0) << "energy " << e0 << " J drifted by " << max_dev << " J";
}

TYPED_TEST(ModelTest, SteadyTurnSatisfiesTheRollMomentBalance) {
  // GIVEN a steady 2 m/s^2 left turn WHEN the vehicle settles THEN the tyre loads balance the
  // overturning moment of every lateral inertia force about the ground plus the rolled bodies'
  // gravity shift (a quasi-static balance about the centreline at ground level), load moves to
  // the right, and total load is unchanged.
  const TypeParam m(kParams);
  typename TypeParam::Inputs in;
  in.lateral_accel_mps2 = 2.0;
  const auto q = settle(m, in, 15.0);
  const auto zero = TypeParam::Vector::Zero().eval();
  const auto est = wo::estimate_loads(m, q, zero, in);
  double tyre_moment = 0.0;  // sum F_i y_i about the centreline, N m
  for (int i = 0; i < wo::kWheelCount; ++i) tyre_moment += (est.load_N[i] - m.static_load_N(i)) * m.lateral_position_m(i);
  double overturning = 0.0;
  const wo::BodyParams bodies[2] = {kParams.tractor, kParams.semitrailer};
  for (const auto& b : bodies) overturning += b.mass_kg * in.lateral_accel_mps2 * b.cg_height_m;
  for (const auto& a : kParams.axle) overturning += 2.0 * a.unsprung_mass_kg * in.lateral_accel_mps2 * kParams.wheel_centre_height_m;
  for (int b = 0; b < TypeParam::kBodies; ++b) {
    overturning += m.body_mass_kg(b) * kParams.gravity_mps2 * m.body_cg_above_roll_axis_m(b) *
                   std::sin(q[TypeParam::roll_index(b)]);
  }
  // The tyres push up harder on the right (y < 0): sum F y = -overturning moment.
  EXPECT_NEAR(tyre_moment, -overturning, 2e-3 * overturning);
  EXPECT_GT(est.vehicle_ltr, 0.05);
  EXPECT_GT(q[TypeParam::roll_index(0)], 0.0) << "a left turn rolls the body towards the right (left up)";
  EXPECT_NEAR(est.load_N.sum(), wo::static_loads(kParams).total_weight_N, 1e-4 * est.load_N.sum());
}

TEST(ModelSteadyTurn, LtrMatchesAHandDerivedLinearRollModel) {
  // GIVEN the 8-dof model with linear springs and a small 0.5 m/s^2 turn WHEN it settles THEN its
  // LTR equals that of the linear quasi-static roll model derived by hand in docs/model.md
  // ("Steady turn"): springs and tyres in series, geometric couples through the roll axis,
  // and the pendulum moment of the rolled sprung mass.
  wo::VehicleParams p = kParams;
  for (auto& a : p.axle) a.spring_progression_m = 0.0;
  const wo::VehicleModel<double, 1> m(p);
  const wo::StaticLoads st = wo::static_loads(p);
  const double ay = 0.5, g = p.gravity_mps2;
  const double mb = m.body_mass_kg(0), hb = m.body_cg_above_roll_axis_m(0);
  double roll_stiffness = 0.0, couple_moment = 0.0;
  double couple[wo::kAxleCount];
  for (int j = 0; j < wo::kAxleCount; ++j) {
    const auto& a = p.axle[j];
    const double ks = a.spring_rate_N_per_m, kt = a.tyre_rate_N_per_m, y = a.half_track_m;
    roll_stiffness += 2.0 * ks * kt / (ks + kt) * y * y;
    const double mu = 2.0 * a.unsprung_mass_kg;
    couple[j] = ay * ((st.axle_equivalent_mass_kg[j] - mu) * p.roll_axis_height_m + mu * p.wheel_centre_height_m) / (2.0 * y);
    couple_moment += 2.0 * y * couple[j] * ks / (ks + kt);
  }
  const double theta = (mb * hb * ay + couple_moment) / (roll_stiffness - mb * g * hb);
  double left = 0.0, right = 0.0;
  for (int i = 0; i < wo::kWheelCount; ++i) {
    const auto& a = p.axle[wo::axle_of(i)];
    const double ks = a.spring_rate_N_per_m, kt = a.tyre_rate_N_per_m;
    const double y = wo::side_sign(i) * a.half_track_m;
    const double f = wo::side_sign(i) * couple[wo::axle_of(i)];
    const double spring_change = -ks * (kt * y * theta - f) / (ks + kt);
    const double load = st.wheel_N[i] + spring_change - f;
    (y > 0 ? left : right) += load;
  }
  const double ltr_hand = (right - left) / (right + left);
  typename wo::VehicleModel<double, 1>::Inputs in;
  in.lateral_accel_mps2 = ay;
  const auto q = settle(m, in, 6.0);
  const auto est = wo::estimate_loads(m, q, wo::VehicleModel<double, 1>::Vector::Zero().eval(), in);
  EXPECT_NEAR(q[7], theta, 0.01 * theta);
  EXPECT_NEAR(est.vehicle_ltr, ltr_hand, 0.01 * ltr_hand);
}

TEST(ModelFloat, FloatAndDoubleModelsAgree) {
  // GIVEN the same state in float and double WHEN the accelerations are evaluated THEN they agree
  // to float precision relative to the largest term.
  const wo::VehicleModel<double, 1> md(kParams);
  const wo::VehicleModel<float, 1> mf(kParams);
  const auto qd = grid_point<wo::VehicleModel<double, 1>>(2, 2, 2);
  Eigen::Matrix<double, 8, 1> vd;
  for (int i = 0; i < 8; ++i) vd[i] = 0.05 * std::cos(i);
  wo::ModelInputs<double> ind;
  ind.lateral_accel_mps2 = 1.5;
  ind.road_m.setConstant(0.01);
  wo::ModelInputs<float> inf;
  inf.lateral_accel_mps2 = 1.5f;
  inf.road_m.setConstant(0.01f);
  const auto ad = md.accelerations(qd, vd, ind);
  const auto af = mf.accelerations(qd.cast<float>(), vd.cast<float>(), inf);
  EXPECT_LT((af.cast<double>() - ad).norm(), 1e-4 * ad.norm());
}

TEST(ModelLimits, LiftedTyreCarriesNoLoad) {
  // GIVEN the road dropped 0.3 m under one wheel only (the tyre leaves it) THEN that tyre's load
  // is exactly zero, never negative, and the LTR of its axle is +-1.
  const wo::VehicleModel<double, 1> m(kParams);
  wo::ModelInputs<double> in;
  in.road_m[wo::kFrontLeft] = -0.3;
  const auto zero = wo::VehicleModel<double, 1>::Vector::Zero().eval();
  const auto est = wo::estimate_loads(m, zero, zero, in);
  EXPECT_EQ(est.load_N[wo::kFrontLeft], 0.0);
  EXPECT_DOUBLE_EQ(est.axle_ltr[0], 1.0);
}
