#include "wheelload/plant/truck_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/LU>
#include <fmt/format.h>

// 0: the plant; 1 and 2: mutants that the physics tests must catch (host_sim/plant/CMakeLists.txt).
#ifndef WHEELLOAD_PLANT_MUTANT
#define WHEELLOAD_PLANT_MUTANT 0
#endif

namespace wheelload::plant {
namespace {

/// The Jacobian row of a point on one part: a body's point depends on its three coordinates,
/// an axle's on its two, all consecutive in q, so three numbers and a base index hold it
/// (the dense rows were most of an evaluation's cost).
struct Jac {
  int base = 0;
  std::array<double, 3> c{};
  double& operator[](int i) { return c[static_cast<std::size_t>(i - base)]; }
  double dot(const TruckVector& x) const {
    // The last axle's row has two entries: x[base + 2] lies past the end of q.
    const double third = base + 2 < kTruckDof ? c[2] * x[base + 2] : 0.0;
    return c[0] * x[base] + c[1] * x[base + 1] + third;
  }
};
/// Q += f * j (a force f along the direction whose Jacobian row is j).
void add(TruckVector& Q, double f, const Jac& j) {
  Q[j.base] += f * j.c[0];
  Q[j.base + 1] += f * j.c[1];
  if (j.base + 2 < kTruckDof) Q[j.base + 2] += f * j.c[2];
}

/// A point's displacement (vertical w, lateral v, longitudinal u) and their Jacobians.
struct PointMotion {
  double w = 0.0, v = 0.0, u = 0.0;
  Jac dw, dv, du;
  explicit PointMotion(int base) { dw.base = dv.base = du.base = base; }
  double w_rate(const TruckVector& qd) const { return dw.dot(qd); }
};

/// The specific force per unit mass that the bodies feel in the vehicle's path frame (x along
/// the road, z normal to it): gravity minus the path's acceleration (d'Alembert).
struct SpecificForce {
  double x, y, z;
};
SpecificForce specific_force(const TruckInputs& in, double g) {
  return {-g * std::sin(in.grade_rad) - in.longitudinal_accel_mps2,
          -g * std::cos(in.grade_rad) * std::sin(in.cross_slope_rad) - in.lateral_accel_mps2,
          -g * std::cos(in.grade_rad) * std::cos(in.cross_slope_rad)};
}
/// Whether the semitrailer has its own lateral acceleration (else it shares the tractor's).
bool own_semitrailer_accel(const TruckInputs& in) { return !std::isnan(in.semitrailer_lateral_accel_mps2); }
/// The specific force body b (0 tractor, 1 semitrailer) and its axles feel.
SpecificForce specific_force(const TruckInputs& in, double g, int body) {
  SpecificForce f = specific_force(in, g);
  if (body == 1 && own_semitrailer_accel(in)) {
    f.y = -g * std::cos(in.grade_rad) * std::sin(in.cross_slope_rad) - in.semitrailer_lateral_accel_mps2;
  }
  return f;
}

}  // namespace

// ------------------------------------------------------------------------ kinematics
namespace {

/// cos and sin of angle coordinate i of q, remembered per coordinate: one evaluation of the
/// forces places some sixty points on the same few angles, and the trigonometry was most of
/// its cost.
void cos_sin(const TruckVector& q, int i, double& c, double& s) {
  thread_local std::array<double, kTruckDof> angle = [] {
    std::array<double, kTruckDof> a{};
    a.fill(std::nan(""));
    return a;
  }();
  thread_local std::array<double, kTruckDof> cos_v{}, sin_v{};
  if (!(q[i] == angle[i])) {  // also true for a NaN angle: never served from the cache
    angle[i] = q[i];
    cos_v[i] = std::cos(q[i]);
    sin_v[i] = std::sin(q[i]);
  }
  c = cos_v[i];
  s = sin_v[i];
}

/// Point (x, y, height) fixed to body b. The body rolls about its roll axis and pitches about
/// its CG; its heave coordinate is the CG's vertical displacement.
PointMotion body_point(const TruckDescription& d, const TruckVector& q, int b, double x, double y, double h,
                       bool support = false) {
  const TruckBody& body = b == 0 ? d.tractor : d.semitrailer;
  const double z = q[truck_index::heave(b)];
  const double dx = x - body.cg_x_m, dh = h - body.cg_height_m, ra = h - d.roll_axis_height_m;
  double cp, sp, ct, st;
  cos_sin(q, truck_index::roll(b), cp, sp);
  cos_sin(q, truck_index::pitch(b), ct, st);
  PointMotion m(truck_index::heave(b));
  if (support) {
    // Where a vertical force element (spring, damper, fifth wheel) meets the body: it acts at
    // the element's own longitudinal position, which does not swing forward or back with the
    // body's pitch (the axles and the kingpin keep their x), so pitch moves it vertically only.
    m.w = z + y * sp + dh * (cp - 1.0) - dx * st;
    m.dw[truck_index::heave(b)] = 1.0;
    m.dw[truck_index::roll(b)] = y * cp - dh * sp;
    m.dw[truck_index::pitch(b)] = -dx * ct;
    return m;
  }
  m.w = z + y * sp + dh * (cp * ct - 1.0) - dx * st;
#if WHEELLOAD_PLANT_MUTANT == 1
  // Mutant for the physics tests' self-check: the roll moves the body the wrong way sideways.
  m.v = y * (cp - 1.0) + ra * sp;
#else
  m.v = y * (cp - 1.0) - ra * sp;
#endif
  m.u = dh * st + dx * (ct - 1.0);
  m.dw[truck_index::heave(b)] = 1.0;
  m.dw[truck_index::roll(b)] = y * cp - dh * sp * ct;
  m.dw[truck_index::pitch(b)] = -dh * cp * st - dx * ct;
#if WHEELLOAD_PLANT_MUTANT == 1
  m.dv[truck_index::roll(b)] = -y * sp + ra * cp;
#else
  m.dv[truck_index::roll(b)] = -y * sp - ra * cp;
#endif
  m.du[truck_index::pitch(b)] = dh * ct - dx * st;
  return m;
}

/// Point at lateral y and height h on axle j (the axle rolls about its centre).
PointMotion axle_point(const TruckDescription& d, const TruckVector& q, int j, double y, double h) {
  const double z = q[truck_index::axle_heave(j)];
  const double dh = h - d.wheel_centre_height_m;
  double cp, sp;
  cos_sin(q, truck_index::axle_roll(j), cp, sp);
  PointMotion m(truck_index::axle_heave(j));
  m.w = z + y * sp + dh * (cp - 1.0);
  m.v = y * (cp - 1.0) - dh * sp;
  m.dw[truck_index::axle_heave(j)] = 1.0;
  m.dw[truck_index::axle_roll(j)] = y * cp - dh * sp;
  m.dv[truck_index::axle_roll(j)] = -y * sp - dh * cp;
  return m;
}

double side_y(int side) { return side == 0 ? 1.0 : -1.0; }  // left +y, right -y

/// Progressive spring: its rate rises linearly with compression c from the design ride height,
/// k (1 + c / p), doubling over p (an air spring's rate rises as it is compressed and falls as
/// it extends), and never falls below k / 2 in deep rebound. The force change from the design
/// ride height and its integral (the energy stored beyond the design preload's).
double spring_rate_integral(double k, double p, double c) {  // the force change from design
  if (p <= 0.0) return k * c;
  const double c_floor = -0.5 * p;  // where the rate reaches k / 2
  if (c >= c_floor) return k * (c + 0.5 * c * c / p);
  return k * (c_floor + 0.5 * c_floor * c_floor / p) + 0.5 * k * (c - c_floor);
}
double spring_integral_energy_J(double k, double p, double c) {  // the integral of the above from 0 to c
  if (p <= 0.0) return 0.5 * k * c * c;
  const double c_floor = -0.5 * p;
  const auto above = [&](double x) { return k * (0.5 * x * x + x * x * x / (6.0 * p)); };
  if (c >= c_floor) return above(c);
  const double d = c - c_floor;
  return above(c_floor) + spring_rate_integral(k, p, c_floor) * d + 0.25 * k * d * d;
}
/// The compression from the design ride height at which the force has changed by dF (the
/// inverse of spring_rate_integral, which rises monotonically): how far a spring sits from its
/// design ride height when the statics load it by dF more (less, negative) than the design.
double spring_compression_for_m(double k, double p, double dF) {
  if (p <= 0.0) return dF / k;
  const double c_floor = -0.5 * p;
  const double f_floor = spring_rate_integral(k, p, c_floor);
  if (dF < f_floor) return c_floor + (dF - f_floor) / (0.5 * k);
  // k (c + c^2 / 2p) = dF, the root above the floor; written to stay exact near dF = 0.
  const double x = 2.0 * dF / (k * p);
  return p * x / (1.0 + std::sqrt(1.0 + x));
}
/// A spring whose static point is c0 from the design ride height (preload F0 there), compressed
/// by c from that static point: its force, and the energy it stores from there. One
/// characteristic, whatever the payload: the rate at the static point is k (1 + c0 / p).
double spring_force_N(double preload_N, double k, double p, double c0, double c) {
  if (c0 == 0.0) return preload_N + spring_rate_integral(k, p, c);
  return preload_N + (spring_rate_integral(k, p, c0 + c) - spring_rate_integral(k, p, c0));
}
double spring_energy_J(double preload_N, double k, double p, double c0, double c) {
  if (c0 == 0.0) return preload_N * c + spring_integral_energy_J(k, p, c);
  return preload_N * c + (spring_integral_energy_J(k, p, c0 + c) - spring_integral_energy_J(k, p, c0)) -
         spring_rate_integral(k, p, c0) * c;
}

/// The statics of one loading, each body a beam on its supports: the semitrailer rests on the
/// kingpin and its axle group's centre; the tractor on its steer axle, its drive group's centre
/// and the kingpin load. Each group's load is shared equally by its axles, which sit
/// symmetrically about the group centre, so the moment balance holds axle by axle too; a
/// centred load shares each axle's load equally between its sides (a lateral offset is carried
/// by the roll of the bodies, which start_at_rest finds).
struct BeamStatics {
  std::array<double, kStationCount> spring_N{};
  double kingpin_N = 0.0;
};
BeamStatics beam_statics(const TruckDescription& d, const TruckBody& semitrailer, const char* loading) {
  const double g = d.gravity_mps2;
  std::array<double, 3> group_x{}, group_n{};
  for (int j = 0; j < kRealAxleCount; ++j) {
    group_x[d.axle[j].group] += d.axle[j].x_m;
    group_n[d.axle[j].group] += 1.0;
  }
  for (int k = 0; k < 3; ++k) group_x[k] /= group_n[k];
  const double W2 = semitrailer.mass_kg * g, W1 = d.tractor.mass_kg * g;
  const double xk = d.fifth_wheel_x_m;
  BeamStatics s;
  s.kingpin_N = W2 * (semitrailer.cg_x_m - group_x[2]) / (xk - group_x[2]);
  std::array<double, 3> sprung{};
  sprung[0] = (W1 * (d.tractor.cg_x_m - group_x[1]) + s.kingpin_N * (xk - group_x[1])) / (group_x[0] - group_x[1]);
  sprung[1] = W1 + s.kingpin_N - sprung[0];
  sprung[2] = W2 - s.kingpin_N;
  for (int k = 0; k < 3; ++k) {
    if (!(sprung[k] > 0.0)) {
      throw std::invalid_argument(fmt::format("truck plant: axle group {} carries {:.0f} N at rest with the "
                                              "semitrailer {}: the CG and kingpin positions leave it unloaded",
                                              k, sprung[k], loading));
    }
  }
  for (int j = 0; j < kRealAxleCount; ++j) {
    const RealAxle& a = d.axle[j];
    for (int side = 0; side < 2; ++side) s.spring_N[station(j, side)] = 0.5 * sprung[a.group] / group_n[a.group];
  }
  return s;
}

}  // namespace

// ------------------------------------------------------------------------ construction
TruckPlant::TruckPlant(const TruckDescription& d) : d_(d) {
  const double g = d.gravity_mps2;
  const auto positive = [](double v, const char* field) {
    if (!(std::isfinite(v) && v > 0.0)) {
      throw std::invalid_argument(fmt::format("truck plant: {} must be positive and finite, is {}", field, v));
    }
  };
  positive(d.tractor.mass_kg, "tractor.mass_kg");
  positive(d.semitrailer.mass_kg, "semitrailer.mass_kg");
  positive(d.tractor.roll_inertia_kgm2, "tractor.roll_inertia_kgm2");
  positive(d.semitrailer.roll_inertia_kgm2, "semitrailer.roll_inertia_kgm2");
  positive(d.tractor.pitch_inertia_kgm2, "tractor.pitch_inertia_kgm2");
  positive(d.semitrailer.pitch_inertia_kgm2, "semitrailer.pitch_inertia_kgm2");
  positive(g, "gravity_mps2");
  positive(d.fifth_wheel_vertical_rate_N_per_m, "fifth_wheel_vertical_rate_N_per_m");
  for (int j = 0; j < kRealAxleCount; ++j) {
    const RealAxle& a = d.axle[j];
    positive(a.unsprung_mass_kg, "axle.unsprung_mass_kg");
    positive(a.spring_rate_N_per_m, "axle.spring_rate_N_per_m");
    positive(a.tyre_rate_N_per_m, "axle.tyre_rate_N_per_m");
    positive(a.half_track_m, "axle.half_track_m");
  }

  positive(d.semitrailer_design.mass_kg, "semitrailer_design.mass_kg");
  positive(d.semitrailer_empty.mass_kg, "semitrailer_empty.mass_kg");
  if (!std::isfinite(d.semitrailer.cg_y_m)) {
    throw std::invalid_argument(fmt::format("truck plant: semitrailer.cg_y_m must be finite, is {}", d.semitrailer.cg_y_m));
  }

  // q = 0: both bodies level where the statics of the present loading put them (a centred
  // load; an off-centre one rolls them from there). The springs are described at the design
  // ride height: each one's static point is its compression from there under the present
  // statics, through its own characteristic, and its datum (what the ride-height sensors
  // read 0 at) is the same for the empty semitrailer.
  const BeamStatics present = beam_statics(d, d.semitrailer, "as loaded");
  const BeamStatics design = beam_statics(d, d.semitrailer_design, "at its design payload");
  const BeamStatics empty = beam_statics(d, d.semitrailer_empty, "empty");
  static_kingpin_N_ = present.kingpin_N;
  for (int st = 0; st < kStationCount; ++st) {
    const RealAxle& a = d.axle[st / 2];
    static_spring_N_[st] = present.spring_N[st];
    static_tyre_N_[st] = present.spring_N[st] + a.unsprung_mass_kg * g;
    static_from_design_m_[st] =
        spring_compression_for_m(a.spring_rate_N_per_m, a.spring_progression_m, present.spring_N[st] - design.spring_N[st]);
    datum_from_design_m_[st] =
        spring_compression_for_m(a.spring_rate_N_per_m, a.spring_progression_m, empty.spring_N[st] - design.spring_N[st]);
  }
  total_mass_kg_ = d.tractor.mass_kg + d.semitrailer.mass_kg;
  double total_N = d.tractor.mass_kg * g + d.semitrailer.mass_kg * g;
  for (int j = 0; j < kRealAxleCount; ++j) {
    const RealAxle& a = d.axle[j];
#if WHEELLOAD_PLANT_MUTANT != 2  // mutant: the horizontal forces forget the axles' mass
    total_mass_kg_ += 2.0 * a.unsprung_mass_kg;
#endif
    total_N += 2.0 * a.unsprung_mass_kg * g;
  }
  for (int j = 0; j < kRealAxleCount; ++j) {
    static_axle_share_[j] = (static_tyre_N_[station(j, 0)] + static_tyre_N_[station(j, 1)]) / total_N;
  }
}

// ------------------------------------------------------------------------ dynamics
TruckVector TruckPlant::mass_diagonal(const TruckVector& q) const {
  TruckVector m;
  for (int b = 0; b < 2; ++b) {
    const TruckBody& body = b == 0 ? d_.tractor : d_.semitrailer;
    const double e = body.cg_height_m - d_.roll_axis_height_m;
    const double c = std::cos(q[truck_index::roll(b)]);
    m[truck_index::heave(b)] = body.mass_kg;
    // Rolling about the roll axis moves the CG sideways by e sin(roll): its kinetic energy
    // adds m e^2 cos^2(roll) to the roll inertia about the CG.
    m[truck_index::roll(b)] = body.roll_inertia_kgm2 + body.mass_kg * e * e * c * c;
    if (body.cg_y_m != 0.0) {
      // A CG y0 off the centreline moves at (y0 cos - e sin, y0 sin) in roll: the squared
      // lever becomes y0^2 + 2 y0 e sin cos + e^2 cos^2 (and heave couples with roll,
      // heave_roll_coupling()).
      const double y0 = body.cg_y_m, sn = std::sin(q[truck_index::roll(b)]);
      m[truck_index::roll(b)] += body.mass_kg * (y0 * y0 + 2.0 * y0 * e * sn * c);
    }
    m[truck_index::pitch(b)] = body.pitch_inertia_kgm2;
  }
  for (int j = 0; j < kRealAxleCount; ++j) {
    const RealAxle& a = d_.axle[j];
    // Two point masses at the wheel stations: the kinetic energy is exact with these constants.
    m[truck_index::axle_heave(j)] = 2.0 * a.unsprung_mass_kg;
    m[truck_index::axle_roll(j)] = 2.0 * a.unsprung_mass_kg * a.half_track_m * a.half_track_m;
  }
  return m;
}

namespace {
/// The horizontal forces of the path's accelerations, shared as the plant assumes.
struct HorizontalForces {
  std::array<double, kRealAxleCount> tyre_y_N{}, tyre_x_N{};   ///< road on each axle's tyres
  std::array<double, kRealAxleCount> link_y_N{};               ///< body on each axle, at the roll axis
  double kingpin_y_N = 0.0, kingpin_x_N = 0.0;                 ///< tractor on semitrailer, at the kingpin
};
}  // namespace

struct TruckPlant::Forces {
  /// The split with each body's own lateral specific force (f[0] tractor, f[1] semitrailer);
  /// the longitudinal one is common. The header and docs/plant.md state the rule.
  static HorizontalForces horizontal(const TruckPlant& p, const std::array<SpecificForce, 2>& f) {
    if (f[0].y == f[1].y) return horizontal(p, f[0]);
    HorizontalForces h = horizontal(p, f[0]);  // the longitudinal forces: unchanged
    double trailer_y = p.d_.semitrailer.mass_kg * f[1].y, tractor_side_y = p.d_.tractor.mass_kg * f[0].y;
    double tractor_share = 0.0;
    for (int j = 0; j < kRealAxleCount; ++j) {
      const RealAxle& a = p.d_.axle[j];
      const double fy = f[a.body].y;
      if (a.body == 1) {
        h.tyre_y_N[j] = -fy * p.total_mass_kg_ * p.static_axle_share_[j];
        trailer_y += h.tyre_y_N[j] + 2.0 * a.unsprung_mass_kg * fy;
      } else {
        tractor_side_y += 2.0 * a.unsprung_mass_kg * fy;
        tractor_share += p.static_axle_share_[j];
      }
    }
    h.kingpin_y_N = -trailer_y;
    // The tractor's tyres hold its own d'Alembert force and what the fifth wheel passes on.
    const double tractor_tyres_y = h.kingpin_y_N - tractor_side_y;
    for (int j = 0; j < kRealAxleCount; ++j) {
      const RealAxle& a = p.d_.axle[j];
      if (a.body == 0) h.tyre_y_N[j] = tractor_tyres_y * p.static_axle_share_[j] / tractor_share;
      h.link_y_N[j] = -(h.tyre_y_N[j] + 2.0 * a.unsprung_mass_kg * f[a.body].y);
    }
    return h;
  }
  static HorizontalForces horizontal(const TruckPlant& p, const SpecificForce& f) {
    HorizontalForces h;
    double trailer_y = p.d_.semitrailer.mass_kg * f.y, trailer_x = p.d_.semitrailer.mass_kg * f.x;
    for (int j = 0; j < kRealAxleCount; ++j) {
      const RealAxle& a = p.d_.axle[j];
      // The road holds the whole vehicle's d'Alembert force, shared by static axle load.
      h.tyre_y_N[j] = -f.y * p.total_mass_kg_ * p.static_axle_share_[j];
      h.tyre_x_N[j] = -f.x * p.total_mass_kg_ * p.static_axle_share_[j];
      // The axle has no lateral freedom: the links carry what its tyres and inertia leave.
      h.link_y_N[j] = -(h.tyre_y_N[j] + 2.0 * a.unsprung_mass_kg * f.y);
      if (a.body == 1) {
        trailer_y += h.tyre_y_N[j] + 2.0 * a.unsprung_mass_kg * f.y;
        trailer_x += h.tyre_x_N[j] + 2.0 * a.unsprung_mass_kg * f.x;
      }
    }
    h.kingpin_y_N = -trailer_y;
    h.kingpin_x_N = -trailer_x;
    return h;
  }
};

TruckVector TruckPlant::generalized_forces(const TruckVector& q, const TruckVector& qd, const TruckInputs& in,
                                           TruckOutputs* out) const {
  TruckVector Q = TruckVector::Zero();
  const double g = d_.gravity_mps2;
  const std::array<SpecificForce, 2> fb{specific_force(in, g, 0), specific_force(in, g, 1)};
  const HorizontalForces h = Forces::horizontal(*this, fb);
  const double hra = d_.roll_axis_height_m, rw = d_.wheel_centre_height_m;

  // Bodies: gravity and inertia at the CG.
  for (int b = 0; b < 2; ++b) {
    const TruckBody& body = b == 0 ? d_.tractor : d_.semitrailer;
    const SpecificForce& f = fb[b];
    const PointMotion cg = body_point(d_, q, b, body.cg_x_m, body.cg_y_m, body.cg_height_m);
    add(Q, body.mass_kg * f.z, cg.dw);
    add(Q, body.mass_kg * f.y, cg.dv);
    add(Q, body.mass_kg * f.x, cg.du);
  }

  for (int j = 0; j < kRealAxleCount; ++j) {
    const RealAxle& a = d_.axle[j];
    const int b = a.body;
    const SpecificForce& f = fb[b];
    // Axle gravity and inertia (its centre: only heave does work).
    Q[truck_index::axle_heave(j)] += 2.0 * a.unsprung_mass_kg * f.z;
    // Horizontal forces: tyres at the road, links at the roll axis, the axle's longitudinal
    // inertia and its tyres' longitudinal force carried by the body (no anti-dive geometry).
    const PointMotion ground = axle_point(d_, q, j, 0.0, 0.0);
    const PointMotion link = axle_point(d_, q, j, 0.0, hra);
    add(Q, h.tyre_y_N[j], ground.dv);
    add(Q, h.link_y_N[j], link.dv);
    // A horizontal force at world height H pitches the body by its lever to the CG's present
    // height (the road does not pitch with the body).
    const double cg_h = (b == 0 ? d_.tractor : d_.semitrailer).cg_height_m + q[truck_index::heave(b)];
    Q[truck_index::pitch(b)] += h.tyre_x_N[j] * (0.0 - cg_h) +
                                2.0 * a.unsprung_mass_kg * f.x * (rw + q[truck_index::axle_heave(j)] - cg_h);
    const PointMotion body_link = body_point(d_, q, b, a.x_m, 0.0, hra);
    add(Q, -h.link_y_N[j], body_link.dv);

    // Anti-roll bar.
    const double arb_Nm = a.anti_roll_Nm_per_rad * (q[truck_index::roll(b)] - q[truck_index::axle_roll(j)]);
    Q[truck_index::roll(b)] -= arb_Nm;
    Q[truck_index::axle_roll(j)] += arb_Nm;

    for (int s = 0; s < 2; ++s) {
      const int st = station(j, s);
      const double y = side_y(s);
      // Spring: between the body at the roll axis's height and the axle.
      const PointMotion bs = body_point(d_, q, b, a.x_m, y * a.spring_half_spacing_m, hra, true);
      const PointMotion as = axle_point(d_, q, j, y * a.spring_half_spacing_m, rw);
      const double c = as.w - bs.w;  // compression
      const double Fs =
          spring_force_N(static_spring_N_[st], a.spring_rate_N_per_m, a.spring_progression_m, static_from_design_m_[st], c);
      // Damper.
      const PointMotion bd = body_point(d_, q, b, a.x_m, y * a.damper_half_spacing_m, hra, true);
      const PointMotion ad = axle_point(d_, q, j, y * a.damper_half_spacing_m, rw);
      const double cd = ad.w_rate(qd) - bd.w_rate(qd);
      const double Fd = cd * (cd > 0.0 ? a.damper_compression_Ns_per_m : a.damper_rebound_Ns_per_m);
      add(Q, Fs, bs.dw);
      add(Q, -Fs, as.dw);
      add(Q, Fd, bd.dw);
      add(Q, -Fd, ad.dw);
      // Tyre: a spring-damper to the road that can only push.
      // The tyre's vertical force acts under the wheel centre (the tyre deflects; its contact
      // patch does not swing sideways with the axle's roll).
      const PointMotion tc = axle_point(d_, q, j, y * a.half_track_m, rw);
      const double defl = static_tyre_N_[st] / a.tyre_rate_N_per_m + in.road_m[st] - tc.w;
      double Ft = 0.0;
      if (defl > 0.0) {
        Ft = std::max(0.0, a.tyre_rate_N_per_m * defl + a.tyre_damping_Ns_per_m * (in.road_rate_mps[st] - tc.w_rate(qd)));
      }
      add(Q, Ft, tc.dw);
      if (out) {
        out->tyre_load_N[st] = Ft;
        // Against the datum: the static point's compression from the design ride height plus
        // c, less the datum's (the sensor reads 0 with the semitrailer empty at rest).
        out->ride_height_m[st] = -((static_from_design_m_[st] - datum_from_design_m_[st]) + c);
        out->wheel_displacement_m[st] = tc.w;
      }
    }
  }

  // Fifth wheel: vertical spring-damper and roll coupling at the kingpin; free in pitch.
  const double xk = d_.fifth_wheel_x_m, hk = d_.fifth_wheel_height_m;
  const PointMotion k1 = body_point(d_, q, 0, xk, 0.0, hk, true);
  const PointMotion k2 = body_point(d_, q, 1, xk, 0.0, hk, true);
  const double c5 = k1.w - k2.w;
  const double F5 = static_kingpin_N_ + d_.fifth_wheel_vertical_rate_N_per_m * c5 +
                    d_.fifth_wheel_vertical_damping_Ns_per_m * (k1.w_rate(qd) - k2.w_rate(qd));
  add(Q, F5, k2.dw);
  add(Q, -F5, k1.dw);
  const double dphi = q[truck_index::roll(0)] - q[truck_index::roll(1)];
  const double dphid = qd[truck_index::roll(0)] - qd[truck_index::roll(1)];
  const double M5 = d_.fifth_wheel_roll_rate_Nm_per_rad * dphi + d_.fifth_wheel_roll_damping_Nms_per_rad * dphid;
  Q[truck_index::roll(1)] += M5;
  Q[truck_index::roll(0)] -= M5;
  const PointMotion r1 = body_point(d_, q, 0, xk, 0.0, hk), r2 = body_point(d_, q, 1, xk, 0.0, hk);
  add(Q, h.kingpin_y_N, r2.dv);
  add(Q, -h.kingpin_y_N, r1.dv);
  const double kingpin_h = hk + 0.5 * (k1.w + k2.w);
  Q[truck_index::pitch(1)] += h.kingpin_x_N * (kingpin_h - (d_.semitrailer.cg_height_m + q[truck_index::heave(1)]));
  Q[truck_index::pitch(0)] -= h.kingpin_x_N * (kingpin_h - (d_.tractor.cg_height_m + q[truck_index::heave(0)]));
  if (out) out->kingpin_load_N = F5;
  return Q;
}

double TruckPlant::heave_roll_coupling(const TruckVector& q, int b) const {
  const TruckBody& body = b == 0 ? d_.tractor : d_.semitrailer;
  return body.mass_kg * body.cg_y_m * std::cos(q[truck_index::roll(b)]);
}

TruckVector TruckPlant::accelerations(const TruckVector& q, const TruckVector& qd, const TruckInputs& in) const {
  TruckVector Q = generalized_forces(q, qd, in, nullptr);
  // The roll inertia depends on the roll angle: Lagrange's equations add -1/2 dM/droll roll'^2.
  for (int b = 0; b < 2; ++b) {
    const TruckBody& body = b == 0 ? d_.tractor : d_.semitrailer;
    const double e = body.cg_height_m - d_.roll_axis_height_m;
    const double phi = q[truck_index::roll(b)], phid = qd[truck_index::roll(b)];
    Q[truck_index::roll(b)] += body.mass_kg * e * e * std::cos(phi) * std::sin(phi) * phid * phid;
    if (body.cg_y_m != 0.0) {
      // With the CG y0 off the centreline: the roll inertia's y0 e sin(2 roll) term, and the
      // heave-roll coupling m y0 cos(roll) whose rate adds m y0 sin(roll) roll'^2 to heave.
      const double y0 = body.cg_y_m;
      Q[truck_index::roll(b)] -= body.mass_kg * y0 * e * std::cos(2.0 * phi) * phid * phid;
      Q[truck_index::heave(b)] += body.mass_kg * y0 * std::sin(phi) * phid * phid;
    }
  }
  const TruckVector m = mass_diagonal(q);
  TruckVector qdd = Q.cwiseQuotient(m);
  for (int b = 0; b < 2; ++b) {
    const TruckBody& body = b == 0 ? d_.tractor : d_.semitrailer;
    if (body.cg_y_m == 0.0) continue;
    // The 2 x 2 block of heave and roll: [m c; c J] [z''; roll''] = [Q_z; Q_roll].
    const int hz = truck_index::heave(b), hr = truck_index::roll(b);
    const double c = heave_roll_coupling(q, b);
    const double det = m[hz] * m[hr] - c * c;
    qdd[hz] = (m[hr] * Q[hz] - c * Q[hr]) / det;
    qdd[hr] = (m[hz] * Q[hr] - c * Q[hz]) / det;
  }
  return qdd;
}

void TruckPlant::step_rk4(double dt, const TruckInputs& a, const TruckInputs& m, const TruckInputs& e) {
  const TruckVector q0 = q_, v0 = qd_;
  const TruckVector k1v = accelerations(q0, v0, a), k1q = v0;
  const TruckVector k2v = accelerations(q0 + 0.5 * dt * k1q, v0 + 0.5 * dt * k1v, m), k2q = v0 + 0.5 * dt * k1v;
  const TruckVector k3v = accelerations(q0 + 0.5 * dt * k2q, v0 + 0.5 * dt * k2v, m), k3q = v0 + 0.5 * dt * k2v;
  const TruckVector k4v = accelerations(q0 + dt * k3q, v0 + dt * k3v, e), k4q = v0 + dt * k3v;
  q_ = q0 + dt / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
  qd_ = v0 + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
}

void TruckPlant::start_at_rest(const TruckInputs& given) {
  TruckInputs in = given;
  in.road_rate_mps.fill(0.0);
  const TruckVector rest = TruckVector::Zero();
  // First guess: every axle on the mean of the road under its tyres; the bodies at the mean.
  TruckVector q = TruckVector::Zero();
  double mean = 0.0;
  for (int j = 0; j < kRealAxleCount; ++j) {
    const double l = in.road_m[station(j, 0)], r = in.road_m[station(j, 1)];
    q[truck_index::axle_heave(j)] = 0.5 * (l + r);
    q[truck_index::axle_roll(j)] = std::asin(std::clamp((l - r) / (2.0 * d_.axle[j].half_track_m), -0.5, 0.5));
    mean += 0.5 * (l + r) / kRealAxleCount;
  }
  q[truck_index::heave(0)] = q[truck_index::heave(1)] = mean;
  const auto residual = [&](const TruckVector& x) { return accelerations(x, rest, in); };
  TruckVector r = residual(q);
  constexpr double kTolerance = 1e-9;
  for (int it = 0; it < 80 && r.cwiseAbs().maxCoeff() > kTolerance; ++it) {
    Eigen::Matrix<double, kTruckDof, kTruckDof> jac;
    for (int c = 0; c < kTruckDof; ++c) {
      TruckVector qp = q, qm = q;
      qp[c] += 1e-7;
      qm[c] -= 1e-7;
      jac.col(c) = (residual(qp) - residual(qm)) / 2e-7;
    }
    const TruckVector step = jac.fullPivLu().solve(-r);
    // Backtracking: a tyre's lift-off kink can make a full step overshoot.
    double lambda = 1.0;
    TruckVector next = q + step;
    TruckVector rn = residual(next);
    while (rn.norm() > r.norm() && lambda > 1e-4) {
      lambda *= 0.5;
      next = q + lambda * step;
      rn = residual(next);
    }
    q = next;
    r = rn;
  }
  if (!(r.cwiseAbs().maxCoeff() <= 1e-6)) {
    int worst = 0;
    r.cwiseAbs().maxCoeff(&worst);
    throw std::runtime_error(fmt::format("truck plant: no static equilibrium under these inputs (coordinate {} "
                                         "keeps an acceleration of {:.3g}): past the rollover threshold?",
                                         worst, r[worst]));
  }
  q_ = q;
  qd_.setZero();
}

// ------------------------------------------------------------------------ outputs
namespace {

/// A body point's second derivatives given q'' (Jacobian times q'' plus the velocity terms).
struct PointAccel {
  double w, v, u;
};
PointAccel body_point_accel(const TruckDescription& d, const TruckVector& q, const TruckVector& qd,
                            const TruckVector& qdd, int b, double x, double y, double h) {
  const TruckBody& body = b == 0 ? d.tractor : d.semitrailer;
  const PointMotion m = body_point(d, q, b, x, y, h);
  const double phi = q[truck_index::roll(b)], th = q[truck_index::pitch(b)];
  const double pd = qd[truck_index::roll(b)], td = qd[truck_index::pitch(b)];
  const double dx = x - body.cg_x_m, dh = h - body.cg_height_m, ra = h - d.roll_axis_height_m;
  const double cp = std::cos(phi), sp = std::sin(phi), ct = std::cos(th), st = std::sin(th);
  PointAccel a;
  a.w = m.dw.dot(qdd) - y * sp * pd * pd + dh * (-cp * ct * (pd * pd + td * td) + 2.0 * sp * st * pd * td) +
        dx * st * td * td;
  a.v = m.dv.dot(qdd) + (-y * cp + ra * sp) * pd * pd;
  a.u = m.du.dot(qdd) + (-dh * st - dx * ct) * td * td;
  return a;
}

ImuTruth imu_at(const TruckDescription& d, const TruckVector& q, const TruckVector& qd, const TruckVector& qdd,
                const TruckInputs& in, int b, const BodyPoint& p) {
  const SpecificForce f = specific_force(in, d.gravity_mps2, b);
  const PointAccel a = body_point_accel(d, q, qd, qdd, b, p.x_m, p.y_m, p.height_m);
  // Specific force in the path frame: the point's acceleration relative to the path minus f.
  const double sx = a.u - f.x, sy = a.v - f.y, sz = a.w - f.z;
  // Into the sensor's axes: undo the body's pitch (about y), then its roll (about x).
  const double phi = q[truck_index::roll(b)], th = q[truck_index::pitch(b)];
  const double cp = std::cos(phi), sp = std::sin(phi), ct = std::cos(th), st = std::sin(th);
  // Pitch + nose down (ISO) turns x toward -z: x_b = ct sx - st sz, z' = st sx + ct sz.
  const double x1 = ct * sx - st * sz, z1 = st * sx + ct * sz;
  ImuTruth t;
  t.accel_x_mps2 = x1;
  t.accel_y_mps2 = cp * sy + sp * z1;
  t.accel_z_mps2 = -sp * sy + cp * z1;
  t.roll_rate_radps = qd[truck_index::roll(b)];
  t.pitch_rate_radps = qd[truck_index::pitch(b)];
  t.roll_rad = phi + in.cross_slope_rad;
  t.pitch_rad = th - in.grade_rad;
  return t;
}

}  // namespace

TruckOutputs TruckPlant::outputs(const TruckInputs& in) const {
  TruckOutputs o;
  generalized_forces(q_, qd_, in, &o);
  const TruckVector qdd = accelerations(q_, qd_, in);
  for (int b = 0; b < 2; ++b) {
    o.body_heave_m[b] = q_[truck_index::heave(b)];
    o.body_roll_rad[b] = q_[truck_index::roll(b)];
    o.body_pitch_rad[b] = q_[truck_index::pitch(b)];
    o.body_roll_rate_radps[b] = qd_[truck_index::roll(b)];
    o.body_pitch_rate_radps[b] = qd_[truck_index::pitch(b)];
  }
  o.tractor_imu = imu_at(d_, q_, qd_, qdd, in, 0, d_.sensors.tractor_imu);
  o.semitrailer_imu = imu_at(d_, q_, qd_, qdd, in, 1, d_.sensors.semitrailer_imu);
  const PointMotion legacy = body_point(d_, q_, 0, d_.sensors.legacy_heave_x_m, 0.0, d_.roll_axis_height_m);
  o.legacy_heave_m = legacy.w;
  o.legacy_heave_rate_mps = legacy.w_rate(qd_);
  o.legacy_semitrailer_heave_m =
      body_point(d_, q_, 1, d_.semitrailer.cg_x_m, 0.0, d_.roll_axis_height_m).w;
  std::array<int, observer::kWheelCount> count{};
  for (int st = 0; st < kStationCount; ++st) {
    const int j = st / 2;
    const int wheel = seed_wheel_of_station(d_, st);
    const PointMotion wc = axle_point(d_, q_, j, side_y(st % 2) * d_.axle[j].half_track_m, d_.wheel_centre_height_m);
    o.seed_wheel_displacement_m[wheel] += wc.w;
    o.seed_wheel_rate_mps[wheel] += wc.w_rate(qd_);
    const PointMotion above = body_point(d_, q_, d_.axle[j].body, d_.axle[j].x_m,
                                         side_y(st % 2) * d_.axle[j].half_track_m, d_.roll_axis_height_m, true);
    o.seed_extension_m[wheel] += above.w - wc.w;
    o.seed_extension_rate_mps[wheel] += above.w_rate(qd_) - wc.w_rate(qd_);
    o.seed_wheel_load_N[wheel] += o.tyre_load_N[st];
    ++count[wheel];
  }
  for (int i = 0; i < observer::kWheelCount; ++i) {
    o.seed_wheel_displacement_m[i] /= count[i];
    o.seed_wheel_rate_mps[i] /= count[i];
    o.seed_extension_m[i] /= count[i];
    o.seed_extension_rate_mps[i] /= count[i];
  }
  return o;
}

double TruckPlant::energy_J(const TruckInputs& in) const {
  const TruckVector& q = q_;
  const double g = d_.gravity_mps2;
  const std::array<SpecificForce, 2> fb{specific_force(in, g, 0), specific_force(in, g, 1)};
  const HorizontalForces h = Forces::horizontal(*this, fb);
  const double hra = d_.roll_axis_height_m, rw = d_.wheel_centre_height_m;
  double E = 0.5 * qd_.dot(mass_diagonal(q).cwiseProduct(qd_));
  for (int b = 0; b < 2; ++b) E += heave_roll_coupling(q, b) * qd_[truck_index::heave(b)] * qd_[truck_index::roll(b)];
  // Potential of the uniform specific-force field and of the constant horizontal forces.
  for (int b = 0; b < 2; ++b) {
    const TruckBody& body = b == 0 ? d_.tractor : d_.semitrailer;
    const SpecificForce& f = fb[b];
    const PointMotion cg = body_point(d_, q, b, body.cg_x_m, body.cg_y_m, body.cg_height_m);
    E -= body.mass_kg * (f.z * cg.w + f.y * cg.v + f.x * cg.u);
  }
  for (int j = 0; j < kRealAxleCount; ++j) {
    const RealAxle& a = d_.axle[j];
    const int b = a.body;
    const SpecificForce& f = fb[b];
    E -= 2.0 * a.unsprung_mass_kg * f.z * q[truck_index::axle_heave(j)];
    E -= h.tyre_y_N[j] * axle_point(d_, q, j, 0.0, 0.0).v + h.link_y_N[j] * axle_point(d_, q, j, 0.0, hra).v;
    E += h.link_y_N[j] * body_point(d_, q, b, a.x_m, 0.0, hra).v;
    const double dphi = q[truck_index::roll(b)] - q[truck_index::axle_roll(j)];
    E += 0.5 * a.anti_roll_Nm_per_rad * dphi * dphi;
    for (int s = 0; s < 2; ++s) {
      const int st = station(j, s);
      const double y = side_y(s);
      const double c = axle_point(d_, q, j, y * a.spring_half_spacing_m, rw).w -
                       body_point(d_, q, b, a.x_m, y * a.spring_half_spacing_m, hra, true).w;
      E += spring_energy_J(static_spring_N_[st], a.spring_rate_N_per_m, a.spring_progression_m, static_from_design_m_[st], c);
      const double d0 = static_tyre_N_[st] / a.tyre_rate_N_per_m;
      const double defl = d0 + in.road_m[st] - axle_point(d_, q, j, y * a.half_track_m, rw).w;
      E += 0.5 * a.tyre_rate_N_per_m * (std::max(defl, 0.0) * std::max(defl, 0.0) - d0 * d0);
    }
  }
  const double xk = d_.fifth_wheel_x_m, hk = d_.fifth_wheel_height_m;
  const PointMotion k1 = body_point(d_, q, 0, xk, 0.0, hk, true), k2 = body_point(d_, q, 1, xk, 0.0, hk, true);
  const PointMotion r1 = body_point(d_, q, 0, xk, 0.0, hk), r2 = body_point(d_, q, 1, xk, 0.0, hk);
  const double c5 = k1.w - k2.w;
  E += static_kingpin_N_ * c5 + 0.5 * d_.fifth_wheel_vertical_rate_N_per_m * c5 * c5;
  const double dphi = q[truck_index::roll(0)] - q[truck_index::roll(1)];
  E += 0.5 * d_.fifth_wheel_roll_rate_Nm_per_rad * dphi * dphi;
  E -= h.kingpin_y_N * (r2.v - r1.v);
  return E;
}

}  // namespace wheelload::plant
