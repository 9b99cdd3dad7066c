// The truck plant with any payload (issue 15), checked against physics: at rest on a level road
// the tyres carry the whole weight and the moments of the tyre loads about the road balance
// those of the weights (so the payload's CG comes back out of the wheel loads, and an
// off-centre load's left-right difference is its moment over the tracks); the ride heights read
// 0 with the semitrailer empty and agree at the design payload with the lead's independent
// lumped calculation (design_compression_from_datum); a heavier truck's body modes are slower;
// energy is conserved with an off-centre load (its heave-roll coupling). And the sensors add
// their calibration errors, the scenario keys read and refuse what they should.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "wheelload/harness/payload.hpp"
#include "wheelload/harness/truck_sensors.hpp"
#include "wheelload/observer/vehicle_description.hpp"
#include "wheelload/plant/loaded_truck.hpp"
#include "wheelload/plant/truck_plant.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace wp = wheelload::plant;
namespace wo = wheelload::observer;
namespace wh = wheelload::harness;
namespace ws = wheelload::scenario;
namespace ti = wheelload::plant::truck_index;

namespace {
constexpr double kG = 9.81;
constexpr double kPi = 3.14159265358979323846;

const wo::VehicleDescription& description() {
  static const wo::VehicleDescription d = wo::reference_description();
  return d;
}
wo::PayloadParams fraction(double f) { return wp::design_payload_fraction(description(), f); }
wo::PayloadParams full_off_centre(double y_m) {
  wo::PayloadParams p = description().design_payload;
  p.cg_y_m = y_m;
  return p;
}
wp::TruckDescription loaded(const wo::PayloadParams& p) {
  return wp::describe_loaded_truck(description(), description().vehicle, p);
}
wp::TruckPlant at_rest(const wp::TruckDescription& d) {
  wp::TruckPlant plant(d);
  plant.start_at_rest(wp::TruckInputs{});
  return plant;
}
double sum(const std::array<double, wp::kStationCount>& a) { return std::accumulate(a.begin(), a.end(), 0.0); }

// The weights of the truck by hand: tractor, empty semitrailer, payload and axles, each at its
// place (x, y) in the rolled state: a body rolls about its roll axis on the centreline, so a
// point (y0, height) of it sits at y0 cos(roll) - (height - roll axis) sin(roll).
struct Weight {
  double m, x, y;
};
double lateral(const wp::TruckDescription& d, double y0, double h, double roll) {
  return y0 * std::cos(roll) - (h - d.roll_axis_height_m) * std::sin(roll);
}
std::vector<Weight> weights(const wp::TruckPlant& p, const wo::PayloadParams& load) {
  const wp::TruckDescription& d = p.description();
  const wp::TruckBody& t = d.tractor;
  const wp::TruckBody& e = d.semitrailer_empty;
  const double r0 = p.q()[ti::roll(0)], r1 = p.q()[ti::roll(1)];
  std::vector<Weight> w{{t.mass_kg, t.cg_x_m, lateral(d, 0.0, t.cg_height_m, r0)},
                        {e.mass_kg, e.cg_x_m, lateral(d, 0.0, e.cg_height_m, r1)},
                        {load.mass_kg, load.cg_x_m, lateral(d, load.cg_y_m, load.cg_height_m, r1)}};
  for (const auto& a : d.axle) w.push_back({2.0 * a.unsprung_mass_kg, a.x_m, 0.0});
  return w;
}
double station_y(const wp::TruckDescription& d, int st) { return (st % 2 == 0 ? 1.0 : -1.0) * d.axle[st / 2].half_track_m; }

struct Case {
  const char* name;
  wo::PayloadParams load;
};
std::vector<Case> cases() {
  wo::PayloadParams max = fraction(description().max_payload_kg / description().design_payload.mass_kg);
  return {{"empty", fraction(0.0)},
          {"half", fraction(0.5)},
          {"design (full)", fraction(1.0)},
          {"rated maximum", max},
          {"design, 0.3 m left", full_off_centre(0.3)},
          {"design, 0.3 m right", full_off_centre(-0.3)}};
}

// The undamped natural frequencies (Hz) of the plant linearised at its rest state, ascending.
std::vector<double> frequencies_hz(wp::TruckDescription d) {
  for (auto& a : d.axle) a.damper_compression_Ns_per_m = a.damper_rebound_Ns_per_m = a.tyre_damping_Ns_per_m = 0.0;
  d.fifth_wheel_vertical_damping_Ns_per_m = d.fifth_wheel_roll_damping_Nms_per_rad = 0.0;
  wp::TruckPlant p = at_rest(d);
  const wp::TruckInputs in{};
  const wp::TruckVector zero = wp::TruckVector::Zero();
  Eigen::Matrix<double, wp::kTruckDof, wp::kTruckDof> k;
  for (int c = 0; c < wp::kTruckDof; ++c) {
    wp::TruckVector qp = p.q(), qm = p.q();
    qp[c] += 1e-6;
    qm[c] -= 1e-6;
    k.col(c) = -(p.accelerations(qp, zero, in) - p.accelerations(qm, zero, in)) / 2e-6;
  }
  Eigen::EigenSolver<decltype(k)> es(k);
  std::vector<double> f;
  for (int i = 0; i < wp::kTruckDof; ++i) f.push_back(std::sqrt(std::max(0.0, es.eigenvalues()[i].real())) / (2.0 * kPi));
  std::sort(f.begin(), f.end());
  return f;
}

}  // namespace

TEST(TruckPayload, AtRestTheTyresCarryTheWeightAndTheMomentsBalanceAtEveryPayload) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const wp::TruckPlant p = at_rest(loaded(c.load));
    const wp::TruckDescription& d = p.description();
    const wp::TruckOutputs o = p.outputs(wp::TruckInputs{});
    const std::vector<Weight> w = weights(p, c.load);
    double M = 0.0, mx = 0.0, my = 0.0;
    for (const Weight& x : w) {
      M += x.m;
      mx += x.m * x.x;
      my += x.m * x.y;
    }
    const double W = M * kG;
    EXPECT_NEAR(sum(o.tyre_load_N), W, 1e-6 * W);
    double tyre_x = 0.0, tyre_y = 0.0;
    for (int st = 0; st < wp::kStationCount; ++st) {
      tyre_x += d.axle[st / 2].x_m * o.tyre_load_N[st];
      tyre_y += station_y(d, st) * o.tyre_load_N[st];
    }
    EXPECT_NEAR(tyre_x, mx * kG, 1e-4 * W);  // N m about the road's lateral axis at x = 0
    // About the road's centreline. An off-centre load rolls the bodies by different angles
    // (0.58 and 0.49 deg at 0.3 m): the fifth wheel's vertical force then meets each body at its
    // own rolled kingpin point, 0.52 m above the roll axis, about 1 mm apart sideways, a couple of
    // some 80 N m (0.2 % of the load's moment) that this count leaves out: second order in roll,
    // as in the steady-turn balance of test_truck_plant.
    const double lateral_tol = 1e-4 * W + 5e-3 * c.load.mass_kg * kG * std::abs(c.load.cg_y_m);
    EXPECT_NEAR(tyre_y, my * kG, lateral_tol);
    if (c.load.mass_kg > 0.0) {
      // The payload's CG out of the wheel loads, the rest of the truck known: x exactly (pitch
      // turns the bodies about their CGs), y as rolled (checked against the load's own place
      // above, here against where it was put: the static roll moves it by centimetres).
      const double rest_x = mx - c.load.mass_kg * c.load.cg_x_m;
      EXPECT_NEAR((tyre_x / kG - rest_x) / c.load.mass_kg, c.load.cg_x_m, 1e-3);
      const double rest_y = my - c.load.mass_kg * w[2].y;
      const double y_from_loads = (tyre_y / kG - rest_y) / c.load.mass_kg;
      EXPECT_NEAR(y_from_loads, w[2].y, lateral_tol / (c.load.mass_kg * kG));
      EXPECT_NEAR(y_from_loads, c.load.cg_y_m, 0.05);
    }
    // The rest state is at rest.
    EXPECT_LT(p.accelerations(wp::TruckInputs{}).cwiseAbs().maxCoeff(), 1e-8);
  }
}

TEST(TruckPayload, AnOffCentreLoadMakesTheLeftRightDifferenceOfItsMomentAndRollsTheBodiesToIt) {
  for (double y : {0.3, -0.3}) {
    SCOPED_TRACE(y);
    const wo::PayloadParams load = full_off_centre(y);
    const wp::TruckPlant p = at_rest(loaded(load));
    const wp::TruckDescription& d = p.description();
    const wp::TruckOutputs o = p.outputs(wp::TruckInputs{});
    double moment = 0.0, left = 0.0, right = 0.0;
    for (int j = 0; j < wp::kRealAxleCount; ++j) {
      moment += (o.tyre_load_N[2 * j] - o.tyre_load_N[2 * j + 1]) * d.axle[j].half_track_m;
      left += o.tyre_load_N[2 * j];
      right += o.tyre_load_N[2 * j + 1];
    }
    // m g y over the tracks, give or take what the static roll shifts the bodies' weights by
    // (under 10 % here; the balance with the shift is the test above).
    EXPECT_NEAR(moment, load.mass_kg * kG * y, 0.10 * load.mass_kg * kG * std::abs(y));
    EXPECT_GT(y > 0 ? left - right : right - left, 0.5 * load.mass_kg * kG * std::abs(y) / 1.1);
    // Both bodies lean toward the load (ISO roll + = left side up), the semitrailer most.
    const double toward = y > 0 ? -1.0 : 1.0;
    EXPECT_GT(toward * o.body_roll_rad[1], 0.002);
    EXPECT_GT(toward * o.body_roll_rad[0], 0.0);
    EXPECT_GT(std::abs(o.body_roll_rad[1]), std::abs(o.body_roll_rad[0]));
    // On the loaded side the semitrailer's springs are compressed more: their ride heights lower.
    for (int j = 3; j < wp::kRealAxleCount; ++j) {
      EXPECT_LT(toward * (o.ride_height_m[2 * j + 1] - o.ride_height_m[2 * j]), 0.0) << "axle " << j;
    }
  }
}

TEST(TruckPayload, EmptyAtRestTheRideHeightsReadZeroAndLoadingLowersThem) {
  const wp::TruckOutputs empty = at_rest(loaded(fraction(0.0))).outputs(wp::TruckInputs{});
  for (int st = 0; st < wp::kStationCount; ++st) EXPECT_NEAR(empty.ride_height_m[st], 0.0, 1e-9) << st;
  std::array<double, wp::kStationCount> before = empty.ride_height_m;
  for (double f : {0.5, 1.0, 1.5}) {
    const wp::TruckOutputs o = at_rest(loaded(fraction(f))).outputs(wp::TruckInputs{});
    // The payload sits on the semitrailer: its springs go down by centimetres, the drive
    // axles' (which carry the kingpin) too; none rises.
    for (int st = 0; st < wp::kStationCount; ++st) {
      if (st >= 2) {
        EXPECT_LT(o.ride_height_m[st], before[st] - 1e-3) << "fraction " << f << " station " << st;
      }
      EXPECT_LE(o.ride_height_m[st], before[st] + 1e-4) << "fraction " << f << " station " << st;
    }
    before = o.ride_height_m;
  }
}

TEST(TruckPayload, DesignRideHeightsAgreeWithTheLumpedDatumCompression) {
  // The plant's own statics per real axle against the description's per lumped station: two
  // independent calculations of the same thing.
  const wo::DatumCompression lumped = wo::design_compression_from_datum(description());
  const wp::TruckPlant p = at_rest(loaded(description().design_payload));
  const wp::TruckOutputs o = p.outputs(wp::TruckInputs{});
  const wp::TruckDescription& d = p.description();
  std::array<double, wo::kWheelCount> mean{};
  std::array<int, wo::kWheelCount> n{};
  for (int st = 0; st < wp::kStationCount; ++st) {
    const int wheel = wp::seed_wheel_of_station(d, st);
    mean[wheel] += o.ride_height_m[st];
    ++n[wheel];
  }
  for (int i = 0; i < wo::kWheelCount; ++i) {
    mean[i] /= n[i];
    EXPECT_NEAR(mean[i], -lumped.station_m[i], 0.5e-3) << "lumped station " << i;
    EXPECT_GT(lumped.station_m[i], 0.0);  // the design payload compresses every spring
  }
}

TEST(TruckPayload, EachSpringHasOneCharacteristicWhateverThePayload) {
  // A spring is a part of the truck, not of its loading: at the same ride height it pushes with
  // the same force, whichever payload the plant was built with. The force is read from the
  // physics: the semitrailer lifted (or lowered) until the middle semitrailer axle's left ride
  // height is 10 mm below its datum, at rest, the axle's own balance (its springs against its
  // tyres, its weight and its acceleration) gives what its springs push with.
  const int axle = 4, left = wp::station(axle, 0), right = wp::station(axle, 1);
  std::vector<double> force_N;
  for (double f : {0.0, 0.5, 1.0, 1.5}) {
    wp::TruckPlant p = at_rest(loaded(fraction(f)));
    const wp::TruckInputs in{};
    wp::TruckVector q = p.q();
    q[ti::heave(1)] += -0.010 - p.outputs(in).ride_height_m[left];
    p.set_state(q, wp::TruckVector::Zero());
    const wp::TruckOutputs o = p.outputs(in);
    ASSERT_NEAR(o.ride_height_m[left], -0.010, 1e-9);
    const double m_axle = 2.0 * p.description().axle[axle].unsprung_mass_kg;
    const double zdd = p.accelerations(in)[ti::axle_heave(axle)];
    force_N.push_back(o.tyre_load_N[left] + o.tyre_load_N[right] - m_axle * kG - m_axle * zdd);
  }
  for (std::size_t k = 1; k < force_N.size(); ++k) EXPECT_NEAR(force_N[k], force_N[0], 1e-3 * force_N[0] * 1e-3) << k;
}

TEST(TruckPayload, AHeavierTruckHasSlowerBodyModes) {
  // The four body modes (heave, pitch and roll of the two bodies) lie below 4 Hz, the wheel
  // hop above 9 Hz. With more payload the lowest (the semitrailer's pitch and heave) slow down
  // although the progressive springs stiffen: the mass grows faster than the rate.
  std::vector<double> before;
  for (double f : {0.0, 0.5, 1.0, 1.5}) {
    const std::vector<double> now = frequencies_hz(loaded(fraction(f)));
    EXPECT_LT(now[3], 4.0) << f;
    EXPECT_GT(now[4], 8.0) << f;
    if (!before.empty()) {
      EXPECT_LT(now[0], before[0] - 0.02) << "fraction " << f;
      EXPECT_LT(now[1], before[1] - 0.02) << "fraction " << f;
    }
    before = now;
  }
}

TEST(TruckPayload, WithAnOffCentreLoadAndNoDampingEnergyIsConserved) {
  // The heave-roll coupling of a CG off the centreline: leave it out of the mass matrix and
  // the energy drifts.
  wp::TruckDescription d = loaded(full_off_centre(0.3));
  for (auto& a : d.axle) a.damper_compression_Ns_per_m = a.damper_rebound_Ns_per_m = a.tyre_damping_Ns_per_m = 0.0;
  d.fifth_wheel_vertical_damping_Ns_per_m = d.fifth_wheel_roll_damping_Nms_per_rad = 0.0;
  wp::TruckPlant p = at_rest(d);
  const wp::TruckInputs in{};
  wp::TruckVector q = p.q(), qd = wp::TruckVector::Zero();
  q[ti::heave(1)] += 0.03;
  q[ti::roll(1)] += 0.03;
  qd[ti::roll(1)] = 0.2;
  p.set_state(q, qd);
  const double E0 = p.energy_J(in) - at_rest(d).energy_J(in);
  ASSERT_GT(E0, 100.0);
  const double base = at_rest(d).energy_J(in);
  double worst = 0.0;
  for (int k = 0; k < 10000; ++k) {  // 2 s at 5 kHz
    p.step_rk4(2e-4, in, in, in);
    worst = std::max(worst, std::abs(p.energy_J(in) - base - E0));
  }
  EXPECT_LT(worst, 1e-5 * E0);
}

TEST(TruckPayload, TheDesignPayloadIsTheParameterSetsOwnTruck) {
  // Today's runs stay: at the design payload the plant's semitrailer and static loads are
  // those of describe_truck on the same parameters.
  const wp::TruckPlant a(loaded(description().design_payload));
  const wp::TruckPlant b(wp::describe_truck(description().vehicle, wp::truck_details(description())));
  EXPECT_EQ(a.static_tyre_load_N(), b.static_tyre_load_N());
  EXPECT_EQ(a.accelerations(wp::TruckInputs{}), b.accelerations(wp::TruckInputs{}));
}

TEST(TruckPayload, BadPayloadsAreRefusedNamingTheField) {
  const auto problem = [](wo::PayloadParams p) { return wp::payload_problem(description(), p, "plant.payload"); };
  wo::PayloadParams p = description().design_payload;
  EXPECT_EQ(problem(p), "");
  p.mass_kg = -1.0;
  EXPECT_NE(problem(p).find("plant.payload.mass_kg"), std::string::npos) << problem(p);
  p.mass_kg = description().max_payload_kg + 1.0;
  EXPECT_NE(problem(p).find("max_payload_kg"), std::string::npos) << problem(p);
  p = description().design_payload;
  p.cg_x_m = 5.0;  // ahead of the tractor's front axle
  EXPECT_NE(problem(p).find("plant.payload.cg_x_m"), std::string::npos) << problem(p);
  p = description().design_payload;
  p.cg_y_m = 1.5;
  EXPECT_NE(problem(p).find("plant.payload.cg_y_m"), std::string::npos) << problem(p);
  p = description().design_payload;
  p.roll_inertia_kgm2 = std::nan("");
  EXPECT_NE(problem(p).find("roll_inertia_kgm2"), std::string::npos) << problem(p);
  p.mass_kg = -1.0;
  EXPECT_THROW(wp::describe_loaded_truck(description(), description().vehicle, p, "plant.payload"), std::invalid_argument);
}

TEST(TruckPayload, RideHeightSensorsAddTheirOffsetErrors) {
  ws::SensorSpec s;
  s.noise_on = false;
  s.truck.ride_height_m.quantum = 0.0;
  std::array<double, wh::kTruckStationCount> offset{};
  offset[3] = 0.020;
  offset[10] = -0.005;
  wh::TruckSensorSuite suite(s, 1, 1e-3, offset);
  const wp::TruckOutputs empty = at_rest(loaded(fraction(0.0))).outputs(wp::TruckInputs{});
  const wh::TruckReadings& r = suite.update(0.0, empty, wh::TruckKinematics{});
  for (int i = 0; i < wh::kTruckStationCount; ++i) EXPECT_NEAR(r.ride_height_m[i], offset[i], 1e-9) << i;
}

TEST(TruckPayload, ScenarioKeysOfThePlantReadAndRefuse) {
  const ws::Scenario a = ws::parse_scenario(
      R"({"plant": {"model": "truck", "payload": {"mass_kg": 7000, "cg_y_m": 0.3},
                    "ride_height_offset_error_m": [{"sensor": 4, "offset_m": 0.02}]}})",
      "t", "");
  EXPECT_EQ(a.plant, "truck");
  ASSERT_TRUE(a.payload.mass_kg.has_value());
  EXPECT_EQ(*a.payload.mass_kg, 7000.0);
  EXPECT_EQ(*a.payload.cg_y_m, 0.3);
  EXPECT_FALSE(a.payload.cg_x_m.has_value());
  EXPECT_EQ(a.ride_height_offset_error_m[4], 0.02);
  EXPECT_EQ(a.ride_height_offset_error_m[5], 0.0);
  // Resolved against the description: unset fields from the design payload.
  const wo::PayloadParams r = wh::resolve_payload(a.payload, description());
  EXPECT_EQ(r.mass_kg, 7000.0);
  EXPECT_EQ(r.cg_x_m, description().design_payload.cg_x_m);
  // The written scenario reads back the same.
  const ws::Scenario back = ws::parse_scenario(ws::scenario_to_json(a), "back", "");
  EXPECT_EQ(*back.payload.mass_kg, 7000.0);
  EXPECT_EQ(back.ride_height_offset_error_m, a.ride_height_offset_error_m);
  // Twelve numbers, and the fraction.
  const ws::Scenario b = ws::parse_scenario(
      R"({"plant": {"payload_fraction": 0.5, "ride_height_offset_error_m": [0,0,0,0,0,0,0,0,0,0,0,0.01]}})", "t", "");
  EXPECT_EQ(*b.payload.fraction, 0.5);
  EXPECT_EQ(b.ride_height_offset_error_m[11], 0.01);
  EXPECT_EQ(wh::resolve_payload(b.payload, description()).mass_kg,
            0.5 * description().design_payload.mass_kg);
  // The plain string form still reads.
  EXPECT_EQ(ws::parse_scenario(R"({"plant": "10dof"})", "t", "").plant, "10dof");
  // Refused, naming the field.
  const auto error = [](const char* text) {
    try {
      ws::parse_scenario(text, "s.json", "");
    } catch (const ws::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error(R"({"plant": {"payload": {"mass_kg": -5}}})").find("plant.payload.mass_kg"), std::string::npos);
  EXPECT_NE(error(R"({"plant": {"payload": {"mass": 5}}})").find("plant.payload.mass"), std::string::npos);
  EXPECT_NE(error(R"({"plant": {"payload": {"mass_kg": 5}, "payload_fraction": 0.5}})").find("payload_fraction"),
            std::string::npos);
  EXPECT_NE(error(R"({"plant": {"ride_height_offset_error_m": [0.1, 0.2]}})").find("ride_height_offset_error_m"),
            std::string::npos);
  EXPECT_NE(error(R"({"plant": {"ride_height_offset_error_m": [{"sensor": 12, "offset_m": 0.1}]}})")
                .find("ride_height_offset_error_m[0].sensor"),
            std::string::npos);
  EXPECT_NE(error(R"({"plant": {"model": "9dof"}})").find("plant.model"), std::string::npos);
}
